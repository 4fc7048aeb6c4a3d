// SPDX-License-Identifier: BSD-3-Clause
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <ctrlkit/analysis/lyapunov.hpp>
#include <ctrlkit/analysis/stability.hpp>
#include <support/test_support.hpp>

namespace {

using ctrlkit::Status;
using ctrlkit::analysis::solve_discrete_lyapunov;
using ctrlkit::analysis::solve_lyapunov;
using ctrlkit::testing::near;
using ctrlkit::testing::near_rel;

// A random matrix shifted so that its spectral abscissa is -shift: Hurwitz, generally non-normal.
Eigen::MatrixXd random_hurwitz(std::mt19937_64& gen, int n, double shift) {
  Eigen::MatrixXd A = ctrlkit::testing::uniform_matrix(gen, n, n, -1.0, 1.0);
  const double abscissa = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues().real().maxCoeff();
  A -= (abscissa + shift) * Eigen::MatrixXd::Identity(n, n);
  return A;
}

// Random symmetric positive definite Q = M Mᵀ + I.
Eigen::MatrixXd random_spd(std::mt19937_64& gen, int n) {
  const Eigen::MatrixXd M = ctrlkit::testing::uniform_matrix(gen, n, n, -1.0, 1.0);
  return M * M.transpose() + Eigen::MatrixXd::Identity(n, n);
}

// Kronecker-product reference: vec(Aᵀ X + X A) = (I ⊗ Aᵀ + Aᵀ ⊗ I) vec X, or
// vec(Aᵀ X A - X) = (Aᵀ ⊗ Aᵀ - I) vec X, solved by full-pivot LU (independent of the Schur path).
Eigen::MatrixXd kronecker_solve(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q, bool discrete) {
  const Eigen::Index n = A.rows();
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n * n, n * n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index jp = 0; jp < n; ++jp)
        for (Eigen::Index ip = 0; ip < n; ++ip) {
          double v;
          if (discrete) {
            v = A(jp, j) * A(ip, i) - ((i == ip && j == jp) ? 1.0 : 0.0);
          } else {
            v = (j == jp ? A(ip, i) : 0.0) + (i == ip ? A(jp, j) : 0.0);
          }
          K(i + n * j, ip + n * jp) = v;
        }
  const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(Q.data(), n * n);
  const Eigen::VectorXd x = Eigen::FullPivLU<Eigen::MatrixXd>(K).solve(-q);
  return Eigen::Map<const Eigen::MatrixXd>(x.data(), n, n);
}

}  // namespace

// The paper's (113) for A_L = [[0, 1], [-1000, -1000]]. Closed form for A_L = [[0, 1], [-a1, -a2]]
// and Q = I (solve the three scalar equations of Aᵀ E + E A = -I): E12 = 1/(2 a1),
// E22 = (1 + a1)/(2 a1 a2), E11 = (1 + a1)/(2 a2) + a2/(2 a1). With a1 = a2 = 1000:
// E = [[1.0005, 0.0005], [0.0005, 0.0005005]] exactly; (118) prints 0.0005 for E22.
TEST(SolveLyapunov, PaperCompanionMatrixGivesClosedFormEL) {
  const double a1 = 1000.0, a2 = 1000.0;
  const Eigen::MatrixXd AL = ctrlkit::analysis::companion_matrix(Eigen::Vector2d(a1, a2));
  const auto r = solve_lyapunov(AL, Eigen::MatrixXd::Identity(2, 2));
  ASSERT_EQ(r.status, Status::success);
  Eigen::Matrix2d E;
  E << (1 + a1) / (2 * a2) + a2 / (2 * a1), 1 / (2 * a1), 1 / (2 * a1), (1 + a1) / (2 * a1 * a2);
  EXPECT_DOUBLE_EQ(E(0, 0), 1.0005);
  EXPECT_DOUBLE_EQ(E(1, 1), 0.0005005);
  // κ(E) ~ 2000 and ‖A_L‖ ~ 1400: forward error ~ κ_L u ~ 1e-12 relative, entries O(1).
  EXPECT_TRUE(near(r.X, E, 1e-12));
  EXPECT_EQ(r.X(0, 1), r.X(1, 0));
  // Eigenvalues of E: about 5.0025e-4 and 1.00050025 (PAPER-NOTES), not (116)-(117)'s 0.005.
  const Eigen::Vector2d lam =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Eigen::MatrixXd(E)).eigenvalues();
  const Eigen::Vector2d lam_x = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(r.X).eigenvalues();
  EXPECT_NEAR(lam_x(0), lam(0), 1e-15);
  EXPECT_NEAR(lam_x(1), lam(1), 1e-12);
  EXPECT_NEAR(lam(0), 5.0025e-4, 1e-8);
  EXPECT_NEAR(lam(1), 1.00050025, 1e-8);
}

