// SPDX-License-Identifier: BSD-3-Clause
// The pseudo-spectral solvers against exact solutions (KdV soliton, Burgers by Cole-Hopf, NLS
// soliton), their conserved quantities, and their observed order in the step.
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <utility>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/identification/pde.hpp>
#include <ctrlkit/identification/pde/solvers.hpp>

#include "identification/pde/pde_test_support.hpp"

namespace {

namespace pde = ctrlkit::identification::pde;
using Eigen::VectorXd;

double solver_sech(double z) { return 1.0 / std::cosh(z); }

// Max-norm error of column j of a real simulation against `exact`.
double solver_error(const pde::Simulation& s, Eigen::Index j, const VectorXd& exact) {
  return (s.field->real(0).col(j) - exact).cwiseAbs().maxCoeff();
}

// The observed order log2(e(h) / e(h/2)).
double solver_order(double coarse, double fine) { return std::log2(coarse / fine); }

// KdV soliton u = (c/2) sech^2(sqrt(c)/2 (x - c t - x0)), c = 1, on 128 points of [-20, 20): at the
// boundary u ~ 1e-8 and the 2/3 rule keeps |k| < 6.7, where the soliton's spectrum is ~1e-9, so the
// spatial error is ~3e-8 (measured: the error stops falling there, at dt <= 0.0125).
VectorXd solver_kdv_soliton(const VectorXd& x, double t) {
  VectorXd u(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) u(i) = 0.5 * std::pow(solver_sech(0.5 * (x(i) - t + 2.0)), 2);
  return u;
}

TEST(PdeSolvers, KdvSolitonIsExactToFourthOrderInTheStep) {
  const pde::PeriodicDomain d{-20.0, 40.0, 128};
  const VectorXd x = d.nodes(), times = VectorXd::LinSpaced(5, 0.0, 4.0);
  double e[3];
  const double dts[3] = {0.1, 0.05, 0.025};
  for (int k = 0; k < 3; ++k) {
    const pde::Simulation s = pde::simulate_kdv(d, solver_kdv_soliton(x, 0.0), times, dts[k]);
    ASSERT_EQ(s.status, ctrlkit::Status::success);
    ASSERT_TRUE(s.field.has_value());
    EXPECT_EQ(s.steps, Eigen::Index(std::lround(4.0 / dts[k])));
    EXPECT_EQ(s.field->t().size, 5);
    EXPECT_NEAR(s.field->x().step, 40.0 / 128.0, 1e-14);
    e[k] = solver_error(s, 4, solver_kdv_soliton(x, 4.0));
  }
  // Measured 5.4e-5, 3.0e-6, 1.9e-7: bounded at 2.5x, far below the soliton's height 0.5.
  EXPECT_LT(e[2], 5e-7);
  // ETDRK4 is 4th order: measured 4.16 and 4.00 (the time error dominates the 3e-8 spatial one).
  EXPECT_NEAR(solver_order(e[0], e[1]), 4.0, 0.35);
  EXPECT_NEAR(solver_order(e[1], e[2]), 4.0, 0.35);
}

// Burgers by Cole-Hopf: phi = 2 + e^{-nu t} cos x + 0.5 e^{-4 nu t} cos(2x + 1) solves phi_t = nu phi_xx
// and stays >= 0.5, so u = -2 nu phi_x / phi solves u_t = -u u_x + nu u_xx on [0, 2 pi).
VectorXd solver_cole_hopf(const VectorXd& x, double t, double nu) {
  VectorXd u(x.size());
  const double e1 = std::exp(-nu * t), e2 = std::exp(-4.0 * nu * t);
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double phi = 2.0 + e1 * std::cos(x(i)) + 0.5 * e2 * std::cos(2.0 * x(i) + 1.0);
    const double phi_x = -e1 * std::sin(x(i)) - e2 * std::sin(2.0 * x(i) + 1.0);
    u(i) = -2.0 * nu * phi_x / phi;
  }
  return u;
}

