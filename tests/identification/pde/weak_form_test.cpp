// SPDX-License-Identifier: BSD-3-Clause
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/identification/pde.hpp>
#include <ctrlkit/identification/sindy/optimizers/stlsq.hpp>

#include "identification/pde/pde_test_support.hpp"

namespace {

namespace pde = ctrlkit::identification::pde;
namespace sindy = ctrlkit::identification::sindy;

// int_{-1}^{1} (1 - s^2)^p ds = 2^(2p+1) (p!)^2 / (2p+1)!  (a Beta function).
double test_function_integral(int p) {
  double v = std::pow(2.0, 2 * p + 1);
  for (int i = 1; i <= p; ++i) v *= double(i) / double(p + i);
  return v / double(2 * p + 1);
}

TEST(WeakForm, TestFunctionQuadrature) {
  // Closed-form derivatives against the hand-differentiated ones at s = 0.3, p = 5:
  // phi' = -2 p s b^(p-1), phi'' = -2 p b^(p-1) + 4 p (p-1) s^2 b^(p-2), b = 1 - s^2.
  const double s = 0.3, b = 1.0 - s * s;
  EXPECT_NEAR(pde::test_function(s, 5, 0), std::pow(b, 5), 1e-15);
  EXPECT_NEAR(pde::test_function(s, 5, 1), -10.0 * s * std::pow(b, 4), 1e-14);
  EXPECT_NEAR(pde::test_function(s, 5, 2), -10.0 * std::pow(b, 4) + 80.0 * s * s * std::pow(b, 3), 1e-13);
  EXPECT_EQ(pde::test_function(s, 2, 5), 0.0);  // degree 4
  // Trapezoid on 2h + 1 nodes of [-H, H]: phi vanishes with its first p - 1 derivatives at +-H, so
  // by Euler-Maclaurin the error is O((1/h)^(p+1)); p = 8, h = 20: ~2e-12 relative, bound 1e-10.
  const double step = 0.05;
  const Eigen::Index h = 20;
  const Eigen::VectorXd w0 = pde::test_function_weights(h, step, 8, 0);
  EXPECT_NEAR(w0.sum() / (double(h) * step * test_function_integral(8)), 1.0, 1e-10);
  // int phi^(k) x^k dx = (-1)^k k! int phi dx (k times by parts). The integrand phi^(k) x^k is a
  // polynomial vanishing to order p - k at +-H, so by Euler-Maclaurin the trapezoid error is
  // c h^-q with q the least even number > p - k (8, 8, 6, 6 for k = 1..4): checked as the observed
  // order between h = 20 and h = 40 (measured 7.93, 7.97, 5.89, 5.96; errors at h = 20 1e-9 .. 4e-5).
  const auto monomial_error = [&](Eigen::Index hh, int k) {
    const double st = 1.0 / double(hh);
    double factorial = 1.0;
    for (int i = 2; i <= k; ++i) factorial *= i;
    const Eigen::VectorXd v0 = pde::test_function_weights(hh, st, 8, 0),
                          vk = pde::test_function_weights(hh, st, 8, k);
    double sum = 0.0;
    for (Eigen::Index i = 0; i <= 2 * hh; ++i) sum += vk(i) * std::pow(double(i - hh) * st, k);
    return std::abs(sum / ((k % 2 == 0 ? 1.0 : -1.0) * factorial * v0.sum()) - 1.0);
  };
  for (int k = 1; k <= 4; ++k) {
    const double e20 = monomial_error(20, k), e40 = monomial_error(40, k);
    const double order = std::log2(e20 / e40), expected = 2.0 * double((8 - k) / 2 + 1);
    std::printf("int phi^(%d) x^%d: error %.2e (h = 20), order %.2f\n", k, k, e20, order);
    EXPECT_NEAR(order, expected, 0.2) << "order " << k;
    EXPECT_LT(e20, 1e-4);
  }
  Eigen::VectorXd x(2 * h + 1);
  for (Eigen::Index i = 0; i <= 2 * h; ++i) x(i) = double(i - h) * step;
  // By parts on an analytic field, u = exp(sin x) on [0.4, 2.4]: int phi u^(k) = (-1)^k int phi^(k) u.
  // Both sides are trapezoid sums with the errors above (orders 10, 8, 8, 6: phi u^(k) vanishes to
  // order p, phi^(k) u to order p - k): measured 4.6e-10, 2.5e-8, 2.0e-6 for k = 1, 2, 3 (relative
  // to int phi |u^(k)|); bound 10x that.
  const double bound[4] = {0.0, 5e-9, 3e-7, 2e-5};
  for (int k = 1; k <= 3; ++k) {
    const Eigen::VectorXd wk = pde::test_function_weights(h, step, 8, k);
    double lhs = 0.0, rhs = 0.0, scale = 0.0;
    for (Eigen::Index i = 0; i <= 2 * h; ++i) {
      const double xi = 1.4 + x(i);
      lhs += w0(i) * pde_test::exp_sin(xi, k);
      scale += w0(i) * std::abs(pde_test::exp_sin(xi, k));
      rhs += (k % 2 == 0 ? 1.0 : -1.0) * wk(i) * pde_test::exp_sin(xi, 0);
    }
    std::printf("by parts, order %d: relative difference %.2e\n", k, std::abs(lhs - rhs) / scale);
    EXPECT_LT(std::abs(lhs - rhs) / scale, bound[k]) << "order " << k;
  }
}

// The manufactured field of the strong-form tests and its analytic derivatives: order 0..3 in x, or
// (order -1) u_t.
double manufactured_value(double x, double t, int order) {
  const double a[3] = {1.0, 0.6, 0.3}, phi[3] = {0.0, 1.0, 2.0}, k[3] = {1.0, 2.0, 4.0};
  double v = 0.0;
  for (int m = 0; m < 3; ++m) {
    const double omega = pde_test::alpha_true * k[m] - pde_test::gamma_true * k[m] * k[m] * k[m];
    const double e = a[m] * std::exp(-pde_test::beta_true * k[m] * k[m] * t),
                 th = k[m] * x + omega * t + phi[m];
    switch (order) {
      case -1:
        v += e * (-pde_test::beta_true * k[m] * k[m] * std::cos(th) - omega * std::sin(th));
        break;
      case 0:
        v += e * std::cos(th);
        break;
      case 1:
        v -= e * k[m] * std::sin(th);
        break;
      case 2:
        v -= e * k[m] * k[m] * std::cos(th);
        break;
      default:
        v += e * k[m] * k[m] * k[m] * std::sin(th);
    }
  }
  return v;
}

TEST(WeakForm, ColumnsAreWindowIntegralsOfTheStrongTerms) {
  const pde::FieldData u = pde_test::manufactured_linear_field();
  pde::WeakFormOptions opt;
  opt.windows = 12;
  const Eigen::Index hw = 20;
  opt.half_width_x = opt.half_width_t = hw;
  opt.power_x = opt.power_t = 12;
  const pde::LinearSystem s = pde::build_weak_system(u, pde::LibrarySpec{}, opt);
  // degree 2, derivatives to 3: the monomials 1, u, u^2 and their x-derivatives.
  const std::vector<std::string> names = {"1",   "u",     "u_x",      "u_xx",     "u_xxx",
                                          "u^2", "u u_x", "(u^2)_xx", "(u^2)_xxx"};
  ASSERT_EQ(s.features(), int(names.size()));
  for (int j = 0; j < s.features(); ++j) EXPECT_EQ(s.terms[std::size_t(j)].name, names[std::size_t(j)]);
  EXPECT_EQ(s.terms[7].outer_order, 2);
  EXPECT_EQ(s.points(), 12);
  // Reference: the window integral of phi times the analytic strong term, with the documented row
  // scale sqrt(nx nt / K) / (int phi). The by-parts side differs by the trapezoid errors of two
  // quadratures, O(h^-(p-k+1)) with p = 12, h = 20 (orders as above): measured 2.3e-10 of the
  // window integral of |u_xxx|; bound 1e-8.
  const Eigen::VectorXd wx = pde::test_function_weights(hw, u.x().step, 12, 0),
                        wt = pde::test_function_weights(hw, u.t().step, 12, 0);
  const double c = std::sqrt(double(u.x().size * u.t().size) / 12.0) / (wx.sum() * wt.sum());
  double worst = 0.0;
  for (Eigen::Index w = 0; w < s.points(); ++w) {
    double ref[5] = {0.0, 0.0, 0.0, 0.0, 0.0}, size = 0.0;  // u u_x, (u^2)_xx, u_xxx, u_t, |u_t|
    for (Eigen::Index i = 0; i <= 2 * hw; ++i)
      for (Eigen::Index j = 0; j <= 2 * hw; ++j) {
        const double x = u.x()[s.x_index[std::size_t(w)] - hw + i],
                     t = u.t()[s.t_index[std::size_t(w)] - hw + j];
        const double f = manufactured_value(x, t, 0), fx = manufactured_value(x, t, 1);
        const double q = c * wx(i) * wt(j);
        ref[0] += q * f * fx;
        ref[1] += q * (2.0 * f * manufactured_value(x, t, 2) + 2.0 * fx * fx);
        ref[2] += q * manufactured_value(x, t, 3);
        ref[3] += q * manufactured_value(x, t, -1);
        size += q * std::abs(manufactured_value(x, t, 3));
      }
    const double got[4] = {s.theta(w, 6), s.theta(w, 7), s.theta(w, 4), s.rhs(w, 0)};
    for (int m = 0; m < 4; ++m) worst = std::max(worst, std::abs(got[m] - ref[m]) / size);
  }
  std::printf("weak columns against the strong terms: %.2e\n", worst);
  EXPECT_LT(worst, 1e-8);
}

TEST(WeakForm, RecoversTheManufacturedPdeExactly) {
  // Windows of 33 x 31 points, p = 16, q = 12: the quadrature error O((1/h)^(p-k+1)) is ~1e-13, so
  // the fit is exact up to rounding amplified by the conditioning (bound 1e-8, as the strong form).
  pde::WeakFormOptions opt;
  opt.windows = 300;
  opt.half_width_x = 16;
  opt.half_width_t = 15;
  opt.power_x = 16;
  opt.power_t = 12;
  const pde::LinearSystem s =
      pde::build_weak_system(pde_test::manufactured_linear_field(), pde::LibrarySpec{}, opt);
  sindy::Stlsq stlsq;
  stlsq.threshold = 0.01;  // half the smallest true coefficient
  stlsq.alpha = 0.0;
  for (const pde::PdeModel& m : {pde::identify(s, stlsq), pde::identify(s, pde::TrainStRidge{})}) {
    std::printf("weak, manufactured: %s\n", m.equation(0, 10).c_str());
    EXPECT_EQ(m.active_terms(), 3) << m.equation(0, 6);
    EXPECT_NEAR(m.coefficient("u_x").real(), pde_test::alpha_true, 1e-8);
    EXPECT_NEAR(m.coefficient("u_xx").real(), pde_test::beta_true, 1e-8);
    EXPECT_NEAR(m.coefficient("u_xxx").real(), pde_test::gamma_true, 1e-8);
  }
}

// 1 % Gaussian noise (of the field's standard deviation), seed 1, on the paper's data blocks.
pde::FieldData noisy_reference(const std::string& name) {
  const pde::FieldData clean = pde_test::load_reference(name, false);
  Eigen::MatrixXd v = clean.real(0);
  const double sigma = 0.01 * std::sqrt((v.array() - v.mean()).square().mean());
  std::mt19937_64 gen(1);
  std::normal_distribution<double> normal;
  for (Eigen::Index k = 0; k < v.size(); ++k) v.data()[k] += sigma * normal(gen);
  const Eigen::VectorXd x =
      Eigen::VectorXd::LinSpaced(clean.x().size, clean.x()[0], clean.x()[clean.x().size - 1]);
  const Eigen::VectorXd t =
      Eigen::VectorXd::LinSpaced(clean.t().size, clean.t()[0], clean.t()[clean.t().size - 1]);
  return pde::FieldData(x, t, {v});
}

void expect_weak_identified(const char* name, const pde::FieldData& u, const pde::WeakFormOptions& opt,
                            const std::vector<std::pair<std::string, std::complex<double>>>& truth,
                            double tol) {
  const pde::PdeModel m =
      pde::identify(pde::build_weak_system(u, pde::LibrarySpec{}, opt), pde::TrainStRidge{});
  const std::vector<double> e = pde::relative_errors(m, truth);
  std::printf("%s, weak, 1 %% noise: %s, errors %.3f %%, %.3f %%\n", name, m.equation(0, 5).c_str(),
              100.0 * e[0], 100.0 * e[1]);
  EXPECT_EQ(m.active_terms(), int(truth.size())) << m.equation();
  for (std::size_t k = 0; k < e.size(); ++k) EXPECT_LT(e[k], tol) << truth[k].first;
}

// Bounds: 1 %, 2-5x the largest error over noise seeds 1..10 with these settings (Burgers 0.19 %,
// KdV 0.43 %), far below the strong form at this noise (Table 1: 0.8 % and 7 %) and far below the
// error of a wrong or missing term (100 %). The KdV block has 31 times, so its windows are 15 times
// long; with 21 (the default) TrainSTRidge's L0 penalty picks u u_x alone (docs/pde-find.md).
TEST(WeakForm, IdentifiesThePapersBurgersBlockAtOnePercentNoise) {
  expect_weak_identified("Burgers", noisy_reference("burgers"), pde::WeakFormOptions{},
                         {{"u u_x", -1.0}, {"u_xx", 0.1}}, 0.01);
}

TEST(WeakForm, IdentifiesThePapersKdvBlockAtOnePercentNoise) {
  pde::WeakFormOptions opt;
  opt.half_width_t = 7;
  expect_weak_identified("KdV", noisy_reference("kdv"), opt, {{"u u_x", -6.0}, {"u_xxx", -1.0}}, 0.01);
}

TEST(WeakForm, RejectsBadInput) {
  const pde::FieldData u = pde_test::manufactured_linear_field();  // 64 x 61
  pde::WeakFormOptions opt;
  opt.half_width_x = 32;
  CTRLKIT_EXPECT_INVALID((void)pde::build_weak_system(u, pde::LibrarySpec{}, opt),
                         "ctrlkit::identification::pde::build_weak_system: window larger than the grid: "
                         "expected 2 half_width_x + 1 <= 64 x points, got 65");
  opt = {};
  opt.half_width_t = 31;
  CTRLKIT_EXPECT_INVALID((void)pde::build_weak_system(u, pde::LibrarySpec{}, opt),
                         "expected 2 half_width_t + 1 <= 61 t points, got 63");
  opt = {};
  opt.half_width_x = 1;
  CTRLKIT_EXPECT_INVALID((void)pde::build_weak_system(u, pde::LibrarySpec{}, opt),
                         "half-widths: expected >= 2 points each, got 1 (x) and 10 (t)");
  opt = {};
  opt.power_x = 3;  // the library has u_xxx
  CTRLKIT_EXPECT_INVALID((void)pde::build_weak_system(u, pde::LibrarySpec{}, opt),
                         "power_x too small for the derivative order (the boundary terms would not vanish): "
                         "expected > 3, got 3");
  opt = {};
  opt.power_t = 1;
  CTRLKIT_EXPECT_INVALID((void)pde::build_weak_system(u, pde::LibrarySpec{}, opt), "expected > 1, got 1");
  opt = {};
  opt.windows = 4;  // 9 terms
  CTRLKIT_EXPECT_INVALID((void)pde::build_weak_system(u, pde::LibrarySpec{}, opt),
                         "windows: expected at least the library's 9 terms (else the regression is "
                         "underdetermined), got 4");
  opt = {};
  opt.placement = pde::WindowPlacement::random;
  opt.windows = 24 * 41 + 1;  // (64 - 40) x (61 - 20) admissible centres
  CTRLKIT_EXPECT_INVALID((void)pde::build_weak_system(u, pde::LibrarySpec{}, opt),
                         "windows: expected at most 984 (the centres whose window fits the grid), got 985");
  // Non-finite data cannot reach the weak form: the field data refuses it.
  Eigen::MatrixXd bad = u.real(0);
  bad(3, 4) = std::numeric_limits<double>::quiet_NaN();
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(64, u.x()[0], u.x()[63]);
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(61, u.t()[0], u.t()[60]);
  CTRLKIT_EXPECT_INVALID((void)pde::FieldData(x, t, {bad}),
                         "field u (x index, t index): expected finite entries");
  // Random placement draws distinct centres, reproducibly.
  opt.windows = 50;
  opt.seed = 7;
  const pde::LinearSystem a = pde::build_weak_system(u, pde::LibrarySpec{}, opt),
                          b = pde::build_weak_system(u, pde::LibrarySpec{}, opt);
  EXPECT_EQ(a.points(), 50);
  EXPECT_EQ(a.x_index, b.x_index);
  EXPECT_EQ(a.theta, b.theta);
}

}  // namespace
