// SPDX-License-Identifier: BSD-3-Clause
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>
#include <Eigen/QR>

#include <ctrlkit/identification/pde.hpp>
#include <ctrlkit/identification/sindy/optimizers/stlsq.hpp>

#include "identification/pde/pde_test_support.hpp"

namespace {

namespace pde = ctrlkit::identification::pde;
namespace sindy = ctrlkit::identification::sindy;

using pde_test::alpha_true;
using pde_test::beta_true;
using pde_test::gamma_true;
using pde_test::manufactured_linear_field;

// Spectral in x; u_t by the degree-6 polynomial over 13 points (error O(dt^6) ~ 1e-12 here).
pde::SystemOptions exact_derivatives() {
  pde::SystemOptions opt;
  opt.space.method = pde::DerivativeMethod::spectral;
  opt.time = pde::Differentiation{pde::DerivativeMethod::polynomial, false, 6, 6};
  return opt;
}

void expect_linear_recovered(const pde::PdeModel& m, double tol) {
  EXPECT_EQ(m.active_terms(), 3) << m.equation(0, 6);
  EXPECT_NEAR(m.coefficient("u_x").real(), alpha_true, tol);
  EXPECT_NEAR(m.coefficient("u_xx").real(), beta_true, tol);
  EXPECT_NEAR(m.coefficient("u_xxx").real(), gamma_true, tol);
}

TEST(PdeFind, RecoversAManufacturedLinearPdeExactly) {
  pde::LibrarySpec spec;  // degree 2, derivatives to 3: 12 terms
  const pde::LinearSystem s =
      pde::build_linear_system(manufactured_linear_field(), spec, exact_derivatives());
  ASSERT_EQ(s.features(), 12);
  sindy::Stlsq stlsq;
  stlsq.threshold = 0.01;  // half the smallest true coefficient
  stlsq.alpha = 0.0;
  const pde::PdeModel a = pde::identify(s, stlsq);
  std::printf("STLSQ:        %s\n", a.equation(0, 8).c_str());
  // Derivative errors ~1e-10 (u_t) and ~1e-12 (spectral) in a well-conditioned 3-term fit.
  expect_linear_recovered(a, 1e-8);
  const pde::PdeModel b = pde::identify(s, pde::TrainStRidge{});
  std::printf("TrainSTRidge: %s\n", b.equation(0, 8).c_str());
  expect_linear_recovered(b, 1e-8);
  EXPECT_EQ(a.equation(), "u_t = -0.500 u_x + 0.050 u_xx - 0.020 u_xxx");
}

TEST(PdeFind, RecoversTheManufacturedPdeFromARandomSubsample) {
  pde::SystemOptions opt = exact_derivatives();
  opt.samples = 500;  // of 64 x 49 interior points
  opt.seed = 3;
  const pde::LinearSystem s = pde::build_linear_system(manufactured_linear_field(), pde::LibrarySpec{}, opt);
  ASSERT_EQ(s.points(), 500);
  pde::TrainStRidge tr;
  tr.tolerance_step = 0.1;  // normalised coefficients scale with sqrt(N): smaller for fewer points
  expect_linear_recovered(pde::identify(s, tr), 1e-8);
}

TEST(PdeFind, RecoversAComplexManufacturedPde) {
  // u = sum_k a_k exp(i (k x - k^2 t / 2)) solves the free Schrodinger equation u_t = 0.5 i u_xx
  // (each mode: u_t = -0.5 i k^2 u, u_xx = -k^2 u).
  const Eigen::Index nx = 64, nt = 41;
  const Eigen::VectorXd x =
      Eigen::VectorXd::LinSpaced(nx, 0.0, 2.0 * std::numbers::pi * double(nx - 1) / double(nx));
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(nt, 0.0, 0.4);
  Eigen::MatrixXd re = Eigen::MatrixXd::Zero(nx, nt), im = re;
  const double a[3] = {1.0, 0.5, 0.25};
  const int k[3] = {1, -2, 3};
  for (Eigen::Index i = 0; i < nx; ++i)
    for (Eigen::Index j = 0; j < nt; ++j)
      for (int m = 0; m < 3; ++m) {
        const std::complex<double> z =
            a[m] * std::exp(std::complex<double>(0.0, k[m] * x(i) - 0.5 * k[m] * k[m] * t(j)));
        re(i, j) += z.real();
        im(i, j) += z.imag();
      }
  pde::LibrarySpec spec;
  spec.degree = 3;
  spec.derivative_order = 2;
  const pde::LinearSystem s =
      pde::build_linear_system(pde::FieldData::complex(x, t, {re}, {im}), spec, exact_derivatives());
  const pde::PdeModel m = pde::identify(s, pde::TrainStRidge{});
  std::printf("complex: %s\n", m.equation(0, 8).c_str());
  EXPECT_EQ(m.active_terms(), 1);
  EXPECT_NEAR(std::abs(m.coefficient("u_xx") - std::complex<double>(0.0, 0.5)), 0.0, 1e-8);
  EXPECT_EQ(m.equation(), "u_t = 0.500i u_xx");
}

TEST(PdeModel, WritesEquationsAsText) {
  pde::PdeModel m;
  m.terms = {{{}, -1, 0, "1"}, {{}, 0, 1, "u_x"}, {{}, 0, 2, "u u_x"}};
  m.targets = {"u_t"};
  m.coefficients = Eigen::MatrixXcd::Zero(3, 1);
  EXPECT_EQ(m.equation(), "u_t = 0");
  m.coefficients(1, 0) = -1.0;
  m.coefficients(2, 0) = 0.1;
  EXPECT_EQ(m.equation(), "u_t = -1.000 u_x + 0.100 u u_x");
  m.is_complex = true;
  m.coefficients(0, 0) = {0.25, -0.5};
  m.coefficients(2, 0) = {0.0, -0.5};
  EXPECT_EQ(m.equation(0, 2), "u_t = (0.25 - 0.50i) - 1.00 u_x - 0.50i u u_x");
  CTRLKIT_EXPECT_INVALID((void)m.coefficient("u_xx"), "no term named 'u_xx'");
  const std::vector<double> e = pde::relative_errors(m, {{"u_x", -2.0}, {"u u_x", {0.0, -0.25}}});
  EXPECT_DOUBLE_EQ(e[0], 0.5);
  EXPECT_DOUBLE_EQ(e[1], 1.0);
}

TEST(TrainStRidge, RejectsBadOptions) {
  const pde::LinearSystem s = pde::build_linear_system(manufactured_linear_field(), pde::LibrarySpec{});
  pde::TrainStRidge tr;
  tr.split = 1.0;
  CTRLKIT_EXPECT_INVALID((void)tr(s), "split must be in (0, 1)");
  tr = {};
  tr.tolerance_step = 0.0;
  CTRLKIT_EXPECT_INVALID((void)tr(s), "tolerance_step must be > 0");
}

// Gap 5 of docs/errors.md: TrainSTRidge's least-squares start ran `Stlsq` with `unbias = false`, whose
// status could not be `rank_deficient`, and that start can be the returned fit. Here it is: a system with
// a duplicated column (u_x twice) and exact data u_t = u_x + u_xx, no l0 penalty and a tolerance step so
// large that every STRidge fit is zero (score ||u_t||, worse than the start's ~0). The start is the
// minimum-norm split of u_x's coefficient between the twins (0.5 each: the columns are equal) and is now
// reported as `rank_deficient`.
TEST(TrainStRidge, RankDeficientLeastSquaresStartIsReported) {
  const Eigen::Index n = 200;
  pde::LinearSystem s;
  s.theta.resize(n, 3);
  s.rhs.resize(n, 1);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double a = std::sin(0.1 * double(i)), b = std::cos(0.37 * double(i));
    s.theta.row(i) << a, a, b;
    s.rhs(i, 0) = a + b;
    s.x_index.push_back(i);
    s.t_index.push_back(0);
  }
  for (const char* name : {"u_x", "u_x (copy)", "u_xx"}) s.terms.push_back(pde::LibraryTerm{{1}, 0, 1, name});
  s.targets = {"u_t"};
  pde::TrainStRidge tr;
  tr.l0_penalty = 0.0;
  tr.tolerance_step = 1e6;
  tr.max_iter = 3;
  const pde::TrainStRidge::Result r = tr(s);
  EXPECT_EQ(r.tolerance, 0.0);  // the least-squares start won
  EXPECT_EQ(r.fit.status, ctrlkit::Status::rank_deficient);
  EXPECT_NEAR(r.fit.coefficients(0, 0), 0.5, 1e-8);
  EXPECT_NEAR(r.fit.coefficients(1, 0), 0.5, 1e-8);
  EXPECT_NEAR(r.fit.coefficients(2, 0), 1.0, 1e-8);
}