TEST(PdeSolvers, BurgersMatchesColeHopfAtTheSampleTimes) {
  const double nu = 0.1;
  const pde::PeriodicDomain d{0.0, 2.0 * std::numbers::pi, 128};
  const VectorXd x = d.nodes();
  // Samples from t = 0.5 on: the solver first integrates from 0 to the first sample time.
  const VectorXd times = VectorXd::LinSpaced(4, 0.5, 2.0);
  double e[3];
  const double dts[3] = {0.25, 0.125, 0.0625};  // steps that divide the sampling interval 0.5
  for (int k = 0; k < 3; ++k) {
    const pde::Simulation s = pde::simulate_burgers(d, nu, solver_cole_hopf(x, 0.0, nu), times, dts[k]);
    ASSERT_EQ(s.status, ctrlkit::Status::success);
    EXPECT_DOUBLE_EQ(s.reached, 2.0);
    e[k] = 0.0;
    for (Eigen::Index j = 0; j < 4; ++j)
      e[k] = std::max(e[k], solver_error(s, j, solver_cole_hopf(x, times(j), nu)));
  }
  // Measured 1.8e-6, 1.3e-7, 8.6e-9 (max over the samples); |u| <= 0.22. Bound: 3x the finest.
  EXPECT_LT(e[2], 2.5e-8);
  EXPECT_NEAR(solver_order(e[0], e[1]), 4.0, 0.35);  // measured 3.79, 3.90
  EXPECT_NEAR(solver_order(e[1], e[2]), 4.0, 0.35);
}

// NLS bright soliton of u_t = i (0.5 u_xx + |u|^2 u): u = a sech(a (x - v t)) e^{i (v x + (a^2 - v^2) t /
// 2)}, mass int |u|^2 = 2a, energy int 0.5 |u_x|^2 - 0.5 |u|^4 = 0.5 (2 a v^2 + 2 a^3 / 3) - 2 a^3 / 3 = a
// v^2 - a^3 / 3.
Eigen::VectorXcd solver_nls_soliton(const VectorXd& x, double t, double a, double v) {
  Eigen::VectorXcd u(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i)
    u(i) = a * solver_sech(a * (x(i) - v * t)) * std::polar(1.0, v * x(i) + 0.5 * (a * a - v * v) * t);
  return u;
}

// Mass h sum |u|^2 and energy h sum (0.5 |u_x|^2 - 0.5 |u|^4) (u_x spectral) of column j.
std::pair<double, double> solver_nls_invariants(const pde::FieldData& f, Eigen::Index j) {
  const double h = f.x().step;
  const Eigen::MatrixXd re = f.real(0).col(j), im = f.imag(0).col(j);
  const pde::Differentiation spectral{pde::DerivativeMethod::spectral};
  const Eigen::MatrixXd rx = pde::derivative(re, pde::Axis::x, 1, h, spectral);
  const Eigen::MatrixXd ix = pde::derivative(im, pde::Axis::x, 1, h, spectral);
  const Eigen::ArrayXd a2 = re.array().square() + im.array().square();
  const double mass = h * a2.sum();
  const double energy = h * (0.5 * (rx.array().square() + ix.array().square()) - 0.5 * a2.square()).sum();
  return {mass, energy};
}

