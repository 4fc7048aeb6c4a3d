// SPDX-License-Identifier: BSD-3-Clause
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <utility>

#include <gtest/gtest.h>

#include <ctrlkit/identification/behavioral/detail/pivoted_qr.hpp>
#include <support/test_support.hpp>

namespace {

Eigen::MatrixXd gaussian(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed) {
  auto gen = ctrlkit::testing::rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::MatrixXd a(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i) a(i, j) = nd(gen);
  return a;
}

// The factorisation itself: a P = Q R with Q orthogonal and R upper triangular with non-increasing
// |R_ii| (column pivoting), on tall and wide matrices. Residuals are rounding of O(n) Householder
// steps on entries of size 1: 1e-12.
TEST(PivotedQr, ReconstructsThePermutedMatrixWithOrthogonalQ) {
  for (const auto& [rows, cols] : {std::pair<Eigen::Index, Eigen::Index>{40, 12}, {12, 40}, {25, 25}}) {
    const Eigen::MatrixXd a = gaussian(rows, cols, 7 + std::uint64_t(rows));
    const ctrlkit::detail::BasicPivotedQr<> qr(a, 1e-10);
    const Eigen::Index k = std::min(rows, cols);
    const Eigen::MatrixXd q = qr.householder_q() * Eigen::MatrixXd::Identity(rows, rows);
    const Eigen::MatrixXd r = qr.matrix_qr().triangularView<Eigen::Upper>();
    Eigen::MatrixXd ap(rows, cols);
    for (Eigen::Index j = 0; j < cols; ++j) ap.col(j) = a.col(qr.permutation()[std::size_t(j)]);
    EXPECT_LE((q * r - ap).cwiseAbs().maxCoeff(), 1e-12) << rows << "x" << cols;
    EXPECT_LE((q.transpose() * q - Eigen::MatrixXd::Identity(rows, rows)).cwiseAbs().maxCoeff(), 1e-12);
    for (Eigen::Index i = 0; i + 1 < k; ++i)
      EXPECT_GE(std::abs(r(i, i)), std::abs(r(i + 1, i + 1)) * (1 - 1e-12));
    EXPECT_EQ(qr.rank(), k);
  }
}

// Rank of a product of Gaussian factors, rank 7 by construction (its 8th singular value is rounding,
// about 1e-15 of the first): the threshold 1e-10 separates them.
TEST(PivotedQr, RankOfALowRankProduct) {
  const Eigen::MatrixXd a = gaussian(30, 7, 3) * gaussian(7, 20, 4);
  EXPECT_EQ(ctrlkit::detail::pivoted_qr_rank<>(a, 1e-10), 7);
  EXPECT_EQ(ctrlkit::detail::pivoted_qr_rank<>(Eigen::MatrixXd(a.transpose()), 1e-10), 7);
  EXPECT_EQ(ctrlkit::detail::pivoted_qr_rank<>(Eigen::MatrixXd::Zero(4, 3), 1e-10), 0);
}

}  // namespace
