// SPDX-License-Identifier: BSD-3-Clause
// The 2-D pseudo-spectral solvers against exact solutions (the decaying Taylor-Green vortex, the
// spatially uniform lambda-omega state), their observed order in the step, conserved quantities and
// symmetries, and their bad-input messages.
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/identification/pde.hpp>
#include <ctrlkit/identification/pde/solvers_2d.hpp>

namespace {

namespace pde = ctrlkit::identification::pde;
using Eigen::VectorXd;

constexpr double s2d_pi = std::numbers::pi;

// f(x_i, y_j) flattened with index i + nx j.
template <class F>
VectorXd s2d_sample(const pde::PeriodicDomain& dx, const pde::PeriodicDomain& dy, F f) {
  const VectorXd x = dx.nodes(), y = dy.nodes();
  VectorXd out(x.size() * y.size());
  for (Eigen::Index j = 0; j < y.size(); ++j)
    for (Eigen::Index i = 0; i < x.size(); ++i) out(i + x.size() * j) = f(x(i), y(j));
  return out;
}

// A smooth non-stationary vorticity: a Taylor-Green cell plus two modes that make u . grad omega != 0.
double s2d_vortex(double x, double y) {
  return 2.0 * std::sin(x) * std::sin(y) + std::cos(3.0 * x + 1.0) * std::cos(2.0 * y) +
         0.5 * std::sin(x + 2.0 * y);
}

TEST(PdeSolvers2d, TaylorGreenVortexDecaysExactly) {
  // omega = 2k sin kx sin ky e^{-2 nu k^2 t} is a function of psi = sin kx sin ky e^{..} / k, so
  // u . grad omega = 0 and the exact solution is the linear decay, which ETDRK4 integrates exactly:
  // the error is rounding (measured 3e-15 against the amplitude 4), at any step.
  const double k = 2.0, nu = 0.05;
  const pde::PeriodicDomain d{0.0, 2.0 * s2d_pi, 32};
  const VectorXd times = VectorXd::LinSpaced(5, 0.0, 2.0);
  const auto exact = [&](double t) {
    return s2d_sample(d, d, [&](double x, double y) {
      return 2.0 * k * std::sin(k * x) * std::sin(k * y) * std::exp(-2.0 * nu * k * k * t);
    });
  };
  const pde::Simulation2d s = pde::simulate_vorticity(d, d, nu, exact(0.0), times, 0.25);
  ASSERT_EQ(s.status, ctrlkit::Status::success);
  ASSERT_EQ(s.components.size(), 1u);
  ASSERT_EQ(s.components[0].rows(), 32 * 32);
  ASSERT_EQ(s.components[0].cols(), 5);
  EXPECT_EQ(s.steps, 8);
  double e = 0.0;
  for (Eigen::Index j = 0; j < 5; ++j)
    e = std::max(e, (s.components[0].col(j) - exact(times(j))).cwiseAbs().maxCoeff());
  EXPECT_LT(e, 1e-12);
}

TEST(PdeSolvers2d, VorticityIsFourthOrderInTheStep) {
  // A non-stationary flow against the same run at a 16x smaller step (its own error is ~16^4 times
  // smaller, negligible): ETDRK4's order 4 is observed.
  const double nu = 0.02;
  const pde::PeriodicDomain d{0.0, 2.0 * s2d_pi, 32};
  const VectorXd times = VectorXd::LinSpaced(2, 0.0, 1.0);
  const VectorXd w0 = s2d_sample(d, d, s2d_vortex);
  const auto run = [&](double dt) {
    const pde::Simulation2d s = pde::simulate_vorticity(d, d, nu, w0, times, dt);
    EXPECT_EQ(s.status, ctrlkit::Status::success);
    return VectorXd(s.components[0].col(1));
  };
  const VectorXd ref = run(0.2 / 16.0);
  const double e0 = (run(0.2) - ref).cwiseAbs().maxCoeff(), e1 = (run(0.1) - ref).cwiseAbs().maxCoeff(),
               e2 = (run(0.05) - ref).cwiseAbs().maxCoeff();
  // Measured 2.3e-3, 1.4e-4, 8.6e-6 (|omega| <= 3.5): bounded at 3x; orders measured 4.03, 4.06.
  EXPECT_LT(e2, 2.5e-5);
  EXPECT_NEAR(std::log2(e0 / e1), 4.0, 0.3);
  EXPECT_NEAR(std::log2(e1 / e2), 4.0, 0.3);
}

TEST(PdeSolvers2d, InviscidVorticityConservesEnstrophyAndEnergy) {
  // At nu = 0 the 2/3-truncated Galerkin system conserves the mean vorticity, the enstrophy sum omega^2
  // and the energy sum |omega_k|^2 / k^2 exactly in time; ETDRK4 keeps them to O(h^4).
  const pde::PeriodicDomain d{0.0, 2.0 * s2d_pi, 32};
  const VectorXd times = VectorXd::LinSpaced(3, 0.0, 2.0);
  const VectorXd w0 = s2d_sample(d, d, [](double x, double y) { return s2d_vortex(x, y) + 0.3; });
  const pde::Simulation2d s = pde::simulate_vorticity(d, d, 0.0, w0, times, 0.02);
  ASSERT_EQ(s.status, ctrlkit::Status::success);
  const Eigen::MatrixXd& w = s.components[0];
  const double mean0 = w.col(0).mean(), ens0 = w.col(0).squaredNorm();
  const double mean_drift = std::abs(w.col(2).mean() - mean0);
  const double ens_drift = std::abs(w.col(2).squaredNorm() - ens0) / ens0;
  // Energy through the spectrum.
  const auto energy = [&](Eigen::Index j) {
    pde::detail::Etdrk4Box<> box(d, d, {0.0});
    const Eigen::ArrayXXcd h = box.forward(w.col(j));
    double e = 0.0;
    for (Eigen::Index q = 0; q < h.cols(); ++q)
      for (Eigen::Index p = 0; p < h.rows(); ++p)
        if (box.k2()(p, q) > 0.0) e += std::norm(h(p, q)) / box.k2()(p, q);
    return e;
  };
  const double en_drift = std::abs(energy(2) - energy(0)) / energy(0);
  // Measured: mean 1e-16 (rounding: mode 0 is never touched), relative enstrophy 1.1e-9 and energy
  // 6e-10 drift over 100 steps of 0.02 (the time error). Bounds: ~5x.
  EXPECT_LT(mean_drift, 1e-13);
  EXPECT_LT(ens_drift, 5e-9);
  EXPECT_LT(en_drift, 5e-9);
}

// The uniform lambda-omega state: z = u + i v obeys z' = (lambda(A) + i omega(A)) z, so
// A(t) = A0 / sqrt(A0^2 + (1 - A0^2) e^{-2t}) and theta(t) = theta0 - beta ln(A0^2 e^{2t} + 1 - A0^2) / 2.
TEST(PdeSolvers2d, UniformReactionDiffusionStateFollowsTheClosedForm) {
  const double a0 = 0.2, th0 = 0.7, beta = 1.0;
  const pde::PeriodicDomain d{-10.0, 20.0, 16};
  const VectorXd times = VectorXd::LinSpaced(5, 0.0, 4.0);
  const Eigen::Index n = 16 * 16;
  double e[3];
  const double dts[3] = {0.125, 0.0625, 0.03125};
  for (int r = 0; r < 3; ++r) {
    const pde::Simulation2d s =
        pde::simulate_reaction_diffusion(d, d, VectorXd::Constant(n, a0 * std::cos(th0)),
                                         VectorXd::Constant(n, a0 * std::sin(th0)), times, dts[r]);
    ASSERT_EQ(s.status, ctrlkit::Status::success);
    ASSERT_EQ(s.components.size(), 2u);
    e[r] = 0.0;
    for (Eigen::Index j = 0; j < 5; ++j) {
      const double t = times(j);
      const double a = a0 / std::sqrt(a0 * a0 + (1.0 - a0 * a0) * std::exp(-2.0 * t));
      const double th = th0 - 0.5 * beta * std::log(a0 * a0 * std::exp(2.0 * t) + 1.0 - a0 * a0);
      e[r] = std::max({e[r], (s.components[0].col(j).array() - a * std::cos(th)).abs().maxCoeff(),
                       (s.components[1].col(j).array() - a * std::sin(th)).abs().maxCoeff()});
    }
  }
  // At steps 0.25, 0.125, 0.0625 measured 9.1e-5, 4.0e-6, 2.0e-7 (orders 4.50, 4.34: approaching 4 from
  // above); one halving further, the finest is ~1.1e-8 against A <= 1. Bound 5e-8.
  EXPECT_LT(e[2], 5e-8);
  EXPECT_NEAR(std::log2(e[0] / e[1]), 4.0, 0.5);
  EXPECT_NEAR(std::log2(e[1] / e[2]), 4.0, 0.5);
}

// A smooth two-component initial state with a spiral-like phase.
double s2d_rd_u(double x, double y) { return std::tanh(std::cos(0.3 * x) + 0.5 * std::sin(0.6 * y + 0.2)); }
double s2d_rd_v(double x, double y) { return std::tanh(std::sin(0.3 * x + 0.4) * std::cos(0.3 * y)); }

TEST(PdeSolvers2d, ReactionDiffusionCommutesWithRotationsOfUVAndTranspositionOfXY) {
  // lambda and omega depend on A only, so rotating (u, v) by phi rotates the solution; on a square box
  // with equal diffusions, swapping x and y in the data swaps them in the solution. Both hold for the
  // discrete scheme to rounding (measured ~1e-15 against |u| <= 1).
  const pde::PeriodicDomain d{-10.0, 20.0, 32};
  const VectorXd times = VectorXd::LinSpaced(3, 0.0, 1.0);
  const VectorXd u0 = s2d_sample(d, d, s2d_rd_u), v0 = s2d_sample(d, d, s2d_rd_v);
  const pde::Simulation2d base = pde::simulate_reaction_diffusion(d, d, u0, v0, times, 0.05);
  ASSERT_EQ(base.status, ctrlkit::Status::success);
  const double c = std::cos(0.9), sn = std::sin(0.9);
  const pde::Simulation2d rot = pde::simulate_reaction_diffusion(d, d, VectorXd(c * u0 - sn * v0),
                                                                 VectorXd(sn * u0 + c * v0), times, 0.05);
  ASSERT_EQ(rot.status, ctrlkit::Status::success);
  const Eigen::MatrixXd ru = c * base.components[0] - sn * base.components[1];
  const Eigen::MatrixXd rv = sn * base.components[0] + c * base.components[1];
  const double e_rot = std::max((rot.components[0] - ru).cwiseAbs().maxCoeff(),
                                (rot.components[1] - rv).cwiseAbs().maxCoeff());
  const VectorXd ut0 = s2d_sample(d, d, [](double x, double y) { return s2d_rd_u(y, x); });
  const VectorXd vt0 = s2d_sample(d, d, [](double x, double y) { return s2d_rd_v(y, x); });
  const pde::Simulation2d tr = pde::simulate_reaction_diffusion(d, d, ut0, vt0, times, 0.05);
  ASSERT_EQ(tr.status, ctrlkit::Status::success);
  double e_tr = 0.0;
  for (int comp = 0; comp < 2; ++comp) {
    const Eigen::Map<const Eigen::MatrixXd> a(base.components[std::size_t(comp)].col(2).data(), 32, 32);
    const Eigen::Map<const Eigen::MatrixXd> b(tr.components[std::size_t(comp)].col(2).data(), 32, 32);
    e_tr = std::max(e_tr, (a.transpose() - b).cwiseAbs().maxCoeff());
  }
  const double size = base.components[0].cwiseAbs().maxCoeff();
  // Measured: rotation 1.8e-15, transposition 5.6e-16, |u| up to 1.02.
  EXPECT_GT(size, 0.3);  // a non-trivial state
  EXPECT_LT(e_rot, 1e-12);
  EXPECT_LT(e_tr, 1e-12);
}

template <class F>
void s2d_expect_message(F f, const char* message) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected: " << message;
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
  }
}