TEST(PdeSolvers, NlsSolitonIsExactToSecondOrderAndConservesMass) {
  // 256 points of [-20, 20): the soliton is 1e-13 at the boundary and its spectrum ~1e-13 at Nyquist.
  const pde::PeriodicDomain d{-20.0, 40.0, 256};
  const VectorXd x = d.nodes(), times = VectorXd::LinSpaced(3, 0.0, 2.0);
  const double a = 1.5, v = 0.5;
  double e[3];
  const double dts[3] = {0.02, 0.01, 0.005};
  for (int k = 0; k < 3; ++k) {
    const pde::Simulation s = pde::simulate_nls(d, solver_nls_soliton(x, 0.0, a, v), times, dts[k]);
    ASSERT_EQ(s.status, ctrlkit::Status::success);
    ASSERT_TRUE(s.field->is_complex());
    const Eigen::VectorXcd exact = solver_nls_soliton(x, 2.0, a, v);
    e[k] = 0.0;
    for (Eigen::Index i = 0; i < x.size(); ++i)
      e[k] = std::max(
          e[k], std::abs(std::complex<double>(s.field->real(0)(i, 2), s.field->imag(0)(i, 2)) - exact(i)));
    // Mass and energy against the analytic 2a and a v^2 - a^3 / 3 (= 3 and -0.75), at t = 0 (quadrature
    // and spectral u_x: exact to rounding for this resolved, decayed profile) and t = 2.
    const auto [m0, h0] = solver_nls_invariants(*s.field, 0);
    const auto [m1, h1] = solver_nls_invariants(*s.field, 2);
    EXPECT_NEAR(m0, 2.0 * a, 1e-12);
    EXPECT_NEAR(h0, a * v * v - a * a * a / 3.0, 1e-12);
    // Both split steps are unitary (|u| pointwise, |u_hat| modewise): mass to rounding (measured 1e-14).
    EXPECT_NEAR(m1 / m0, 1.0, 1e-12);
    // Energy drifts at O(h^2): measured 1.6e-6, 1.0e-7, 6.4e-9 relative (faster than h^2 for the soliton).
    EXPECT_LT(std::abs(h1 - h0) / std::abs(h0), 5e-6);
  }
  // Strang splitting is 2nd order: measured 1.3e-3, 3.3e-4, 8.2e-5 (orders 2.00, 2.00); |u| <= 1.5.
  EXPECT_LT(e[2], 2e-4);
  EXPECT_NEAR(solver_order(e[0], e[1]), 2.0, 0.1);
  EXPECT_NEAR(solver_order(e[1], e[2]), 2.0, 0.1);
}

TEST(PdeSolvers, NlsBreatherConservesMassAndEnergyToSecondOrder) {
  // u0 = 2 sech x: the N = 2 soliton (a breather of period pi / 2), mass 8, energy -28 / 3.
  const pde::PeriodicDomain d{-20.0, 40.0, 256};
  const VectorXd x = d.nodes(), times = VectorXd::LinSpaced(3, 0.0, 2.0);
  Eigen::VectorXcd u0(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) u0(i) = 2.0 * solver_sech(x(i));
  double drift[2];
  const double dts[2] = {0.01, 0.005};
  for (int k = 0; k < 2; ++k) {
    const pde::Simulation s = pde::simulate_nls(d, u0, times, dts[k]);
    ASSERT_EQ(s.status, ctrlkit::Status::success);
    const auto [m0, h0] = solver_nls_invariants(*s.field, 0);
    const auto [m1, h1] = solver_nls_invariants(*s.field, 2);
    EXPECT_NEAR(m0, 8.0, 1e-11);
    EXPECT_NEAR(h0, -28.0 / 3.0, 1e-11);
    EXPECT_NEAR(m1 / m0, 1.0, 1e-12);  // measured 4e-15
    drift[k] = std::abs(h1 - h0) / std::abs(h0);
  }
  // Measured 7.8e-6 and 2.0e-6 relative (order 1.97).
  EXPECT_LT(drift[1], 5e-6);
  EXPECT_NEAR(solver_order(drift[0], drift[1]), 2.0, 0.2);
}