// Diagonal A = diag(a): X_ij = -Q_ij / (a_i + a_j) (continuous), Q_ij / (1 - a_i a_j) (discrete).
TEST(SolveLyapunov, DiagonalMatrixMatchesClosedForm) {
  auto gen = ctrlkit::testing::rng(11);
  for (int n : {1, 2, 5, 17}) {
    const Eigen::VectorXd a = ctrlkit::testing::uniform_vector<Eigen::Dynamic>(gen, -3.0, -0.1, n);
    const Eigen::MatrixXd Q = random_spd(gen, n);
    Eigen::MatrixXd Xc(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) Xc(i, j) = -Q(i, j) / (a(i) + a(j));
    const auto r = solve_lyapunov(a.asDiagonal().toDenseMatrix(), Q);
    ASSERT_EQ(r.status, Status::success);
    // T is diagonal and U a permutation: only a few roundings per entry.
    EXPECT_TRUE(near_rel(r.X, Xc, 1e-13)) << "n = " << n;
  }
}

TEST(SolveDiscreteLyapunov, DiagonalMatrixMatchesClosedForm) {
  auto gen = ctrlkit::testing::rng(12);
  for (int n : {1, 2, 5, 17}) {
    const Eigen::VectorXd a = ctrlkit::testing::uniform_vector<Eigen::Dynamic>(gen, -0.95, 0.95, n);
    const Eigen::MatrixXd Q = random_spd(gen, n);
    Eigen::MatrixXd Xc(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) Xc(i, j) = Q(i, j) / (1.0 - a(i) * a(j));
    const auto r = solve_discrete_lyapunov(a.asDiagonal().toDenseMatrix(), Q);
    ASSERT_EQ(r.status, Status::success);
    EXPECT_TRUE(near_rel(r.X, Xc, 1e-13)) << "n = " << n;
  }
}

