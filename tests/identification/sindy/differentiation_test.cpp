// SPDX-License-Identifier: BSD-3-Clause
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/identification/sindy.hpp>

#include "support/test_support.hpp"

namespace {

namespace sindy = ctrlkit::identification::sindy;
namespace tol = ctrlkit::testing::tol;

// Samples of a polynomial of degree `deg` (columns: t^deg and a second shifted one) at times t.
Eigen::MatrixXd poly(const Eigen::VectorXd& t, int deg) {
  Eigen::MatrixXd x(t.size(), 2);
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    x(i, 0) = std::pow(t(i), deg);
    x(i, 1) = std::pow(t(i) - 0.3, deg) + 2.0;
  }
  return x;
}
Eigen::MatrixXd dpoly(const Eigen::VectorXd& t, int deg) {
  Eigen::MatrixXd x(t.size(), 2);
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    x(i, 0) = deg * std::pow(t(i), deg - 1);
    x(i, 1) = deg * std::pow(t(i) - 0.3, deg - 1);
  }
  return x;
}

TEST(FiniteDifference, ExactForPolynomialsOfTheOrder) {
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(40, 0.0, 0.78);
  const double dt = t(1) - t(0);
  // Order 2 is exact for quadratics, order 4 for quartics (both ends one-sided); the residual is
  // rounding of O(1) values divided by dt = 0.02: ~1e-13.
  EXPECT_TRUE(ctrlkit::testing::near(sindy::finite_difference(poly(t, 2), dt, 2), dpoly(t, 2), 1e-12));
  EXPECT_TRUE(ctrlkit::testing::near(sindy::finite_difference(poly(t, 4), dt, 4), dpoly(t, 4), 1e-12));
}

TEST(FiniteDifference, NonUniformTimeIsExactForPolynomialsAndMatchesUniform) {
  Eigen::VectorXd t(30);
  for (Eigen::Index i = 0; i < t.size(); ++i) t(i) = 0.05 * double(i) + 0.01 * std::sin(double(i));
  EXPECT_TRUE(ctrlkit::testing::near(sindy::finite_difference(poly(t, 2), t, 2), dpoly(t, 2), 1e-11));
  EXPECT_TRUE(ctrlkit::testing::near(sindy::finite_difference(poly(t, 4), t, 4), dpoly(t, 4), 1e-10));
  const Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(30, 0.0, 29 * 0.05);
  for (int order : {2, 4})
    EXPECT_TRUE(ctrlkit::testing::near(sindy::finite_difference(poly(u, 3), u, order),
                                       sindy::finite_difference(poly(u, 3), 0.05, order), 1e-11));
}

TEST(SavitzkyGolay, SmoothingPreservesPolynomialsOfItsOrder) {
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(50, -1.0, 1.0);
  // A cubic is reproduced exactly by a cubic local fit, at the ends too ("interp" mode).
  EXPECT_TRUE(ctrlkit::testing::near(sindy::savitzky_golay_smooth(poly(t, 3), 11, 3), poly(t, 3), 1e-13));
}

TEST(SavitzkyGolay, SmoothingReducesNoise) {
  auto gen = ctrlkit::testing::rng(5);
  std::normal_distribution<double> normal(0.0, 0.01);
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(1000, 0.0, 10.0);
  Eigen::MatrixXd x(t.size(), 1), clean(t.size(), 1);
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    clean(i, 0) = std::sin(t(i));
    x(i, 0) = clean(i, 0) + normal(gen);
  }
  const double before = (x - clean).norm(), after = (sindy::savitzky_golay_smooth(x) - clean).norm();
  // A cubic fit over 11 points keeps ~ sqrt(0.4) of white noise; require at least a factor 1.4.
  EXPECT_LT(after, before / 1.4);
}

TEST(SpectralDerivative, SpectrallyAccurateOnPeriodicData) {
  const int n = 64;
  const double period = 2.0 * std::numbers::pi, dt = period / n;
  Eigen::MatrixXd x(n, 1), dx(n, 1);
  for (int i = 0; i < n; ++i) {
    const double t = i * dt;
    x(i, 0) = std::sin(3.0 * t) + 0.5 * std::cos(t);
    dx(i, 0) = 3.0 * std::cos(3.0 * t) - 0.5 * std::sin(t);
  }
  // Band-limited signal: exact up to FFT rounding (~n eps |x|).
  EXPECT_TRUE(ctrlkit::testing::near(sindy::spectral_derivative(x, dt), dx, 1e-12));
}

}  // namespace
