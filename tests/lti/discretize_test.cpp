// SPDX-License-Identifier: BSD-3-Clause
#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Core>
#include <Eigen/LU>

#include <ctrlkit/lti.hpp>
#include <support/test_support.hpp>

namespace {

using ctrlkit::Status;
using ctrlkit::lti::discretize_foh;
using ctrlkit::lti::discretize_zoh;
using ctrlkit::testing::near;
using ctrlkit::testing::near_rel;

TEST(DiscretizeZoh, DoubleIntegratorIsExact) {
  // x1' = x2, x2' = u: Φ = [[1, h], [0, 1]], Γ = (h²/2, h).
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  for (const double h : {1e-3, 0.1, 2.0, 50.0}) {
    const auto d = discretize_zoh(A, B, h);
    ASSERT_EQ(d.status, Status::success) << d.message;
    Eigen::MatrixXd Phi(2, 2);
    Phi << 1, h, 0, 1;
    // M is nilpotent (M³ = 0) and Padé of a nilpotent matrix is exact in exact arithmetic; the squarings
    // (four at h = 50) add rounding, observed 2e-15 relative there: 1e-14 relative.
    EXPECT_TRUE(near_rel(d.A, Phi, 1e-14)) << "h = " << h;
    EXPECT_TRUE(near_rel(d.B, Eigen::Vector2d(h * h / 2, h), 1e-14)) << "h = " << h;
  }
}

TEST(DiscretizeFoh, DoubleIntegratorIsExact) {
  // Γ₁ = (1/h) ∫₀ʰ (s (h - s), h - s) ds = (h²/6, h/2); B = Γ₀ + (Φ - I) Γ₁ = (h², h).
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  for (const double h : {1e-3, 0.1, 2.0}) {
    const auto d = discretize_foh(A, B, h);
    ASSERT_EQ(d.status, Status::success) << d.message;
    EXPECT_TRUE(near_rel(d.Gamma0, Eigen::Vector2d(h * h / 2, h), 1e-15)) << "h = " << h;
    EXPECT_TRUE(near_rel(d.Gamma1, Eigen::Vector2d(h * h / 6, h / 2), 1e-15)) << "h = " << h;
    EXPECT_TRUE(near_rel(d.B, Eigen::Vector2d(h * h, h), 1e-15)) << "h = " << h;
  }
}

TEST(DiscretizeHold, ScalarMatchesTheClosedForms) {
  // x' = a x + b u: Φ = e^{ah}, Γ₀ = b (e^{ah} - 1)/a, Γ₁ = b (e^{ah} - 1 - a h)/(a² h), with expm1 for
  // accuracy. Relative 1e-14: Padé 13 with scaling is accurate to a few ulps times the squarings.
  const double b = 1.7, h = 0.3;
  for (const double a : {-20.0, -2.0, 0.5, 3.0}) {
    const Eigen::MatrixXd A = Eigen::MatrixXd::Constant(1, 1, a), B = Eigen::MatrixXd::Constant(1, 1, b);
    const auto z = discretize_zoh(A, B, h);
    const auto f = discretize_foh(A, B, h);
    ASSERT_EQ(z.status, Status::success);
    ASSERT_EQ(f.status, Status::success);
    const double em1 = std::expm1(a * h);
    const double g0 = b * em1 / a, g1 = b * (em1 - a * h) / (a * a * h);
    EXPECT_NEAR(z.A(0, 0), std::exp(a * h), 1e-14 * std::exp(a * h)) << "a = " << a;
    EXPECT_NEAR(z.B(0, 0), g0, 1e-14 * std::abs(g0)) << "a = " << a;
    EXPECT_NEAR(f.Gamma0(0, 0), g0, 1e-14 * std::abs(g0)) << "a = " << a;
    EXPECT_NEAR(f.Gamma1(0, 0), g1, 1e-13 * std::abs(g1)) << "a = " << a;
    EXPECT_NEAR(f.B(0, 0), g0 + em1 * g1, 1e-13 * std::abs(g0 + em1 * g1)) << "a = " << a;
  }
}

// RK4 over one period with `steps` steps for x' = A x + B u(t), u linear from u0 to u1: an
// independent derivation of both holds (global error O((‖A‖ h / steps)⁴)).
Eigen::VectorXd discretize_rk4(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double h,
                               const Eigen::VectorXd& x0, const Eigen::VectorXd& u0,
                               const Eigen::VectorXd& u1, int steps) {
  const double dt = h / steps;
  const auto f = [&](double t, const Eigen::VectorXd& x) -> Eigen::VectorXd {
    const Eigen::VectorXd u = u0 + (t / h) * (u1 - u0);
    return A * x + B * u;
  };
  Eigen::VectorXd x = x0;
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    const Eigen::VectorXd k1 = f(t, x), k2 = f(t + dt / 2, x + dt / 2 * k1),
                          k3 = f(t + dt / 2, x + dt / 2 * k2), k4 = f(t + dt, x + dt * k3);
    x += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return x;
}

TEST(DiscretizeHold, AgreesWithRungeKuttaIntegration) {
  auto gen = ctrlkit::testing::rng(19);
  const Eigen::MatrixXd A = ctrlkit::testing::uniform_matrix(gen, 4, 4, -2.0, 2.0);  // mixed, complex modes
  const Eigen::MatrixXd B = ctrlkit::testing::uniform_matrix(gen, 4, 2, -1.0, 1.0);
  const Eigen::VectorXd x0 = ctrlkit::testing::uniform_vector<Eigen::Dynamic>(gen, -1.0, 1.0, 4);
  const Eigen::VectorXd u0 = Eigen::Vector2d(0.3, -0.8), u1 = Eigen::Vector2d(-0.5, 1.1);
  for (const double h : {0.05, 0.7}) {
    const auto z = discretize_zoh(A, B, h);
    const auto f = discretize_foh(A, B, h);
    ASSERT_EQ(z.status, Status::success);
    ASSERT_EQ(f.status, Status::success);
    // 4000 RK4 steps: truncation (‖A‖ h / 4000)⁴ ~ 1e-14 at h = 0.7, plus rounding ~4000 u.
    const Eigen::VectorXd xz = discretize_rk4(A, B, h, x0, u0, u0, 4000);
    EXPECT_TRUE(near(z.A * x0 + z.B * u0, xz, 1e-12)) << "h = " << h;
    const Eigen::VectorXd xf = discretize_rk4(A, B, h, x0, u0, u1, 4000);
    EXPECT_TRUE(near(f.A * x0 + f.Gamma0 * u0 + f.Gamma1 * (u1 - u0), xf, 1e-12)) << "h = " << h;
    // The proper form: ξ = x - Γ₁ u advances by A ξ + B u.
    const Eigen::VectorXd xi0 = x0 - f.Gamma1 * u0;
    EXPECT_TRUE(near(f.A * xi0 + f.B * u0, xf - f.Gamma1 * u1, 1e-12)) << "h = " << h;
  }
}

TEST(DiscretizeHold, AgreesWithTheTaylorSeries) {
  // Φ = Σ (A h)^k / k!, Γ₀ = Σ A^k h^{k+1} / (k+1)! B, Γ₁ = Σ A^k h^{k+1} / (k+2)! B: 40 terms for
  // ‖A h‖ <= 2 leave a remainder below 2⁴⁰/40! ~ 1e-36.
  auto gen = ctrlkit::testing::rng(7);
  const Eigen::MatrixXd A = ctrlkit::testing::uniform_matrix(gen, 5, 5, -1.0, 1.0);
  const Eigen::MatrixXd B = ctrlkit::testing::uniform_matrix(gen, 5, 3, -1.0, 1.0);
  const double h = 0.8;
  Eigen::MatrixXd Phi = Eigen::MatrixXd::Zero(5, 5), S0 = Phi, S1 = Phi,
                  term = Eigen::MatrixXd::Identity(5, 5);
  double fact = 1.0;  // k!
  for (int k = 0; k < 40; ++k) {
    Phi += term / fact;
    S0 += term * h / (fact * (k + 1));
    S1 += term * h / (fact * (k + 1) * (k + 2));
    term = (term * A * h).eval();
    fact *= (k + 1);
  }
  const auto f = discretize_foh(A, B, h);
  ASSERT_EQ(f.status, Status::success);
  EXPECT_TRUE(near(f.A, Phi, 1e-14));
  EXPECT_TRUE(near(f.Gamma0, S0 * B, 1e-14));
  EXPECT_TRUE(near(f.Gamma1, S1 * B, 1e-14));
  const auto z = discretize_zoh(A, B, h);
  EXPECT_TRUE(near(z.A, f.A, 1e-15));  // the same e^{Ah} from the smaller block matrix
  EXPECT_TRUE(near(z.B, f.Gamma0, 1e-15));
}

TEST(DiscretizeZoh, StiffModelMatchesTheEigendecomposition) {
  // A = V diag(-1, -400) V⁻¹ with V = [[1, 1], [0, 1]]: ‖A‖ h = 40 needs squarings. Φ = V e^{D h} V⁻¹ and
  // Γ = V diag((e^{λh} - 1)/λ) V⁻¹ B.
  Eigen::MatrixXd V(2, 2), B(2, 1);
  V << 1, 1, 0, 1;
  B << 0.5, 1.0;
  const Eigen::Vector2d lam(-1.0, -400.0);
  const double h = 0.1;
  const Eigen::MatrixXd Vi = V.inverse();
  const Eigen::MatrixXd A = V * lam.asDiagonal() * Vi;
  const Eigen::Vector2d e(std::exp(lam(0) * h), std::exp(lam(1) * h));
  const Eigen::Vector2d g(std::expm1(lam(0) * h) / lam(0), std::expm1(lam(1) * h) / lam(1));
  const auto z = discretize_zoh(A, B, h);
  ASSERT_EQ(z.status, Status::success);
  // Relative to max|Φ| ~ 1: the squarings amplify rounding by ~‖A‖ h, so 1e-13.
  EXPECT_TRUE(near(z.A, V * e.asDiagonal() * Vi, 1e-13));
  EXPECT_TRUE(near(z.B, V * g.asDiagonal() * Vi * B, 1e-13));
}

TEST(DiscretizeZoh, OverflowIsAStatusNotInf) {
  const auto z = discretize_zoh(Eigen::MatrixXd::Constant(1, 1, 1000.0), Eigen::MatrixXd::Ones(1, 1), 1.0);
  EXPECT_EQ(z.status, Status::ill_conditioned);
  EXPECT_EQ(z.A.size(), 0);
  EXPECT_NE(z.message.find("overflows"), std::string::npos) << z.message;
}

TEST(DiscretizeHold, RejectsBadInputWithAMessage) {
  const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(2, 2), B = Eigen::MatrixXd::Ones(2, 1);
  const auto expect_message = [](const auto& call, const std::string& what) {
    try {
      call();
      ADD_FAILURE() << "no throw, expected " << what;
    } catch (const ctrlkit::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expect_message([&] { (void)discretize_zoh(A, B, 0.0); },
                 "ctrlkit::lti::discretize_zoh: h: expected a finite sampling period > 0, got 0");
  expect_message([&] { (void)discretize_foh(A, Eigen::MatrixXd::Ones(3, 1), 0.1); },
                 "ctrlkit::lti::discretize_foh: B: expected 2 rows, got 3x1");
  expect_message([&] { (void)discretize_zoh(Eigen::MatrixXd::Ones(2, 3), B, 0.1); },
                 "ctrlkit::lti::discretize_zoh: A: expected 2x2, got 2x3");
  expect_message([&] { (void)discretize_zoh(A, B, std::nan("")); }, "h: expected a finite sampling period");
}

}  // namespace

// Gap 10 of docs/errors.md: a = 460 and h = 1 keep e^{M h} finite (e^{460} ~ 1e200, Γ₀ ~ e^{460}/460,
// Γ₁ ~ e^{460}/460²) while B = Γ₀ + (Φ - 1) Γ₁ ~ e^{920}/460² overflows: that used to be `success` with
// B = inf. For the scalar case B = (e^{ah} - 1)² / (a² h) exactly, checked where it is finite (a = 200,
// relative 1e-12: Padé with squarings, ~‖A‖ h = 200 times the unit roundoff).
TEST(DiscretizeFoh, OverflowingInputMatrixIsAStatusNotInf) {
  const Eigen::MatrixXd B = Eigen::MatrixXd::Ones(1, 1);
  const auto f = discretize_foh(Eigen::MatrixXd::Constant(1, 1, 460.0), B, 1.0);
  EXPECT_EQ(f.status, Status::ill_conditioned);
  EXPECT_EQ(f.A.size(), 0);
  EXPECT_EQ(f.B.size(), 0);
  EXPECT_NE(f.message.find("B = Gamma0 + (Phi - I) Gamma1 overflows"), std::string::npos) << f.message;
  const auto ok = discretize_foh(Eigen::MatrixXd::Constant(1, 1, 200.0), B, 1.0);
  ASSERT_EQ(ok.status, Status::success);
  const double expected = std::pow(std::expm1(200.0), 2) / (200.0 * 200.0);
  EXPECT_NEAR(ok.B(0, 0), expected, 1e-12 * expected);
}