TEST(PdeSolvers2d, BadInputNamesTheProblem) {
  const pde::PeriodicDomain d{0.0, 2.0 * s2d_pi, 16}, odd{0.0, 1.0, 15};
  const VectorXd w = VectorXd::Zero(256), times = VectorXd::LinSpaced(3, 0.0, 1.0);
  s2d_expect_message(
      [&] { (void)pde::simulate_vorticity(d, odd, 0.1, w, times, 0.1); },
      "ctrlkit::identification::pde::simulate_vorticity: y points: expected an even number >= 8, got 15");
  s2d_expect_message([&] { (void)pde::simulate_vorticity(d, d, 0.1, VectorXd::Zero(255), times, 0.1); },
                     "ctrlkit::identification::pde::simulate_vorticity: initial omega: expected 256 values");
  s2d_expect_message(
      [&] { (void)pde::simulate_vorticity(d, d, -0.1, w, times, 0.1); },
      "ctrlkit::identification::pde::simulate_vorticity: nu: expected a finite value >= 0, got -0.1");
  s2d_expect_message([&] { (void)pde::simulate_vorticity(d, d, 0.1, w, times, 0.0); },
                     "ctrlkit::identification::pde::simulate_vorticity: dt: expected > 0, got 0");
  VectorXd nan = w;
  nan(3) = std::nan("");
  s2d_expect_message(
      [&] { (void)pde::simulate_reaction_diffusion(d, d, w, nan, times, 0.1); },
      "ctrlkit::identification::pde::simulate_reaction_diffusion: initial v: expected finite values");
  s2d_expect_message(
      [&] {
        (void)pde::simulate_reaction_diffusion(d, d, w, w, times, 0.1,
                                               pde::ReactionDiffusionPde{-1.0, 0.1, 1.0});
      },
      "ctrlkit::identification::pde::simulate_reaction_diffusion: diffusion: expected finite values >= 0, "
      "got -1");
  const VectorXd ragged = (VectorXd(3) << 0.0, 0.4, 1.0).finished();
  s2d_expect_message(
      [&] { (void)pde::simulate_reaction_diffusion(d, d, w, w, ragged, 0.1); },
      "ctrlkit::identification::pde::simulate_reaction_diffusion: times: the grid is not uniform");
}