// ---- Block-by-block rows and the streamed fit ----

// max |a - b| / max |b|.
double relative_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

// The system's rows are evaluated block by block of times (8 times of the 512 x 31 KdV block here, so
// 4 blocks, the first and last with the one-sided finite-difference stencils at the grid's ends): each
// column equals the product of whole-grid derivatives at the points. The arithmetic is the same (the
// same weights summed in the same order), so the values should agree exactly; 1e-14 leaves rounding.
TEST(PdeFind, BlockRowsEqualTheWholeGridDerivatives) {
  const pde::FieldData u = pde_test::load_reference("kdv", false);
  pde::SystemOptions opts[2];
  opts[1].space = {pde::DerivativeMethod::polynomial, false, 5, 20};
  opts[1].time = {pde::DerivativeMethod::polynomial, false, 4, 10};
  opts[1].samples = 3000;
  opts[1].seed = 5;
  for (const pde::SystemOptions& opt : opts) {
    const pde::LinearSystem s = pde::build_linear_system(u, pde::LibrarySpec{}, opt);
    const Eigen::MatrixXd& f = u.real(0);
    const Eigen::MatrixXd ut = pde::derivative(f, pde::Axis::t, 1, u.t().step, opt.time);
    const Eigen::MatrixXd uxxx = pde::derivative(f, pde::Axis::x, 3, u.x().step, opt.space);
    const Eigen::Index mt = opt.time.margin(1), mx = opt.space.margin(3);
    Eigen::MatrixXd expected(s.points(), 2), got(s.points(), 2);
    int col = -1;
    for (int j = 0; j < s.features(); ++j)
      if (s.terms[std::size_t(j)].name == "u^2 u_xxx") col = j;
    ASSERT_GE(col, 0);
    for (Eigen::Index k = 0; k < s.points(); ++k) {
      const Eigen::Index x = s.x_index[std::size_t(k)], t = s.t_index[std::size_t(k)];
      expected(k, 0) = ut(x, t - mt);
      expected(k, 1) = f(x, t) * f(x, t) * uxxx(x - mx, t);
      got(k, 0) = s.rhs(k, 0);
      got(k, 1) = s.theta(k, col);
    }
    EXPECT_LE(relative_difference(got, expected), 1e-14);
  }
}

