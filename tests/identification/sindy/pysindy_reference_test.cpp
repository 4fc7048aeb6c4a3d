// SPDX-License-Identifier: BSD-3-Clause
// SINDy on the Lorenz reference trajectories against PySINDy's own results (tests/data/sindy/README.md).
#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/identification/sindy.hpp>

#include "identification/sindy/sindy_test_data.hpp"
#include "support/test_support.hpp"

namespace {

namespace sindy = ctrlkit::identification::sindy;
namespace data = ctrlkit::testing::sindy;
constexpr double reference_dt = 0.002;

// Entrywise relative agreement on the support, and an identical support.
::testing::AssertionResult same_coefficients(const Eigen::MatrixXd& actual, const Eigen::MatrixXd& expected,
                                             double rel) {
  if (actual.rows() != expected.rows() || actual.cols() != expected.cols())
    return ::testing::AssertionFailure() << "shape mismatch";
  for (Eigen::Index i = 0; i < actual.rows(); ++i)
    for (Eigen::Index j = 0; j < actual.cols(); ++j) {
      const double a = actual(i, j), e = expected(i, j);
      if ((a == 0.0) != (e == 0.0))
        return ::testing::AssertionFailure()
               << "support differs at (" << i << "," << j << "): " << a << " vs " << e;
      if (std::abs(a - e) > rel * std::abs(e))
        return ::testing::AssertionFailure() << "(" << i << "," << j << "): " << a << " vs " << e
                                             << ", rel. error " << std::abs(a - e) / std::abs(e);
    }
  return ::testing::AssertionSuccess();
}

TEST(FiniteDifference, EqualsPysindyDerivativesOnLorenz) {
  const Eigen::MatrixXd d = data::read_csv(data::data_path("lorenz_N10000.csv"));
  ASSERT_EQ(d.rows(), 10000);
  const Eigen::MatrixXd dx = sindy::finite_difference(d.middleCols(1, 3), reference_dt);
  // Same formula, possibly other operation order: rounding of x (|x| < 50, eps |x| ~ 1e-14) divided by
  // 2 dt gives ~3e-12 absolute; 1e-11 leaves a margin (|dx| reaches ~300).
  EXPECT_TRUE(ctrlkit::testing::near(dx, d.middleCols(4, 3), 1e-11));
}

class PysindyLorenz : public ::testing::TestWithParam<int> {};

TEST_P(PysindyLorenz, StlsqCoefficientsEqualPysindy) {
  const int n = GetParam();
  const Eigen::MatrixXd d = data::read_csv(data::data_path("lorenz_N" + std::to_string(n) + ".csv"));
  ASSERT_EQ(d.rows(), n);
  const std::string json = data::data_path("pysindy_coeffs_N" + std::to_string(n) + ".json");
  const Eigen::MatrixXd expected = data::read_json_matrix(json, "coefficients").transpose();  // p x m
  ASSERT_EQ(expected.rows(), 10);
  const sindy::FeatureLibrary lib = sindy::polynomial_library(3, {.degree = 2});
  const sindy::SindyFit f =
      sindy::fit(lib, d.middleCols(1, 3), 3, reference_dt, sindy::Stlsq{.threshold = 0.1, .alpha = 0.05});
  EXPECT_EQ(f.optimizer.status, ctrlkit::Status::success);
  // 1e-8 relative (the requirement): PySINDy solves the final refit by SVD, ctrlkit by the
  // scaled normal equations; they differ by ~cond(Theta_S)^2 eps ~ 1e-11 here.
  EXPECT_TRUE(same_coefficients(f.model.coefficients(), expected, 1e-8));
  EXPECT_EQ(lib.names(), (std::vector<std::string>{"1", "x0", "x1", "x2", "x0^2", "x0 x1", "x0 x2", "x1^2",
                                                   "x1 x2", "x2^2"}));
}

INSTANTIATE_TEST_SUITE_P(SampleCounts, PysindyLorenz, ::testing::Values(10000, 100000));

TEST(SindyStream, ChunkedSamplesEqualBatchFit) {
  const Eigen::MatrixXd d = data::read_csv(data::data_path("lorenz_N10000.csv"));
  const Eigen::MatrixXd x = d.middleCols(1, 3);
  const sindy::FeatureLibrary lib = sindy::polynomial_library(3);
  const sindy::SindyFit batch = sindy::fit(lib, x, 3, reference_dt);
  sindy::SindyStream stream(lib, 3, reference_dt);
  // Uneven chunks, including 1- and 2-row ones, so the difference stencil straddles boundaries.
  Eigen::Index r = 0;
  for (Eigen::Index len : {1, 2, 777, 1, 5000}) {
    stream.add_samples(x.middleRows(r, len));
    r += len;
  }
  stream.add_samples(x.bottomRows(x.rows() - r));
  const sindy::SindyFit s = stream.fit();
  EXPECT_EQ(s.optimizer.support.cast<int>().sum(), batch.optimizer.support.cast<int>().sum());
  // Only the Gram summation order differs (chunk boundaries): ~1e-15 relative in G, amplified by
  // cond(Theta_S)^2 ~ 1e4 at most.
  EXPECT_TRUE(ctrlkit::testing::near_rel(s.model.coefficients(), batch.model.coefficients(), 1e-10));
}

}  // namespace