// Random non-normal Hurwitz A of sizes 2..200. The tolerance of the brief, relative residual
// below 1e-12 * condition, is loose; the measured relative residual is O(n u) and is also
// checked against 1e-13 (n u <= 2.2e-14 for n = 200, with a margin for the GEMM roundings).
TEST(SolveLyap, SolvesTheMatlabConventionAXPlusXAt) {
  // A non-normal A, for which the two conventions have different solutions: each must satisfy its own
  // equation, checked by its residual (an identity independent of the solver), and they must differ.
  const Eigen::Matrix2d A{{0.0, 1.0}, {-2.0, -3.0}}, Q = Eigen::Matrix2d::Identity();
  const auto gramian = ctrlkit::analysis::solve_lyap(A, Q), lyapunov = solve_lyapunov(A, Q);
  ASSERT_EQ(gramian.status, Status::success);
  // O(1) data: residuals of a few ulps times the solution's size.
  EXPECT_TRUE(near(A * gramian.X + gramian.X * A.transpose() + Q, Eigen::Matrix2d::Zero(), 1e-14));
  EXPECT_TRUE(near(A.transpose() * lyapunov.X + lyapunov.X * A + Q, Eigen::Matrix2d::Zero(), 1e-14));
  EXPECT_GT((gramian.X - lyapunov.X).cwiseAbs().maxCoeff(), 0.1);
  const Eigen::Matrix2d Ad = 0.5 * A + 0.3 * Eigen::Matrix2d::Identity();  // eigenvalues -0.2, -0.7
  const auto discrete = ctrlkit::analysis::solve_dlyap(Ad, Q);
  ASSERT_EQ(discrete.status, Status::success);
  EXPECT_TRUE(near(Ad * discrete.X * Ad.transpose() - discrete.X + Q, Eigen::Matrix2d::Zero(), 1e-14));
  EXPECT_GT((discrete.X - solve_discrete_lyapunov(Ad, Q).X).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(SolveLyapunov, ResidualBelowTolForStableA) {
  auto gen = ctrlkit::testing::rng(20261213);
  for (int n : {2, 3, 5, 10, 31, 64, 120, 200}) {
    const Eigen::MatrixXd A = random_hurwitz(gen, n, 0.5);
    const Eigen::MatrixXd Q = random_spd(gen, n);
    const auto r = solve_lyapunov(A, Q);
    ASSERT_EQ(r.status, Status::success) << "n = " << n;
    EXPECT_GE(r.condition, 1.0);
    EXPECT_LT(r.relative_residual, 1e-12 * r.condition) << "n = " << n;
    EXPECT_LT(r.relative_residual, 1e-13) << "n = " << n;
    EXPECT_EQ(r.X, r.X.transpose());
    // Hurwitz A and Q ≻ 0 give X ≻ 0.
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(r.X).eigenvalues().minCoeff(), 0.0);
  }
}

TEST(SolveDiscreteLyapunov, ResidualBelowTolForSchurStableA) {
  auto gen = ctrlkit::testing::rng(777);
  for (int n : {2, 3, 5, 10, 31, 64, 120, 200}) {
    Eigen::MatrixXd A = ctrlkit::testing::uniform_matrix(gen, n, n, -1.0, 1.0);
    const double rho = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues().cwiseAbs().maxCoeff();
    A *= 0.9 / rho;  // spectral radius 0.9
    const Eigen::MatrixXd Q = random_spd(gen, n);
    const auto r = solve_discrete_lyapunov(A, Q);
    ASSERT_EQ(r.status, Status::success) << "n = " << n;
    EXPECT_LT(r.relative_residual, 1e-12 * r.condition) << "n = " << n;
    EXPECT_LT(r.relative_residual, 1e-13) << "n = " << n;
    EXPECT_EQ(r.X, r.X.transpose());
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(r.X).eigenvalues().minCoeff(), 0.0);
  }
}

// Cross-check against the Kronecker solve for n <= 6, including complex pairs (2x2 Schur
// blocks) and a non-Hurwitz but nonsingular A. Both are backward stable; the forward error is
// bounded by condition * u, so compare relative to ‖X‖ with condition * 1e-14.
TEST(SolveLyapunov, MatchesKroneckerSolveForSmallN) {
  auto gen = ctrlkit::testing::rng(5);
  for (int n = 1; n <= 6; ++n)
    for (int rep = 0; rep < 4; ++rep) {
      const Eigen::MatrixXd A =
          rep == 3 ? Eigen::MatrixXd(random_hurwitz(gen, n, 0.3) + 0.8 * Eigen::MatrixXd::Identity(n, n))
                   : random_hurwitz(gen, n, 0.2);
      const Eigen::MatrixXd Q = random_spd(gen, n);
      const auto r = solve_lyapunov(A, Q);
      ASSERT_EQ(r.status, Status::success);
      const Eigen::MatrixXd Xk = kronecker_solve(A, Q, false);
      EXPECT_TRUE(near(r.X, Xk, r.condition * 1e-14 * Xk.cwiseAbs().maxCoeff())) << "n = " << n;
    }
}

TEST(SolveDiscreteLyapunov, MatchesKroneckerSolveForSmallN) {
  auto gen = ctrlkit::testing::rng(6);
  for (int n = 1; n <= 6; ++n)
    for (int rep = 0; rep < 4; ++rep) {
      const Eigen::MatrixXd A = ctrlkit::testing::uniform_matrix(gen, n, n, -0.6, 0.6);
      const Eigen::MatrixXd Q = random_spd(gen, n);
      const auto r = solve_discrete_lyapunov(A, Q);
      ASSERT_EQ(r.status, Status::success);
      const Eigen::MatrixXd Xk = kronecker_solve(A, Q, true);
      EXPECT_TRUE(near(r.X, Xk, r.condition * 1e-14 * Xk.cwiseAbs().maxCoeff())) << "n = " << n;
    }
}