// `identify(field, spec, TrainStRidge)` forms no Theta, and TrainStRidge on a system accumulates its
// training and test statistics in one pass: both give the fit of TrainStRidge's search on the 0/1-weighted
// statistics of the formed system (`normal_equations(s, &subset)`), up to the order of the sums. The
// coefficients' bound 1e-9 (relative) is rounding amplified by the condition of the 2-term refit and of
// the ridge solves on 12 columns (cond(Theta) 1.1e3-1.6e4 here); measured 0.7e-15 to 5.8e-15. Real (KdV,
// finite differences, and polynomials on a subsample) and complex (Schrodinger, V u) fields.
TEST(TrainStRidge, StreamedAndOnePassFitsEqualTheWeightedStatisticsFit) {
  struct Case {
    pde::FieldData u;
    pde::LibrarySpec spec;
    pde::SystemOptions opt;
  };
  std::vector<Case> cases;
  cases.push_back({pde_test::load_reference("kdv", false), {}, {}});
  Case subsampled = cases[0];
  cases.push_back(std::move(subsampled));
  cases[1].opt.space = {pde::DerivativeMethod::polynomial, false, 5, 20};
  cases[1].opt.time = {pde::DerivativeMethod::polynomial, false, 4, 10};
  cases[1].opt.samples = 5000;
  const pde::FieldData schr = pde_test::load_reference("schrodinger", true);
  pde::LibrarySpec spec_s;
  spec_s.derivative_order = 2;
  Eigen::VectorXd v(schr.x().size);
  for (Eigen::Index i = 0; i < v.size(); ++i) v(i) = 0.5 * schr.x()[i] * schr.x()[i];
  spec_s.known.push_back({"V", v});
  cases.push_back({schr, spec_s, {}});
  for (const Case& c : cases) {
    const pde::TrainStRidge opt{};
    const pde::LinearSystem s = pde::build_linear_system(c.u, c.spec, c.opt);
    const std::vector<char> mask = opt.training_mask(s.points());
    std::vector<Eigen::Index> train, test;
    for (Eigen::Index k = 0; k < s.points(); ++k) (mask[std::size_t(k)] ? train : test).push_back(k);
    const pde::TrainStRidge::Result weighted =
        opt.search(pde::normal_equations(s, &train), pde::normal_equations(s, &test));
    const pde::TrainStRidge::Result one_pass = opt(s);
    const pde::PdeModel streamed = pde::identify(c.u, c.spec, opt, c.opt);
    const pde::PdeModel formed = pde::make_model(s, weighted.fit);
    ASSERT_GE(formed.active_terms(), 2) << formed.equation(0, 6);
    EXPECT_EQ(streamed.equation(0, 6), formed.equation(0, 6));
    EXPECT_EQ((one_pass.fit.coefficients.array() != 0.0).count(),
              (weighted.fit.coefficients.array() != 0.0).count());
    EXPECT_LE(relative_difference(one_pass.fit.coefficients, weighted.fit.coefficients), 1e-9);
    const Eigen::MatrixXcd& a = streamed.coefficients;
    EXPECT_LE((a - formed.coefficients).cwiseAbs().maxCoeff() / formed.coefficients.cwiseAbs().maxCoeff(),
              1e-9);
    EXPECT_EQ(streamed.terms.size(), formed.terms.size());
  }
}

}  // namespace

