// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Shared helpers for ctrlkit's tests: matrix comparison, named tolerances, deterministic random data.

#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>

/// Expects `expr` to throw `ctrlkit::invalid_argument` whose message contains `text` (the message is
/// printed when it does not).
#define CTRLKIT_EXPECT_INVALID(expr, text)                                            \
  EXPECT_THROW(                                                                       \
      {                                                                               \
        try {                                                                         \
          expr;                                                                       \
        } catch (const ctrlkit::invalid_argument& e) {                                \
          EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what(); \
          throw;                                                                      \
        }                                                                             \
      },                                                                              \
      ctrlkit::invalid_argument)

namespace ctrlkit::testing {

/// Named tolerances. Each use says why the value fits the computation under test.
namespace tol {
inline constexpr double exact = 1e-13;   ///< a few ulps of O(1) results: same math, other order
inline constexpr double tight = 1e-12;   ///< two derivations of the same quantity
inline constexpr double fd_step = 1e-6;  ///< central-difference step: error O(h^2) ~ 1e-12 * f'''
inline constexpr double finite_diff =
    1e-6;  ///< central differences vs exact derivatives (rounding/h ~ 1e-10 and truncation)
}  // namespace tol

/// Max-norm comparison of two matrices of equal shape, with a message naming the worst entry.
template <class A, class B>
::testing::AssertionResult near(const Eigen::MatrixBase<A>& actual, const Eigen::MatrixBase<B>& expected,
                                double tol) {
  if (actual.rows() != expected.rows() || actual.cols() != expected.cols())
    return ::testing::AssertionFailure() << "shape " << actual.rows() << "x" << actual.cols() << " vs "
                                         << expected.rows() << "x" << expected.cols();
  double worst = 0.0;
  Eigen::Index wi = 0, wj = 0;
  for (Eigen::Index j = 0; j < actual.cols(); ++j)
    for (Eigen::Index i = 0; i < actual.rows(); ++i) {
      const double e = std::abs(double(actual(i, j)) - double(expected(i, j)));
      if (!(e <= worst)) {
        worst = e;
        wi = i;
        wj = j;
      }
    }
  if (worst <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "max |difference| " << worst << " > " << tol << " at (" << wi << "," << wj
         << "): " << double(actual(wi, wj)) << " vs " << double(expected(wi, wj));
}

/// Like `near`, relative to max(1, |expected|_max).
template <class A, class B>
::testing::AssertionResult near_rel(const Eigen::MatrixBase<A>& actual, const Eigen::MatrixBase<B>& expected,
                                    double rel) {
  const double scale = std::max(1.0, expected.template cast<double>().cwiseAbs().maxCoeff());
  return near(actual, expected, rel * scale);
}

/// A seeded generator: tests use deterministic data only.
inline std::mt19937_64 rng(std::uint64_t seed = 20261213) { return std::mt19937_64{seed}; }

/// A vector with entries uniform in [lo, hi].
template <int N>
Eigen::Matrix<double, N, 1> uniform_vector(std::mt19937_64& gen, double lo, double hi, int n = N) {
  std::uniform_real_distribution<double> d(lo, hi);
  Eigen::Matrix<double, N, 1> v(n);
  for (int i = 0; i < n; ++i) v(i) = d(gen);
  return v;
}

/// A matrix with entries uniform in [lo, hi].
inline Eigen::MatrixXd uniform_matrix(std::mt19937_64& gen, int rows, int cols, double lo, double hi) {
  std::uniform_real_distribution<double> d(lo, hi);
  Eigen::MatrixXd m(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) m(i, j) = d(gen);
  return m;
}

/// `CTRLKIT_DATA_DIR` + "/" + `rel`, or "" when the data folder is not configured or lacks the file.
std::string data_file(const std::string& rel);

}  // namespace ctrlkit::testing

inline std::string ctrlkit::testing::data_file(const std::string& rel) {
#ifdef CTRLKIT_DATA_DIR
  const std::string dir = CTRLKIT_DATA_DIR;
  if (dir.empty()) return {};
  const std::string path = dir + "/" + rel;
  if (std::FILE* f = std::fopen(path.c_str(), "r")) {
    std::fclose(f);
    return path;
  }
#else
  (void)rel;
#endif
  return {};
}