// A rotation-like pair ±i ω (λ + λ̄ = 0), a pair ±1 (λ1 + λ2 = 0) and a defective eigenvalue
// at 0 are singular for the continuous equation: documented outcome Status::singular, empty X.
TEST(SolveLyapunov, SingularEquationReportsStatusSingular) {
  const Eigen::MatrixXd I2 = Eigen::MatrixXd::Identity(2, 2);
  Eigen::MatrixXd rot(2, 2), pm(2, 2), jordan(2, 2);
  rot << 0, 2, -2, 0;
  pm << 1, 0, 0, -1;
  jordan << 0, 1, 0, 0;
  for (const Eigen::MatrixXd& A : {rot, pm, jordan}) {
    const auto r = solve_lyapunov(A, I2);
    EXPECT_EQ(r.status, Status::singular) << A;
    EXPECT_EQ(r.X.size(), 0);
    EXPECT_TRUE(std::isinf(r.condition));
    EXPECT_FALSE(std::isnan(r.eigen_gap));
  }
}

// λ1 λ2 = 1 (a pair 2, 1/2; or a unit-circle eigenvalue times its conjugate): singular Stein equation.
TEST(SolveDiscreteLyapunov, SingularEquationReportsStatusSingular) {
  const Eigen::MatrixXd I2 = Eigen::MatrixXd::Identity(2, 2);
  Eigen::MatrixXd recip(2, 2), rot(2, 2);
  recip << 2, 1, 0, 0.5;
  rot << std::cos(0.3), -std::sin(0.3), std::sin(0.3), std::cos(0.3);
  for (const Eigen::MatrixXd& A : {recip, rot}) {
    const auto r = solve_discrete_lyapunov(A, I2);
    EXPECT_EQ(r.status, Status::singular) << A;
    EXPECT_EQ(r.X.size(), 0);
  }
}

TEST(SolveLyapunov, NearSingularEquationHasLargeConditionEstimate) {
  Eigen::MatrixXd A(2, 2);
  A << -1e-6, 1, 0, -2;
  const auto r = solve_lyapunov(A, Eigen::MatrixXd::Identity(2, 2));
  ASSERT_EQ(r.status, Status::success);
  // gap = 2e-6, ‖A‖_F ~ 2.24: condition >= 2 ‖A‖_F / gap ~ 2.2e6.
  EXPECT_NEAR(r.eigen_gap, 2e-6, 1e-12);
  EXPECT_GT(r.condition, 2e6);
  EXPECT_LT(r.relative_residual, 1e-12 * r.condition);
}

TEST(SolveLyapunov, RejectsBadArguments) {
  const Eigen::MatrixXd A = -Eigen::MatrixXd::Identity(4, 4);
  EXPECT_THROW((void)solve_lyapunov(Eigen::MatrixXd::Zero(4, 3), Eigen::MatrixXd::Identity(4, 4)),
               ctrlkit::invalid_argument);
  try {
    (void)solve_lyapunov(A, Eigen::MatrixXd::Identity(4, 3));
    FAIL();
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "ctrlkit::analysis::solve_lyapunov: Q: expected 4x4, got 4x3");
  }
  Eigen::MatrixXd Qa = Eigen::MatrixXd::Identity(4, 4);
  Qa(0, 1) = 0.5;
  try {
    (void)solve_lyapunov(A, Qa);
    FAIL();
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("Q: expected symmetric"), std::string::npos) << e.what();
  }
  Eigen::MatrixXd An = A;
  An(2, 2) = std::nan("");
  try {
    (void)solve_discrete_lyapunov(An, Eigen::MatrixXd::Identity(4, 4));
    FAIL();
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "ctrlkit::analysis::solve_discrete_lyapunov: A: expected finite entries, got nan at (2, 2)");
  }
  EXPECT_THROW((void)solve_lyapunov(Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, 0)), ctrlkit::invalid_argument);
}
