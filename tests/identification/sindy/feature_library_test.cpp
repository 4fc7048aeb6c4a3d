// SPDX-License-Identifier: BSD-3-Clause
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/autodiff/dual.hpp>
#include <ctrlkit/identification/sindy.hpp>

#include "support/test_support.hpp"

namespace {

namespace sindy = ctrlkit::identification::sindy;
namespace tol = ctrlkit::testing::tol;
using Names = std::vector<std::string>;

TEST(PolynomialLibrary, OrderAndNamesFollowPysindy) {
  const sindy::FeatureLibrary lib = sindy::polynomial_library(2, {.degree = 3});
  EXPECT_EQ(lib.names(),
            (Names{"1", "x0", "x1", "x0^2", "x0 x1", "x1^2", "x0^3", "x0^2 x1", "x0 x1^2", "x1^3"}));
}

TEST(PolynomialLibrary, CountIsBinomialWithoutBias) {
  // Monomials of degree 1..d in n variables: C(n + d, d) - 1.
  EXPECT_EQ(sindy::polynomial_library(4, {.degree = 3, .include_bias = false}).size(), 35 - 1);
}

TEST(PolynomialLibrary, InteractionOnlyHasDistinctVariables) {
  const sindy::FeatureLibrary lib = sindy::polynomial_library(3, {.degree = 3, .interaction_only = true});
  EXPECT_EQ(lib.names(), (Names{"1", "x0", "x1", "x2", "x0 x1", "x0 x2", "x1 x2", "x0 x1 x2"}));
}

TEST(FourierLibrary, OrderNamesAndValues) {
  const sindy::FeatureLibrary lib = sindy::fourier_library(2, 2);
  EXPECT_EQ(lib.names(), (Names{"sin(1 x0)", "cos(1 x0)", "sin(1 x1)", "cos(1 x1)", "sin(2 x0)", "cos(2 x0)",
                                "sin(2 x1)", "cos(2 x1)"}));
  Eigen::MatrixXd z(1, 2);
  z << 0.3, -1.1;
  const Eigen::MatrixXd th = lib.evaluate(z);
  // Same libm calls: exact.
  EXPECT_EQ(th(0, 5), std::cos(2 * 0.3));
  EXPECT_EQ(th(0, 6), std::sin(2 * -1.1));
}

TEST(FeatureLibrary, ConcatenationTensorAndCustomNames) {
  const sindy::FeatureLibrary id = sindy::identity_library(2, {"x", "y"});
  const sindy::FeatureLibrary ex = sindy::custom_library(
      2, {{[](double v) { return std::exp(v); }, [](double v) { return std::exp(v); }, "exp({})"}},
      {"x", "y"});
  EXPECT_EQ((id + ex).names(), (Names{"x", "y", "exp(x)", "exp(y)"}));
  EXPECT_EQ((id * ex).names(), (Names{"x exp(x)", "x exp(y)", "y exp(x)", "y exp(y)"}));
}

TEST(FeatureLibrary, BlockEvaluationEqualsPointEvaluation) {
  auto gen = ctrlkit::testing::rng(7);
  const sindy::FeatureLibrary lib =
      sindy::polynomial_library(3, {.degree = 3}) + sindy::fourier_library(3, 2) +
      sindy::polynomial_library(3, {.degree = 1, .include_bias = false}) *
          sindy::custom_library(3, {{[](double v) { return std::tanh(v); }, {}, "tanh({})"}});
  const Eigen::MatrixXd z = ctrlkit::testing::uniform_matrix(gen, 50, 3, -2.0, 2.0);
  const Eigen::MatrixXd th = lib.evaluate(z);
  for (Eigen::Index i = 0; i < z.rows(); ++i) {
    const Eigen::VectorXd zi = z.row(i).transpose();
    // Same products in the same order, except sin/cos, which Eigen may vectorise: a few ulps.
    EXPECT_TRUE(
        ctrlkit::testing::near_rel(th.row(i).transpose(), lib.evaluate_point<double>(zi), tol::exact));
  }
}

TEST(FeatureLibrary, PointEvaluationPropagatesDuals) {
  using D = ctrlkit::ad::Dual<double>;
  const sindy::FeatureLibrary lib =
      sindy::polynomial_library(2, {.degree = 2}) + sindy::fourier_library(2, 1) +
      sindy::custom_library(
          2, {{[](double v) { return std::exp(v); }, [](double v) { return std::exp(v); }, "e({})"}});
  const double x = 0.7, y = -0.4;
  ctrlkit::Vector<D, Eigen::Dynamic> z(2);
  z << D::variable(x, 0), D(y);  // d/dx
  const auto th = lib.evaluate_point<D>(z);
  // Analytic d/dx of 1, x, y, x^2, xy, y^2, sin x, cos x, sin y, cos y, e^x, e^y.
  const std::vector<double> expected{0, 1, 0, 2 * x, y, 0, std::cos(x), -std::sin(x), 0, 0, std::exp(x), 0};
  ASSERT_EQ(th.size(), 12);
  for (int j = 0; j < 12; ++j) EXPECT_NEAR(th(j).derivative(0), expected[std::size_t(j)], tol::exact) << j;
}

TEST(FeatureLibrary, RejectsBadConstruction) {
  EXPECT_THROW(
      {
        try {
          (void)sindy::polynomial_library(2, {.degree = 0});
        } catch (const ctrlkit::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("degree must be >= 1"), std::string::npos);
          throw;
        }
      },
      ctrlkit::invalid_argument);
  EXPECT_THROW((void)(sindy::identity_library(2) + sindy::identity_library(3)), ctrlkit::invalid_argument);
  EXPECT_THROW((void)sindy::FeatureLibrary(2, {"a"}), ctrlkit::invalid_argument);
}

}  // namespace