namespace {

// TrainSTRidge's search with every solve on the rows by Householder QR (no Gram matrix): the reference
// for the Gram-based `TrainStRidge` on an ill-conditioned library. Columns scaled to unit norm; STRidge =
// ridge on the support ([X_S; sqrt(lambda) I] by QR), threshold, repeat until the support is unchanged;
// least-squares refit on the support (QR). Scores on the test rows with the given L0 penalty.
Eigen::VectorXd rowwise_train_stridge(const Eigen::MatrixXd& theta, const Eigen::VectorXd& y,
                                      const std::vector<char>& train, const pde::TrainStRidge& o) {
  std::vector<Eigen::Index> tr, te;
  for (Eigen::Index k = 0; k < theta.rows(); ++k) (train[std::size_t(k)] ? tr : te).push_back(k);
  const Eigen::MatrixXd xt = theta(tr, Eigen::all), xs = theta(te, Eigen::all);
  const Eigen::VectorXd yt = y(tr), ys = y(te);
  const Eigen::Index p = theta.cols();
  const Eigen::VectorXd d = xt.colwise().norm().cwiseInverse().transpose();
  const Eigen::MatrixXd xn = xt * d.asDiagonal();
  const auto solve = [&](const std::vector<Eigen::Index>& s, double lam) {
    const Eigen::Index m = Eigen::Index(s.size());
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(xn.rows() + m, m);
    a.topRows(xn.rows()) = xn(Eigen::all, s);
    a.bottomRows(m) = std::sqrt(lam) * Eigen::MatrixXd::Identity(m, m);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(xn.rows() + m);
    b.head(xn.rows()) = yt;
    return Eigen::VectorXd(a.householderQr().solve(b));
  };
  const auto stridge = [&](double tol, double lam, int iters, bool unbias) {
    std::vector<Eigen::Index> s(static_cast<std::size_t>(p));
    std::iota(s.begin(), s.end(), Eigen::Index(0));
    Eigen::VectorXd w = Eigen::VectorXd::Zero(p);
    for (int k = 0; k < iters && !s.empty(); ++k) {
      const Eigen::VectorXd ws = solve(s, lam);
      w.setZero();
      std::vector<Eigen::Index> next;
      for (std::size_t i = 0; i < s.size(); ++i)
        if (std::abs(ws(Eigen::Index(i))) >= tol) {
          next.push_back(s[i]);
          w(s[i]) = ws(Eigen::Index(i));
        }
      const bool same = next.size() == s.size();
      s = next;
      if (same) break;
    }
    if (unbias && !s.empty()) {
      const Eigen::VectorXd ws = solve(s, 0.0);
      w.setZero();
      for (std::size_t i = 0; i < s.size(); ++i) w(s[i]) = ws(Eigen::Index(i));
    }
    return Eigen::VectorXd(d.asDiagonal() * w);
  };
  const double eta = o.l0_penalty;  // given (the default 0.001 cond(Theta) needs the Gram or an SVD)
  const auto score = [&](const Eigen::VectorXd& xi) {
    return (ys - xs * xi).norm() + eta * double((xi.array() != 0.0).count());
  };
  Eigen::VectorXd best = stridge(0.0, 0.0, 1, false);
  double best_score = score(best), tol = o.tolerance_step, dtol = o.tolerance_step;
  for (int it = 0; it < o.max_iter; ++it) {
    const Eigen::VectorXd w = stridge(tol, o.lambda, o.stridge_iter, true);
    const double e = score(w);
    if (e <= best_score) {
      best_score = e;
      best = w;
      tol += dtol;
    } else {
      tol = std::max(0.0, tol - 2.0 * dtol);
      dtol = 2.0 * dtol / double(o.max_iter - it);
      tol += dtol;
    }
  }
  return best;
}

// The Gram-based TrainSTRidge against the row-wise QR reference above on an ill-conditioned library:
// the KdV block with monomials to degree 5 times derivatives to 3 (24 terms, cond(Theta) 7.9e6 measured
// by an SVD), 4000 random points. L0 penalty 0.1, as the example's clean KdV fit (the default
// 0.001 cond(Theta) = 7.9e3 would leave u_t = 0 in both).
// The Gram squares the condition number, but TrainSTRidge solves it after scaling the columns to unit
// norm (what remains is the collinearity of the columns) with the ridge lambda = 1e-5 added, and the
// final refit is on the selected support only, whose condition is small; so the Gram gives the support
// and coefficients of the row-wise solves. Bound: the same support (5 terms here), coefficients to 1e-6
// relative (measured 8.7e-13).
TEST(TrainStRidge, GramFitEqualsTheRowWiseQrFitOnAnIllConditionedLibrary) {
  const pde::FieldData u = pde_test::load_reference("kdv", false);
  pde::LibrarySpec spec;
  spec.degree = 5;
  pde::SystemOptions opt;
  opt.samples = 4000;
  const pde::LinearSystem s = pde::build_linear_system(u, spec, opt);
  pde::TrainStRidge o{};
  o.l0_penalty = 0.1;
  const Eigen::VectorXd gram = o(s).fit.coefficients.col(0);
  const Eigen::VectorXd rows = rowwise_train_stridge(s.theta, s.rhs.col(0), o.training_mask(s.points()), o);
  std::printf("support %lld, max relative difference %.3g\n",
              static_cast<long long>((gram.array() != 0.0).count()),
              (gram - rows).cwiseAbs().maxCoeff() / rows.cwiseAbs().maxCoeff());
  ASSERT_GE((rows.array() != 0.0).count(), 1);
  for (Eigen::Index j = 0; j < gram.size(); ++j)
    EXPECT_EQ(gram(j) != 0.0, rows(j) != 0.0) << s.terms[std::size_t(j)].name;
  EXPECT_LE((gram - rows).cwiseAbs().maxCoeff(), 1e-6 * rows.cwiseAbs().maxCoeff());
}

}  // namespace
