// SPDX-License-Identifier: BSD-3-Clause
// ctrlkit::detail::min_norm_solve (the QR-type solve behind the singular normal equations, the QR refit
// and the Savitzky-Golay weights) against its defining properties: for A of full column rank the
// least-squares solution (residual orthogonal to range(A), and the normal-equation solution of a
// well-conditioned A); for a rank-deficient A the numerical rank, the normal equations A^T (A x - b) = 0,
// and minimum norm (x orthogonal to the null space of A, built in).
#include <cstdint>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <ctrlkit/identification/sindy/detail/subset_solve.hpp>

#include "support/test_support.hpp"

namespace {

Eigen::MatrixXd gaussian_matrix(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed) {
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = normal(gen);
  return m;
}

TEST(MinNormSolve, FullColumnRankGivesTheLeastSquaresSolution) {
  for (const Eigen::Index cols : {1, 3, 6}) {
    const Eigen::MatrixXd a = gaussian_matrix(40, cols, 3 + std::uint64_t(cols));
    const Eigen::MatrixXd b = gaussian_matrix(40, 2, 11);
    const ctrlkit::detail::MinNormSolve s = ctrlkit::detail::min_norm_solve(a, b);
    EXPECT_EQ(s.rank, cols);
    // Reference: the normal equations of a well-conditioned Gaussian A (cond(A^T A) ~ 10), by Cholesky.
    const Eigen::MatrixXd gram = a.transpose() * a;
    const Eigen::MatrixXd reference = gram.llt().solve(Eigen::MatrixXd(a.transpose() * b));
    EXPECT_TRUE(ctrlkit::testing::near_rel(s.x, reference, 1e-12)) << cols;
    // Residual orthogonal to range(A), relative to ||A|| ||b|| (rounding of a 40-row QR: ~1e-15).
    const Eigen::MatrixXd ortho = a.transpose() * (a * s.x - b);
    EXPECT_LT(ortho.cwiseAbs().maxCoeff(), 1e-12 * a.norm() * b.norm()) << cols;
  }
}

TEST(MinNormSolve, RankDeficientGivesTheMinimumNormSolution) {
  // A = [u, v, u + v, 2 v] (40 x 4, rank 2): null space spanned by (1, 1, -1, 0) and (0, 2, 0, -1).
  const Eigen::MatrixXd uv = gaussian_matrix(40, 2, 5);
  Eigen::MatrixXd a(40, 4);
  a << uv.col(0), uv.col(1), uv.col(0) + uv.col(1), 2.0 * uv.col(1);
  const Eigen::MatrixXd b = gaussian_matrix(40, 1, 9);
  const ctrlkit::detail::MinNormSolve s = ctrlkit::detail::min_norm_solve(a, b);
  EXPECT_EQ(s.rank, 2);
  ASSERT_TRUE(s.x.allFinite());
  const double scale = a.norm() * b.norm();
  EXPECT_LT((a.transpose() * (a * s.x - b)).cwiseAbs().maxCoeff(), 1e-12 * scale);
  Eigen::MatrixXd null(4, 2);
  null << 1.0, 0.0, 1.0, 2.0, -1.0, 0.0, 0.0, -1.0;
  EXPECT_LT((null.transpose() * s.x).cwiseAbs().maxCoeff(), 1e-12 * s.x.norm());
  // A zero matrix has rank 0 and the solution 0.
  const ctrlkit::detail::MinNormSolve z =
      ctrlkit::detail::min_norm_solve(Eigen::MatrixXd::Zero(5, 3), b.topRows(5));
  EXPECT_EQ(z.rank, 0);
  EXPECT_EQ(z.x, Eigen::MatrixXd::Zero(3, 1));
}

TEST(MinNormSolve, UnderdeterminedGivesTheMinimumNormSolution) {
  // 2 x 5 of full row rank: A x = b exactly, and x = A^T (A A^T)^-1 b (minimum norm).
  const Eigen::MatrixXd a = gaussian_matrix(2, 5, 21);
  const Eigen::MatrixXd b = gaussian_matrix(2, 1, 23);
  const ctrlkit::detail::MinNormSolve s = ctrlkit::detail::min_norm_solve(a, b);
  EXPECT_EQ(s.rank, 2);
  const Eigen::MatrixXd aat = a * a.transpose();
  const Eigen::MatrixXd reference = a.transpose() * aat.llt().solve(b);
  EXPECT_TRUE(ctrlkit::testing::near_rel(s.x, reference, 1e-12));
}

}  // namespace
