// SPDX-License-Identifier: BSD-3-Clause
// The module's one SVD (Householder QR to a square factor, then Jacobi) and the right division by a
// triangular factor, against matrices built with known singular values and against each other.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include <ctrlkit/identification/subspace.hpp>

namespace {

namespace cd = ctrlkit::detail;

// A random orthonormal r x r matrix (the Q of a Householder QR of a random matrix).
Eigen::MatrixXd orthonormal(Eigen::Index r, int seed) {
  std::srand(static_cast<unsigned>(seed));
  const Eigen::MatrixXd g = Eigen::MatrixXd::Random(r, r);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(g);
  return qr.householderQ() * Eigen::MatrixXd::Identity(r, r);
}

// A = U0 diag(σ) V0ᵀ with σ = 10^0, 10^-1, ..., so the singular values are known exactly; the SVD must
// return them to a few ulps of σ_1 (backward stability), reconstruct A to 1e-14 ||A|| and give
// orthonormal factors, for tall, wide and square shapes and thin or full U and V.
TEST(SubspaceSvd, KnownSingularValuesEveryShape) {
  for (const auto& [r, c] : {std::pair<Eigen::Index, Eigen::Index>{7, 4}, {4, 7}, {5, 5}, {9, 1}, {1, 6}}) {
    const Eigen::Index k = std::min(r, c);
    Eigen::VectorXd sigma(k);
    for (Eigen::Index i = 0; i < k; ++i) sigma(i) = std::pow(10.0, -double(i));
    const Eigen::MatrixXd u0 = orthonormal(r, 1 + int(r)), v0 = orthonormal(c, 2 + int(c));
    const Eigen::MatrixXd a = u0.leftCols(k) * sigma.asDiagonal() * v0.leftCols(k).transpose();
    const cd::Svd thin = cd::svd(a, cd::svd_u | cd::svd_v);
    ASSERT_EQ(thin.values.size(), k);
    EXPECT_LT((thin.values - sigma).cwiseAbs().maxCoeff(), 1e-14) << r << " x " << c;
    EXPECT_LT((thin.U * thin.values.asDiagonal() * thin.V.transpose() - a).norm(), 1e-14) << r << " x " << c;
    EXPECT_LT((thin.U.transpose() * thin.U - Eigen::MatrixXd::Identity(k, k)).norm(), 1e-14);
    EXPECT_LT((thin.V.transpose() * thin.V - Eigen::MatrixXd::Identity(k, k)).norm(), 1e-14);
    const cd::Svd full = cd::svd(a, cd::svd_full_u | cd::svd_full_v);
    ASSERT_EQ(full.U.cols(), r);
    ASSERT_EQ(full.V.cols(), c);
    EXPECT_LT((full.U.transpose() * full.U - Eigen::MatrixXd::Identity(r, r)).norm(), 1e-14);
    EXPECT_LT((full.V.transpose() * full.V - Eigen::MatrixXd::Identity(c, c)).norm(), 1e-14);
    // The complements are orthogonal to the range (left) and to the row space (right).
    EXPECT_LT((full.U.rightCols(r - k).transpose() * a).norm(), 1e-14);
    EXPECT_LT((a * full.V.rightCols(c - k)).norm(), 1e-14);
    EXPECT_LT((cd::svd(a).values - sigma).cwiseAbs().maxCoeff(), 1e-14);
  }
}

// The minimum-norm least squares of a rank-2 system: the solution is orthogonal to the null space and
// satisfies the normal equations of the kept directions (Aᵀ(A x - b) = 0).
TEST(SubspaceSvd, MinimumNormLeastSquaresOfARankDeficientSystem) {
  const Eigen::MatrixXd u0 = orthonormal(6, 3), v0 = orthonormal(4, 4);
  const Eigen::MatrixXd a =
      u0.leftCols(2) * Eigen::Vector2d(3.0, 0.5).asDiagonal() * v0.leftCols(2).transpose();
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(6, -1.0, 2.0);
  const Eigen::VectorXd x = cd::lstsq(a, b, 1e-10);
  EXPECT_LT((v0.rightCols(2).transpose() * x).norm(), 1e-14);
  EXPECT_LT((a.transpose() * (a * x - b)).norm(), 1e-13);
}

// X T = B for a lower-triangular T: substitution and the SVD route agree on a nonsingular T.
TEST(SubspaceSvd, RightDivisionBySubstitutionEqualsLeastSquares) {
  std::srand(7u);
  Eigen::MatrixXd t = Eigen::MatrixXd::Random(8, 8).triangularView<Eigen::Lower>();
  t.diagonal().array() += 3.0;
  const Eigen::MatrixXd b = Eigen::MatrixXd::Random(3, 8);
  const Eigen::MatrixXd by_substitution = cd::right_divide_lower(b, t, true, 1e-10);
  const Eigen::MatrixXd by_svd = cd::right_divide_lower(b, t, false, 1e-10);
  EXPECT_LT((by_substitution * t - b).norm(), 1e-13);
  EXPECT_LT((by_substitution - by_svd).norm(), 1e-13);
}

// The subspace step's SVD (`left_svd`: Gram eigenproblem, then one-sided Jacobi; `refine_leading_svd`)
// against the module's Jacobi SVD and against the singular values the matrix was built with, on the
// step's shapes (60 x 80 and 90 x 120: six outputs with s = 10 and s = 15; 10 x 20: one output) and three
// spectra: noisy (6 values 1 .. 0.2 above a tail 1e-2 .. 1e-3), graded down to 1e-13 (values below
// sqrt(ε) σ₁, where the Gram matrix alone loses them: its eigenvalues carry an error of ε σ₁², which
// gave errors of 1e-10 σ₁ on such values before the Jacobi sweeps), and exact rank 6 (a zero tail).
// Tolerances: both SVDs are backward stable, so each value is within a few r ε σ₁ ≈ 1e-13 σ₁ of the exact
// one (r <= 90); the leading 6-dimensional subspaces agree to ε σ₁ / gap with a gap >= 0.1 σ₁, measured by
// the sine of the largest principal angle ||U_refᵀ(:, 6:) U(:, 0:6)||₂ (1e-12 leaves a 50x margin).
TEST(SubspaceLeftSvd, AgreesWithTheJacobiSvdOnValuesAndLeadingSubspace) {
  struct Case {
    Eigen::Index r, c;
    int spectrum;  // 0 noisy, 1 graded, 2 exact rank 6
  };
  for (const Case& k : {Case{60, 80, 0}, Case{90, 120, 0}, Case{10, 20, 0}, Case{60, 80, 1}, Case{90, 120, 2},
                        Case{10, 20, 2}}) {
    Eigen::VectorXd sigma(k.r);
    for (Eigen::Index i = 0; i < k.r; ++i) {
      if (i < 6)
        sigma(i) = 1.0 - 0.16 * double(i);
      else if (k.spectrum == 0)
        sigma(i) = 1e-2 * std::pow(0.1, double(i - 6) / double(k.r - 6));
      else if (k.spectrum == 1)
        sigma(i) = std::pow(10.0, -1.0 - 12.0 * double(i - 6) / double(k.r - 7));
      else
        sigma(i) = 0.0;
    }
    const Eigen::MatrixXd u0 = orthonormal(k.r, 11 + int(k.r)), v0 = orthonormal(k.c, 12 + int(k.c));
    const Eigen::MatrixXd a = u0 * sigma.asDiagonal() * v0.leftCols(k.r).transpose();
    const cd::Svd ref = cd::svd(a, cd::svd_u);
    cd::LeftSvd d = cd::left_svd(a);
    cd::refine_leading_svd(d, 6);
    const std::string what =
        std::to_string(k.r) + " x " + std::to_string(k.c) + ", spectrum " + std::to_string(k.spectrum);
    ASSERT_EQ(d.values.size(), k.r) << what;
    ASSERT_EQ(d.U.rows(), k.r) << what;
    ASSERT_EQ(d.U.cols(), k.r) << what;
    EXPECT_LT((d.values - sigma).cwiseAbs().maxCoeff(), 1e-13) << what;
    EXPECT_LT((d.values - ref.values).cwiseAbs().maxCoeff(), 1e-13) << what;
    for (Eigen::Index i = 0; i < 6; ++i)
      EXPECT_NEAR(d.values(i) / sigma(i), 1.0, 1e-13) << what << ", i " << i;
    EXPECT_LT((d.U.transpose() * d.U - Eigen::MatrixXd::Identity(k.r, k.r)).norm(), 1e-13) << what;
    const Eigen::MatrixXd cross = ref.U.rightCols(k.r - 6).transpose() * d.U.leftCols(6);
    EXPECT_LT(cd::svd(cross).values(0), 1e-12) << what;
    // U diag(σ) spans what A does: the leading columns reproduce A's projection onto them.
    EXPECT_LT((d.U.leftCols(6) * d.U.leftCols(6).transpose() * a -
               u0.leftCols(6) * sigma.head(6).asDiagonal() * v0.leftCols(6).transpose())
                  .norm(),
              1e-12)
        << what;
  }
  // A zero matrix: zero values and an orthonormal U.
  const cd::LeftSvd z = cd::left_svd(Eigen::MatrixXd::Zero(5, 8));
  EXPECT_EQ(z.values.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LT((z.U.transpose() * z.U - Eigen::MatrixXd::Identity(5, 5)).norm(), 1e-14);
}

// The root-free QL eigenvalues of a symmetric tridiagonal matrix against the analytic spectrum of the
// Toeplitz matrix tridiag(1, 0, 1) (2 cos(kπ/(r + 1))) and against Eigen's QR on random, graded and split
// matrices of sizes 2..97. Tolerance: both are backward stable, so each eigenvalue is within a few r ε ||T||
// of the exact one (r <= 97: 1e-13 ||T|| leaves a margin of about 5).
TEST(SubspaceTridiagonal, RootFreeQlAgreesWithTheAnalyticSpectrumAndEigensQr) {
  for (const Eigen::Index r : {2, 3, 10, 90}) {
    const Eigen::VectorXd d = Eigen::VectorXd::Zero(r), e = Eigen::VectorXd::Ones(r - 1);
    Eigen::VectorXd exact(r), got;
    for (Eigen::Index k = 0; k < r; ++k) exact(k) = 2.0 * std::cos(double(r - k) * M_PI / double(r + 1));
    ASSERT_TRUE(cd::tridiagonal_eigenvalues(d, e, got)) << r;
    EXPECT_LT((got - exact).cwiseAbs().maxCoeff(), 1e-13 * 2.0) << r;
  }
  std::srand(5);
  for (int t = 0; t < 120; ++t) {
    const Eigen::Index r = 2 + t % 96;
    Eigen::VectorXd d = Eigen::VectorXd::Random(r), e = Eigen::VectorXd::Random(r - 1);
    if (t % 3 == 1) {  // graded, positive: a Gram matrix's shape
      d = d.cwiseAbs2().cwiseAbs2();
      e *= 1e-3;
    }
    if (t % 7 == 3)  // already split into blocks
      for (Eigen::Index i = 0; i < r - 1; i += 4) e(i) = 0.0;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ref;
    ref.computeFromTridiagonal(d, e, Eigen::EigenvaluesOnly);
    Eigen::VectorXd got;
    ASSERT_TRUE(cd::tridiagonal_eigenvalues(d, e, got)) << t;
    const double norm = std::max(d.cwiseAbs().maxCoeff(), e.size() > 0 ? e.cwiseAbs().maxCoeff() : 0.0);
    EXPECT_LT((got - ref.eigenvalues()).cwiseAbs().maxCoeff(), 1e-13 * norm) << "case " << t << ", r " << r;
  }
}

// The subspace step's SVD (`gram_spectrum`, then `leading_left_svd` for n = 6) against the Jacobi SVD and the
// values the matrix was built with, on the shapes and spectra of the `left_svd` test plus a clustered one
// (1, 1, 1, 0.5, 0.5, 0.2 above a noise tail: equal values inside the leading six). The noisy and clustered
// spectra take the Gram path (every value above 1e-4 σ₁); the graded and exact ones `left_svd`'s.
// Tolerances: leading values from A itself within a few r ε σ₁ (1e-13); the others, from the Gram
// eigenvalues, within about ε σ₁² / σ_i ≤ 1e3 ε here (1e-12); the leading subspace to 8 sqrt(c) ε σ₁ / gap
// (gap >= 0.1 σ₁ after the sixth value: 2e-13, so 1e-12); U orthonormal to 1e-13.
TEST(SubspaceLeadingSvd, AgreesWithTheJacobiSvdOnValuesAndLeadingSubspace) {
  struct Case {
    Eigen::Index r, c;
    int spectrum;  // 0 noisy, 1 graded, 2 exact rank 6, 3 clustered
  };
  for (const Case& k : {Case{60, 80, 0}, Case{90, 120, 0}, Case{10, 20, 0}, Case{60, 80, 1}, Case{90, 120, 2},
                        Case{10, 20, 2}, Case{90, 120, 3}, Case{30, 240, 3}}) {
    Eigen::VectorXd sigma(k.r);
    const double clustered[6] = {1.0, 1.0, 1.0, 0.5, 0.5, 0.2};
    for (Eigen::Index i = 0; i < k.r; ++i) {
      if (i < 6)
        sigma(i) = k.spectrum == 3 ? clustered[i] : 1.0 - 0.16 * double(i);
      else if (k.spectrum == 0 || k.spectrum == 3)
        sigma(i) = 1e-2 * std::pow(0.1, double(i - 6) / double(k.r - 6));
      else if (k.spectrum == 1)
        sigma(i) = std::pow(10.0, -1.0 - 12.0 * double(i - 6) / double(k.r - 7));
      else
        sigma(i) = 0.0;
    }
    const Eigen::MatrixXd u0 = orthonormal(k.r, 21 + int(k.r)), v0 = orthonormal(k.c, 22 + int(k.c));
    const Eigen::MatrixXd a = u0 * sigma.asDiagonal() * v0.leftCols(k.r).transpose();
    const cd::Svd ref = cd::svd(a, cd::svd_u);
    const cd::GramSpectrum g = cd::gram_spectrum(a);
    const cd::Svd d = cd::leading_left_svd(a, g, 6);
    const std::string what =
        std::to_string(k.r) + " x " + std::to_string(k.c) + ", spectrum " + std::to_string(k.spectrum);
    EXPECT_EQ(g.from_gram, k.spectrum == 0 || k.spectrum == 3) << what;
    ASSERT_EQ(d.values.size(), k.r) << what;
    ASSERT_EQ(d.U.rows(), k.r) << what;
    ASSERT_EQ(d.U.cols(), 6) << what;
    EXPECT_LT((d.values - sigma).cwiseAbs().maxCoeff(), 1e-12) << what;
    EXPECT_LT((d.values - ref.values).cwiseAbs().maxCoeff(), 1e-12) << what;
    for (Eigen::Index i = 0; i < 6; ++i)
      EXPECT_NEAR(d.values(i) / sigma(i), 1.0, 1e-13) << what << ", i " << i;
    EXPECT_LT((d.U.transpose() * d.U - Eigen::MatrixXd::Identity(6, 6)).norm(), 1e-13) << what;
    const Eigen::MatrixXd cross = ref.U.rightCols(k.r - 6).transpose() * d.U;
    EXPECT_LT(cd::svd(cross).values(0), 1e-12) << what;
    EXPECT_LT(
        (d.U * d.U.transpose() * a - u0.leftCols(6) * sigma.head(6).asDiagonal() * v0.leftCols(6).transpose())
            .norm(),
        1e-12)
        << what;
  }
}

// The blocked Cholesky of the triangular factor against the unblocked one (`lti::detail::cholesky`) and
// against its definition, on sizes below, at and across the 24-column panels: L Lᵀ reproduces the matrix to
// 1e-14 of its norm (backward stability: a few n ε), the two factors agree to 1e-12 relative (condition about
// 1e3 here: forward error ≲ cond · n ε), the upper part is exactly zero; an indefinite matrix is refused.
TEST(SubspaceCholesky, BlockedEqualsUnblockedAndReproducesTheMatrix) {
  for (const Eigen::Index n : {1, 5, 24, 25, 70, 240}) {
    const Eigen::MatrixXd q = orthonormal(n, 7 + int(n));
    Eigen::VectorXd d(n);
    for (Eigen::Index i = 0; i < n; ++i)
      d(i) = std::pow(10.0, -3.0 * double(i) / double(std::max<Eigen::Index>(n - 1, 1)));
    const Eigen::MatrixXd a = q * d.asDiagonal() * q.transpose();
    Eigen::MatrixXd l = a, ref;
    ASSERT_TRUE(ctrlkit::identification::subspace::detail::blocked_cholesky(l)) << n;
    ASSERT_TRUE(ctrlkit::lti::detail::cholesky(a, ref)) << n;
    EXPECT_LE((l * l.transpose() - a).norm(), 1e-14 * a.norm()) << n;
    EXPECT_LE((l - ref).norm(), 1e-12 * ref.norm()) << n;
    EXPECT_EQ(l.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().cwiseAbs().maxCoeff(), 0.0) << n;
  }
  Eigen::MatrixXd indefinite = Eigen::MatrixXd::Identity(40, 40);
  indefinite(35, 35) = -1.0;
  EXPECT_FALSE(ctrlkit::identification::subspace::detail::blocked_cholesky(indefinite));
}

}  // namespace