TEST(PdeSolvers, KuramotoSivashinskyConservesTheMeanAndConvergesAtFourthOrder) {
  // Kassam & Trefethen's initial data cos(x/16) (1 + sin(x/16)) on [0, 32 pi), plus 0.2 so that the
  // conserved mean is not zero. 128 points, t in [0, 2]: a short horizon, before the chaotic growth
  // makes the step error grow (at t = 10 the observed order is 2.7-3.5, pre-asymptotic).
  const pde::PeriodicDomain d{0.0, 32.0 * std::numbers::pi, 128};
  const VectorXd x = d.nodes(), times = VectorXd::LinSpaced(2, 0.0, 2.0);
  VectorXd u0(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i)
    u0(i) = std::cos(x(i) / 16.0) * (1.0 + std::sin(x(i) / 16.0)) + 0.2;
  VectorXd u[3];
  const double dts[3] = {0.25, 0.125, 0.0625};
  for (int k = 0; k < 3; ++k) {
    const pde::Simulation s = pde::simulate_kuramoto_sivashinsky(d, u0, times, dts[k]);
    ASSERT_EQ(s.status, ctrlkit::Status::success);
    u[k] = s.field->real(0).col(1);
    // The mean is the k = 0 mode: L(0) = 0 and the nonlinear term (u^2/2)_x has no k = 0 part, so it
    // is kept to rounding (measured 6e-17; bound: 100 ulps of the mean's scale 1).
    EXPECT_NEAR(u[k].mean(), u0.mean(), 1e-14);
  }
  // No closed form: Richardson's estimate, the differences of successive halvings, fall at 2^4.
  const double d1 = (u[0] - u[1]).cwiseAbs().maxCoeff(), d2 = (u[1] - u[2]).cwiseAbs().maxCoeff();
  EXPECT_NEAR(solver_order(d1, d2), 4.0, 0.2);  // errors against dt/256: 1.4e-7, 8.9e-9, 5.6e-10 (3.98, 3.99)
  EXPECT_LT(d2, 2e-8);                          // max|u| = 2.6
}

TEST(PdeSolvers, KdvDataIsIdentifiedByPdeFind) {
  // Two solitons (heights 0.5 and 1, so they collide) on 128 points of [-20, 20), 41 samples of [0, 4]:
  // the solver's data must give back the PDE it integrated. Spectral x, degree-6 polynomial t.
  const pde::PeriodicDomain d{-20.0, 40.0, 128};
  const VectorXd x = d.nodes();
  VectorXd u0(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i)
    u0(i) = 0.5 * std::pow(solver_sech(0.5 * (x(i) + 5.0)), 2) +
            std::pow(solver_sech(std::sqrt(2.0) / 2.0 * (x(i) + 10.0)), 2);
  const pde::Simulation s = pde::simulate_kdv(d, u0, VectorXd::LinSpaced(41, 0.0, 4.0), 0.01);
  ASSERT_EQ(s.status, ctrlkit::Status::success);
  pde::SystemOptions opt;
  opt.space.method = pde::DerivativeMethod::spectral;
  opt.time = pde::Differentiation{pde::DerivativeMethod::polynomial, false, 6, 6};
  const pde::PdeModel m =
      pde::identify(pde::build_linear_system(*s.field, pde::LibrarySpec{}, opt), pde::TrainStRidge{});
  EXPECT_EQ(m.active_terms(), 2) << m.equation(0, 6);
  // Measured -6.00018 and -1.00071: the t polynomial's truncation error at the 0.1 sampling step.
  EXPECT_NEAR(m.coefficient("u u_x").real(), -6.0, 6e-3);
  EXPECT_NEAR(m.coefficient("u_xxx").real(), -1.0, 3e-3);
}

TEST(PdeSolvers, BlowUpIsAStatusNotNaNData) {
  // u_t = u_xxxx - u u_x: L = k^4 > 0, so exp(h L) overflows at once on 256 modes.
  pde::SemilinearPde unstable;
  unstable.linear[4] = 1.0;
  unstable.advection = -1.0;
  const pde::PeriodicDomain d;
  const VectorXd x = d.nodes();
  const pde::Simulation s =
      pde::etdrk4(unstable, d, VectorXd(x.array().sin()), VectorXd::LinSpaced(3, 0.0, 1.0), {0.01, true});
  EXPECT_EQ(s.status, ctrlkit::Status::integration_failure);
  EXPECT_FALSE(s.field.has_value());
  EXPECT_LT(s.reached, 1.0);
  EXPECT_GE(s.steps, 1);
}