TEST(PdeSolvers2d, BlowUpIsAStatus) {
  // beta irrelevant: with the reaction 1 - A^2 and a huge step the explicit part diverges.
  const pde::PeriodicDomain d{-10.0, 20.0, 16};
  const VectorXd times = VectorXd::LinSpaced(2, 0.0, 50.0);
  const pde::Simulation2d s = pde::simulate_reaction_diffusion(d, d, VectorXd::Constant(256, 3.0),
                                                               VectorXd::Constant(256, 0.0), times, 10.0);
  EXPECT_EQ(s.status, ctrlkit::Status::integration_failure);
  EXPECT_TRUE(s.components.empty());
}

}  // namespace

namespace {

TEST(PdeSolvers2d, VorticityDataIsIdentifiedByPdeFind) {
  // The solver's data, with the velocity (psi_y, -psi_x) from the samples, identified with spectral x, y
  // derivatives: the advection's sign and the viscosity are checked by a method independent of the solver.
  const double nu = 0.05;
  const pde::PeriodicDomain d{0.0, 2.0 * s2d_pi, 32};
  const VectorXd times = VectorXd::LinSpaced(25, 0.0, 1.2);
  const pde::Simulation2d s = pde::simulate_vorticity(d, d, nu, s2d_sample(d, d, s2d_vortex), times, 0.025);
  ASSERT_EQ(s.status, ctrlkit::Status::success);
  pde::detail::Etdrk4Box<> box(d, d, {nu});
  Eigen::MatrixXd u(32 * 32, 25), v(32 * 32, 25);
  for (Eigen::Index k = 0; k < 25; ++k) {
    const Eigen::ArrayXXcd w = box.forward(s.components[0].col(k));
    Eigen::ArrayXXcd hu(32, 32), hv(32, 32);
    for (Eigen::Index j = 0; j < 32; ++j)
      for (Eigen::Index i = 0; i < 32; ++i) {
        const double k2 = box.k2()(i, j);
        const std::complex<double> psi = k2 > 0.0 ? w(i, j) / k2 : 0.0;
        hu(i, j) = std::complex<double>(0.0, box.ky()(j)) * psi;
        hv(i, j) = -std::complex<double>(0.0, box.kx()(i)) * psi;
      }
    const Eigen::ArrayXXd ru = box.inverse(hu), rv = box.inverse(hv);
    u.col(k) = Eigen::Map<const VectorXd>(ru.data(), 32 * 32);
    v.col(k) = Eigen::Map<const VectorXd>(rv.data(), 32 * 32);
  }
  const pde::FieldData2d f(s.x, s.y, s.t, s.components, {"w"});
  pde::LibrarySpec2d spec;
  spec.degree = 2;
  spec.known = {pde::KnownField2d{"u", u}, pde::KnownField2d{"v", v}};
  pde::SystemOptions opt;
  opt.space.method = pde::DerivativeMethod::spectral;
  opt.time = pde::Differentiation{pde::DerivativeMethod::polynomial, false, 6, 6};
  const pde::PdeModel m = pde::identify(pde::build_linear_system_2d(f, spec, opt), pde::TrainStRidge{});
  EXPECT_EQ(m.active_terms(), 4) << m.equation(0, 6);
  // Measured -0.999938, -0.999953, 0.0500115, 0.0499774 (the same to 7 digits at steps 0.01 and 0.025: the
  // remaining error is not the solver's step). Bounds
  // ~3x the measured errors.
  EXPECT_NEAR(m.coefficient("u w_x").real(), -1.0, 2e-4);
  EXPECT_NEAR(m.coefficient("v w_y").real(), -1.0, 2e-4);
  EXPECT_NEAR(m.coefficient("w_xx").real(), nu, 6e-5);
  EXPECT_NEAR(m.coefficient("w_yy").real(), nu, 6e-5);
}

}  // namespace
