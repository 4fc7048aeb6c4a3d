// SPDX-License-Identifier: BSD-3-Clause
// The eigenvalue-only Hessenberg QR of lti/detail/eigenvalues.hpp (used for spectral radii and by the
// tests of identified models), against matrices whose spectra are known by construction: orthogonal
// similarities of block-diagonal matrices, a companion matrix of a polynomial with known roots, the cyclic
// shift (roots of unity, where the plain Francis iteration stalls and the exceptional shifts are needed)
// and a Jordan block.
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/QR>

#include <ctrlkit/lti/detail/eigenvalues.hpp>
#include <support/test_support.hpp>

namespace {

namespace ld = ctrlkit::lti::detail;
using cplx = std::complex<double>;

// Max over the expected eigenvalues of the distance to the nearest computed one, and the other way round
// (so multiplicities and spurious values both count).
double spectrum_distance(const Eigen::VectorXcd& got, const std::vector<cplx>& want) {
  if (got.size() != Eigen::Index(want.size())) return std::numeric_limits<double>::infinity();
  double worst = 0.0;
  for (const cplx& w : want) {
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < got.size(); ++i) best = std::min(best, std::abs(got(i) - w));
    worst = std::max(worst, best);
  }
  for (Eigen::Index i = 0; i < got.size(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (const cplx& w : want) best = std::min(best, std::abs(got(i) - w));
    worst = std::max(worst, best);
  }
  return worst;
}

// T = blockdiag of 2 x 2 blocks [a b; -b a] (eigenvalues a ± ib) and 1 x 1 blocks, hidden by a random
// orthogonal Q: A = Q T Qᵀ has T's spectrum exactly, and a backward-stable method returns it to a small
// multiple of eps ||A|| (the blocks are normal, so the eigenvalues are perfectly conditioned).
TEST(LtiEigenvalues, OrthogonalSimilarityOfKnownBlocks) {
  auto gen = ctrlkit::testing::rng(11);
  for (int n = 1; n <= 14; ++n) {
    const Eigen::MatrixXd t0 = ctrlkit::testing::uniform_matrix(gen, n, n, -1.0, 1.0);
    Eigen::MatrixXd t = Eigen::MatrixXd::Zero(n, n);
    std::vector<cplx> want;
    int i = 0;
    for (; i + 1 < n; i += 2) {  // pairs, one real value at the end when n is odd
      const double a = t0(i, 0), b = 0.1 + std::abs(t0(i, 1));
      t(i, i) = t(i + 1, i + 1) = a;
      t(i, i + 1) = b;
      t(i + 1, i) = -b;
      want.emplace_back(a, b);
      want.emplace_back(a, -b);
    }
    if (i < n) {
      t(i, i) = t0(i, 0);
      want.emplace_back(t0(i, 0), 0.0);
    }
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(ctrlkit::testing::uniform_matrix(gen, n, n, -1.0, 1.0));
    const Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd a = q * t * q.transpose();
    const ld::Eigenvalues e = ld::eigenvalues(a);
    ASSERT_TRUE(e.converged) << n;
    EXPECT_LT(spectrum_distance(e.values, want), 1e-13) << n;
    double rho = 0.0;
    for (const cplx& w : want) rho = std::max(rho, std::abs(w));
    EXPECT_NEAR(ld::spectral_radius(a), rho, 1e-13) << n;
    // Complex pairs come as (re + i im, re - i im), im > 0 first, at adjacent positions.
    for (int k = 0; k < n; ++k)
      if (e.values(k).imag() > 0.0) {
        ASSERT_LT(k + 1, n);
        EXPECT_EQ(e.values(k + 1), std::conj(e.values(k))) << n;
      }
  }
}

// Scaling by 1e±200 scales the spectrum (the matrix is normalised before the iteration: no overflow).
TEST(LtiEigenvalues, ExtremeScales) {
  Eigen::MatrixXd a(3, 3);
  a << 0.5, 0.4, 0.0, -0.3, 0.6, 0.1, 0.0, 0.0, -0.7;  // 0.55 ± i sqrt(0.1175), -0.7
  const std::vector<cplx> want{{0.55, std::sqrt(0.1175)}, {0.55, -std::sqrt(0.1175)}, {-0.7, 0.0}};
  for (const double s : {1e-200, 1.0, 1e200}) {
    const ld::Eigenvalues e = ld::eigenvalues(s * a);
    ASSERT_TRUE(e.converged);
    EXPECT_LT(spectrum_distance(e.values / s, want), 1e-14) << s;
  }
}

// Companion matrix of (z - 0.9)(z + 0.5)(z² - 1.2 z + 0.61) = z⁴ - 1.6 z³ + 0.64 z² + 0.296 z - 0.2745:
// roots 0.9, -0.5, 0.6 ± 0.5i (simple and separated; the companion form conditions them to ~1e-14).
TEST(LtiEigenvalues, CompanionMatrixOfKnownRoots) {
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(4, 4);
  c.row(0) << 1.6, -0.64, -0.296, 0.2745;
  c(1, 0) = c(2, 1) = c(3, 2) = 1.0;
  const ld::Eigenvalues e = ld::eigenvalues(c);
  ASSERT_TRUE(e.converged);
  EXPECT_LT(spectrum_distance(e.values, {{0.9, 0.0}, {-0.5, 0.0}, {0.6, 0.5}, {0.6, -0.5}}), 1e-12);
  EXPECT_NEAR(ld::spectral_radius(c), 0.9, 1e-12);
}

// The cyclic shift of length n has the n-th roots of unity as eigenvalues; Francis steps with the
// standard shifts make no progress on it, so this exercises the exceptional shifts.
TEST(LtiEigenvalues, CyclicShiftNeedsExceptionalShifts) {
  for (Eigen::Index n = 2; n <= 9; ++n) {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
    for (Eigen::Index i = 0; i + 1 < n; ++i) a(i + 1, i) = 1.0;
    a(0, n - 1) = 1.0;
    std::vector<cplx> want;
    for (Eigen::Index k = 0; k < n; ++k)
      want.push_back(std::polar(1.0, 2.0 * std::numbers::pi * double(k) / double(n)));
    const ld::Eigenvalues e = ld::eigenvalues(a);
    ASSERT_TRUE(e.converged) << n;
    EXPECT_LT(spectrum_distance(e.values, want), 1e-12) << n;
    EXPECT_NEAR(ld::spectral_radius(a), 1.0, 1e-12) << n;
  }
}

// A 4 x 4 Jordan block at 0.8: the eigenvalue is defective, so rounding of order eps moves it by about
// eps^(1/4) ~ 1e-4 (the computed values lie on a circle of that radius); the radius stays within that.
TEST(LtiEigenvalues, JordanBlockWithinItsConditioning) {
  Eigen::MatrixXd a = 0.8 * Eigen::MatrixXd::Identity(4, 4);
  for (Eigen::Index i = 0; i + 1 < 4; ++i) a(i, i + 1) = 1.0;
  const Eigen::MatrixXd hidden = a.transpose();  // lower bidiagonal: the Hessenberg reduction has work to do
  EXPECT_NEAR(ld::spectral_radius(hidden), 0.8, 1e-3);
  const ld::Eigenvalues e = ld::eigenvalues(hidden);
  ASSERT_TRUE(e.converged);
  EXPECT_LT(spectrum_distance(e.values, {0.8, 0.8, 0.8, 0.8}), 1e-3);
}

// Empty, zero and 1 x 1 matrices exactly; non-finite input reports non-convergence and an infinite bound
// (so a spectral radius is never understated), not NaN.
TEST(LtiEigenvalues, EdgeCases) {
  EXPECT_EQ(ld::eigenvalues(Eigen::MatrixXd(0, 0)).values.size(), 0);
  EXPECT_EQ(ld::spectral_radius(Eigen::MatrixXd(0, 0)), 0.0);
  EXPECT_EQ(ld::spectral_radius(Eigen::MatrixXd::Zero(3, 3)), 0.0);
  EXPECT_EQ(ld::spectral_radius(Eigen::MatrixXd::Constant(1, 1, -2.5)), 2.5);
  Eigen::MatrixXd bad = Eigen::MatrixXd::Identity(2, 2);
  bad(0, 1) = std::numeric_limits<double>::quiet_NaN();
  const ld::Eigenvalues e = ld::eigenvalues(bad);
  EXPECT_FALSE(e.converged);
  EXPECT_EQ(e.unconverged_bound, std::numeric_limits<double>::infinity());
  EXPECT_EQ(ld::spectral_radius(bad), std::numeric_limits<double>::infinity());
}

}  // namespace