TEST(PdeSolvers, RejectBadInputWithMessages) {
  const pde::PeriodicDomain d{0.0, 2.0 * std::numbers::pi, 16};
  const VectorXd u0 = d.nodes().array().sin(), times = VectorXd::LinSpaced(3, 0.0, 1.0);
  const Eigen::VectorXcd z0 = u0.cast<std::complex<double>>();
  CTRLKIT_EXPECT_INVALID((void)pde::simulate_kdv(pde::PeriodicDomain{0.0, -1.0, 16}, u0, times, 0.01),
                         "ctrlkit::identification::pde::simulate_kdv: domain length: expected > 0, got -1");
  CTRLKIT_EXPECT_INVALID(
      (void)pde::simulate_burgers(pde::PeriodicDomain{0.0, 1.0, 6}, 0.1, u0.head(6), times, 0.01),
      "ctrlkit::identification::pde::simulate_burgers: points: expected an even number >= 8, got 6");
  CTRLKIT_EXPECT_INVALID(
      (void)pde::simulate_burgers(pde::PeriodicDomain{0.0, 1.0, 15}, 0.1, u0.head(15), times, 0.01),
      "points: expected an even number >= 8, got 15");
  CTRLKIT_EXPECT_INVALID((void)pde::simulate_burgers(d, 0.0, u0, times, 0.01),
                         "ctrlkit::identification::pde::simulate_burgers: nu: expected > 0, got 0");
  CTRLKIT_EXPECT_INVALID(
      (void)pde::simulate_kuramoto_sivashinsky(d, u0, times, 0.0),
      "ctrlkit::identification::pde::simulate_kuramoto_sivashinsky: dt: expected > 0, got 0");
  CTRLKIT_EXPECT_INVALID((void)pde::simulate_nls(d, z0, times, -1.0),
                         "ctrlkit::identification::pde::simulate_nls: dt: expected > 0, got -1");
  CTRLKIT_EXPECT_INVALID((void)pde::simulate_kdv(d, u0.head(8), times, 0.01),
                         "initial data: expected 16 values (one per node), got 8");
  VectorXd bad = u0;
  bad(3) = std::numeric_limits<double>::quiet_NaN();
  CTRLKIT_EXPECT_INVALID((void)pde::simulate_kdv(d, bad, times, 0.01),
                         "simulate_kdv: initial data: expected finite values, got a NaN or infinity");
  Eigen::VectorXcd zbad = z0;
  zbad(2) = {0.0, std::numeric_limits<double>::infinity()};
  CTRLKIT_EXPECT_INVALID((void)pde::simulate_nls(d, zbad, times, 0.01),
                         "simulate_nls: initial data: expected finite values, got a NaN or infinity");
  VectorXd ragged = times;
  ragged(1) = 0.7;
  CTRLKIT_EXPECT_INVALID((void)pde::simulate_kdv(d, u0, ragged, 0.01), "times: the grid is not uniform");
  CTRLKIT_EXPECT_INVALID((void)pde::simulate_kdv(d, u0, VectorXd::LinSpaced(3, -1.0, 1.0), 0.01),
                         "times: expected a first sample time >= 0 (the initial data is at 0), got -1");
  CTRLKIT_EXPECT_INVALID((void)pde::simulate_kdv(d, u0, times.head(1), 0.01),
                         "times: a grid needs at least 2 nodes");
  pde::SemilinearPde nan_pde;
  nan_pde.linear[2] = std::numeric_limits<double>::quiet_NaN();
  CTRLKIT_EXPECT_INVALID(
      (void)pde::etdrk4(nan_pde, d, u0, times),
      "ctrlkit::identification::pde::etdrk4: linear coefficient 2: expected a finite value, got nan");
}

}  // namespace
