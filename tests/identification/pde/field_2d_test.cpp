// SPDX-License-Identifier: BSD-3-Clause
// Fields u(x, y, t): derivatives along x and y against analytic ones, the 2-D library's terms and
// values, exact recovery of a manufactured 2-D PDE (whole grid and a random subsample), bad input.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/identification/pde.hpp>
#include <ctrlkit/identification/sindy/optimizers/stlsq.hpp>

#include "identification/pde/pde_test_support.hpp"

namespace {

namespace pde = ctrlkit::identification::pde;
namespace sindy = ctrlkit::identification::sindy;
using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double f2d_pi = std::numbers::pi;

// g(x_i, y_j, t_k) at row i + nx j, column k.
template <class G>
MatrixXd f2d_sample(const VectorXd& x, const VectorXd& y, const VectorXd& t, G g) {
  MatrixXd out(x.size() * y.size(), t.size());
  for (Eigen::Index k = 0; k < t.size(); ++k)
    for (Eigen::Index j = 0; j < y.size(); ++j)
      for (Eigen::Index i = 0; i < x.size(); ++i) out(i + x.size() * j, k) = g(x(i), y(j), t(k));
  return out;
}

VectorXd f2d_periodic(Eigen::Index n) {
  return VectorXd::LinSpaced(n, 0.0, 2.0 * f2d_pi * double(n - 1) / double(n));
}

// f = sin x cos 2y e^{-t} + 0.3 cos(x + y): u_x, u_y, u_xy in closed form.
double f2d_f(double x, double y, double t) {
  return std::sin(x) * std::cos(2 * y) * std::exp(-t) + 0.3 * std::cos(x + y);
}
double f2d_fx(double x, double y, double t) {
  return std::cos(x) * std::cos(2 * y) * std::exp(-t) - 0.3 * std::sin(x + y);
}
double f2d_fy(double x, double y, double t) {
  return -2 * std::sin(x) * std::sin(2 * y) * std::exp(-t) - 0.3 * std::sin(x + y);
}
double f2d_fxy(double x, double y, double t) {
  return -2 * std::cos(x) * std::sin(2 * y) * std::exp(-t) - 0.3 * std::cos(x + y);
}

TEST(PdeField2d, SpectralDerivativesAlongXAndYMatchTheAnalyticOnes) {
  // nx != ny so that a mix-up of the axes or of the layout i + nx j fails.
  const VectorXd x = f2d_periodic(16), y = f2d_periodic(20), t = VectorXd::LinSpaced(3, 0.0, 1.0);
  const MatrixXd f = f2d_sample(x, y, t, f2d_f);
  const pde::Differentiation spectral{pde::DerivativeMethod::spectral};
  const double hx = x(1) - x(0), hy = y(1) - y(0);
  const MatrixXd fx = pde::derivative_2d(f, 16, 20, pde::Axis2d::x, 1, hx, spectral);
  const MatrixXd fy = pde::derivative_2d(f, 16, 20, pde::Axis2d::y, 1, hy, spectral);
  const MatrixXd fxy = pde::derivative_2d(fx, 16, 20, pde::Axis2d::y, 1, hy, spectral);
  // Band-limited data (|k| <= 2 on 16 and 20 points): exact to rounding (~1e-15).
  EXPECT_LT((fx - f2d_sample(x, y, t, f2d_fx)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((fy - f2d_sample(x, y, t, f2d_fy)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((fxy - f2d_sample(x, y, t, f2d_fxy)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(PdeField2d, FiniteDifferencesAlongYAreSecondOrder) {
  const VectorXd x = f2d_periodic(12), t = VectorXd::LinSpaced(2, 0.0, 1.0);
  double e[2];
  for (int r = 0; r < 2; ++r) {
    const Eigen::Index ny = r == 0 ? 40 : 80;
    const VectorXd y = VectorXd::LinSpaced(ny, 0.0, 2.0);  // not periodic: one-sided edge stencils
    const MatrixXd f = f2d_sample(x, y, t, f2d_f);
    const MatrixXd fy = pde::derivative_2d(f, 12, ny, pde::Axis2d::y, 1, y(1) - y(0));
    e[r] = (fy - f2d_sample(x, y, t, f2d_fy)).cwiseAbs().maxCoeff();
  }
  // Central and one-sided stencils are 2nd order: the error falls 4x a halving. At h = 0.025 the
  // one-sided edge error h^2 |f_yyy| / 3 <= 1.7e-3 dominates (|f_yyy| <= 8.3).
  EXPECT_NEAR(std::log2(e[0] / e[1]), 2.0, 0.2);
  EXPECT_LT(e[1], 4e-3);
}

TEST(PdeField2d, LibraryNamesTheMixedDerivativesAndTheLaplacian) {
  const VectorXd x = f2d_periodic(8), t = VectorXd::LinSpaced(2, 0.0, 1.0);
  const pde::FieldData2d u(x, x, t, {MatrixXd::Zero(64, 2), MatrixXd::Zero(64, 2)});
  pde::LibrarySpec2d spec;
  spec.degree = 1;
  spec.derivative_order = 2;
  std::vector<std::string> names;
  for (const pde::LibraryTerm& term : pde::library_terms_2d(u, spec)) names.push_back(term.name);
  ASSERT_EQ(names.size(), 33u);  // (1 + u + v) x (1 + 2 fields x 5 derivatives)
  EXPECT_EQ(names[0], "1");
  EXPECT_EQ(names[1], "u_x");
  EXPECT_EQ(names[4], "u_xy");
  EXPECT_EQ(names[6], "v_x");
  EXPECT_EQ(names[11], "u");
  EXPECT_EQ(names[16], "u u_yy");
  EXPECT_EQ(names[32], "v v_yy");
  spec.laplacian = true;
  spec.constant = false;
  spec.known = {pde::KnownField2d{"a", MatrixXd::Ones(64, 2)}};
  names.clear();
  for (const pde::LibraryTerm& term : pde::library_terms_2d(u, spec)) names.push_back(term.name);
  ASSERT_EQ(names.size(), 4u * 7u - 1u);  // (1 + a + u + v) x (1 + 2 x 3), no "1"
  EXPECT_EQ(names[0], "u_x");
  EXPECT_EQ(names[2], "lap(u)");
  EXPECT_EQ(names[6], "u");
  EXPECT_EQ(names[13], "v");
  EXPECT_EQ(names[20], "a");
  EXPECT_EQ(names[23], "a lap(u)");
}

// u_t = a u_x + b u_y + c u_xy + 0.1 u_xx + 0.2 u_yy: each mode cos(kx x + ky y + phi) evolves with
// sigma = i (a kx + b ky) - c kx ky - 0.1 kx^2 - 0.2 ky^2 (five modes: no term is a combination of others).
constexpr double f2d_a = -0.5, f2d_b = 0.3, f2d_c = 0.05;
double f2d_manufactured(double x, double y, double t) {
  const int modes[5][2] = {{1, 0}, {0, 1}, {1, 1}, {2, -1}, {1, 2}};
  double u = 0.0;
  for (int m = 0; m < 5; ++m) {
    const double kx = modes[m][0], ky = modes[m][1];
    const double re = -f2d_c * kx * ky - 0.1 * kx * kx - 0.2 * ky * ky, im = f2d_a * kx + f2d_b * ky;
    u += std::exp(re * t) * std::cos(kx * x + ky * y + im * t + 0.7 * m) / (1.0 + m);
  }
  return u;
}

pde::FieldData2d f2d_manufactured_field() {
  const VectorXd x = f2d_periodic(16), y = f2d_periodic(20), t = VectorXd::LinSpaced(30, 0.0, 0.29);
  return pde::FieldData2d(x, y, t, {f2d_sample(x, y, t, f2d_manufactured)});
}

// Spectral in x and y; u_t by the degree-6 polynomial over 13 points (error O(dt^6) ~ 1e-12).
pde::SystemOptions f2d_exact_derivatives() {
  pde::SystemOptions opt;
  opt.space.method = pde::DerivativeMethod::spectral;
  opt.time = pde::Differentiation{pde::DerivativeMethod::polynomial, false, 6, 6};
  return opt;
}

void f2d_expect_recovered(const pde::PdeModel& m) {
  // Derivative errors ~1e-12 (u_t, degree-6 fit) and rounding (spectral) in a well-conditioned
  // 5-term fit: 1e-8 leaves room for the conditioning.
  EXPECT_EQ(m.active_terms(), 5) << m.equation(0, 6);
  EXPECT_NEAR(m.coefficient("u_x").real(), f2d_a, 1e-8);
  EXPECT_NEAR(m.coefficient("u_y").real(), f2d_b, 1e-8);
  EXPECT_NEAR(m.coefficient("u_xy").real(), f2d_c, 1e-8);
  EXPECT_NEAR(m.coefficient("u_xx").real(), 0.1, 1e-8);
  EXPECT_NEAR(m.coefficient("u_yy").real(), 0.2, 1e-8);
}

TEST(PdeField2d, RecoversAManufactured2dPdeExactly) {
  pde::LibrarySpec2d spec;
  spec.degree = 2;
  const pde::LinearSystem s =
      pde::build_linear_system_2d(f2d_manufactured_field(), spec, f2d_exact_derivatives());
  ASSERT_EQ(s.features(), 18);
  EXPECT_EQ(s.points(), 16 * 20 * (30 - 12));
  sindy::Stlsq stlsq;
  stlsq.threshold = 0.02;
  stlsq.alpha = 0.0;
  const pde::PdeModel m = pde::identify(s, stlsq);
  f2d_expect_recovered(m);
  EXPECT_EQ(m.equation(), "u_t = -0.500 u_x + 0.300 u_y + 0.100 u_xx + 0.050 u_xy + 0.200 u_yy");
}

TEST(PdeField2d, RecoversTheManufacturedPdeFromARandomSubsample) {
  pde::LibrarySpec2d spec;
  spec.degree = 2;
  pde::SystemOptions opt = f2d_exact_derivatives();
  opt.samples = 300;
  opt.seed = 7;
  const pde::LinearSystem s = pde::build_linear_system_2d(f2d_manufactured_field(), spec, opt);
  ASSERT_EQ(s.points(), 300);
  std::set<Eigen::Index> distinct;
  for (Eigen::Index k = 0; k < 300; ++k) {
    const std::size_t q = std::size_t(k);
    EXPECT_TRUE(s.x_index[q] < 16 && s.y_index[q] < 20 && s.t_index[q] >= 6 && s.t_index[q] < 24);
    distinct.insert(s.x_index[q] + 16 * (s.y_index[q] + 20 * s.t_index[q]));
  }
  EXPECT_EQ(distinct.size(), 300u);
  // Each row holds the exact derivatives at its own point: u_xy there against the closed form.
  const pde::FieldData2d u = f2d_manufactured_field();
  const double hx = u.x().step, hy = u.y().step, ht = u.t().step;
  const std::size_t q = 123;
  const double x = double(s.x_index[q]) * hx, y = double(s.y_index[q]) * hy, t = double(s.t_index[q]) * ht;
  const double e = 1e-4;  // central differences of the closed form: error ~e^2 ~ 1e-8
  const double uxy = (f2d_manufactured(x + e, y + e, t) - f2d_manufactured(x + e, y - e, t) -
                      f2d_manufactured(x - e, y + e, t) + f2d_manufactured(x - e, y - e, t)) /
                     (4 * e * e);
  EXPECT_NEAR(s.theta(123, 4), uxy, 1e-6);
  sindy::Stlsq stlsq;
  stlsq.threshold = 0.02;
  stlsq.alpha = 0.0;
  f2d_expect_recovered(pde::identify(s, stlsq));
}

TEST(PdeField2d, BadInputNamesTheProblem) {
  const VectorXd x = f2d_periodic(8), t = VectorXd::LinSpaced(4, 0.0, 1.0);
  CTRLKIT_EXPECT_INVALID((void)pde::FieldData2d(x, x, t, {MatrixXd::Zero(63, 4)}),
                         "ctrlkit::identification::pde::FieldData2d: field u: expected 64x4");
  CTRLKIT_EXPECT_INVALID((void)pde::derivative_2d(MatrixXd::Zero(63, 4), 8, 8, pde::Axis2d::y, 1, 0.1),
                         "ctrlkit::identification::pde::derivative_2d: rows: expected nx ny = 64");
  const pde::FieldData2d u(x, x, t, {MatrixXd::Zero(64, 4)});
  pde::SystemOptions opt;
  opt.samples = 1000;
  CTRLKIT_EXPECT_INVALID((void)pde::build_linear_system_2d(u, pde::LibrarySpec2d{}, opt),
                         "ctrlkit::identification::pde::build_linear_system_2d: samples must be in [0, 256]");
  opt.samples = 3;
  CTRLKIT_EXPECT_INVALID((void)pde::build_linear_system_2d(u, pde::LibrarySpec2d{}, opt),
                         "the library has 24 terms but there are only 3 sample points");
  pde::LibrarySpec2d spec;
  spec.known = {pde::KnownField2d{"a", MatrixXd::Zero(64, 3)}};
  CTRLKIT_EXPECT_INVALID((void)pde::library_terms_2d(u, spec),
                         "ctrlkit::identification::pde::library_terms_2d: known field a: expected 64x4");
}

// build_linear_system_2d differentiates block by block of times (12 times of 16 x 20 nodes here: 2
// blocks) and gathers at the points: u_xy, lap(u) and u_t equal `derivative_2d` and `derivative` on the
// whole grid at every point (the same arithmetic, so they should agree exactly; 1e-14 relative leaves
// rounding).
// Spectral and finite-difference space derivatives, all points and a subsample.
TEST(PdeField2d, BlockDerivativesEqualTheWholeGridOnes) {
  const pde::FieldData2d u = f2d_manufactured_field();
  const Eigen::Index nx = u.x().size, ny = u.y().size;
  pde::SystemOptions opts[2] = {f2d_exact_derivatives(), {}};
  opts[1].samples = 500;
  opts[1].seed = 3;
  for (const bool lap : {false, true})
    for (const pde::SystemOptions& opt : opts) {
      pde::LibrarySpec2d spec;
      spec.degree = 1;
      spec.laplacian = lap;
      const pde::LinearSystem s = pde::build_linear_system_2d(u, spec, opt);
      const MatrixXd& f = u.field(0);
      const MatrixXd ux = pde::derivative_2d(f, nx, ny, pde::Axis2d::x, 1, u.x().step, opt.space);
      const MatrixXd uxy = pde::derivative_2d(ux, nx, ny, pde::Axis2d::y, 1, u.y().step, opt.space);
      const MatrixXd uxx = pde::derivative_2d(f, nx, ny, pde::Axis2d::x, 2, u.x().step, opt.space);
      const MatrixXd uyy = pde::derivative_2d(f, nx, ny, pde::Axis2d::y, 2, u.y().step, opt.space);
      const MatrixXd ut = pde::derivative(f, pde::Axis::t, 1, u.t().step, opt.time);
      const Eigen::Index mt = opt.time.margin(1);
      const auto column = [&](const std::string& name) {
        for (int j = 0; j < s.features(); ++j)
          if (s.terms[std::size_t(j)].name == name) return j;
        ADD_FAILURE() << "no term " << name;
        return 0;
      };
      const int c2 = lap ? column("u lap(u)") : column("u u_xy");
      double worst = 0.0, scale = 0.0;
      for (Eigen::Index k = 0; k < s.points(); ++k) {
        const std::size_t q = std::size_t(k);
        const Eigen::Index node = s.x_index[q] + nx * s.y_index[q], t = s.t_index[q];
        const double second = lap ? uxx(node, t) + uyy(node, t) : uxy(node, t);
        const double expected[2] = {ut(node, t - mt), f(node, t) * second};
        const double got[2] = {s.rhs(k, 0), s.theta(k, c2)};
        for (int e = 0; e < 2; ++e) {
          worst = std::max(worst, std::abs(got[e] - expected[e]));
          scale = std::max(scale, std::abs(expected[e]));
        }
      }
      EXPECT_LE(worst, 1e-14 * scale) << (lap ? "lap" : "u_xy");
    }
}

}  // namespace
