// SPDX-License-Identifier: BSD-3-Clause
#include <limits>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/identification/sindy.hpp>

#include "support/test_support.hpp"

namespace {

namespace sindy = ctrlkit::identification::sindy;

Eigen::MatrixXd smooth_data(Eigen::Index n) {
  Eigen::MatrixXd x(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    x(i, 0) = std::sin(0.1 * double(i));
    x(i, 1) = std::cos(0.13 * double(i));
  }
  return x;
}

TEST(SindyBadInput, FewerSamplesThanFeatures) {
  const Eigen::MatrixXd x = smooth_data(5);  // poly-2 in 2 variables: 6 features
  CTRLKIT_EXPECT_INVALID((void)sindy::fit(sindy::polynomial_library(2), x, 2, 0.1),
                         "fewer samples (5) than library features (6)");
}

TEST(SindyBadInput, NaNInData) {
  Eigen::MatrixXd x = smooth_data(50);
  x(17, 1) = std::numeric_limits<double>::quiet_NaN();
  CTRLKIT_EXPECT_INVALID((void)sindy::fit(sindy::polynomial_library(2), x, 2, 0.1),
                         "x: expected finite entries, got nan at (17, 1)");
  CTRLKIT_EXPECT_INVALID((void)sindy::fit(sindy::polynomial_library(2), smooth_data(50), x, sindy::Stlsq{}),
                         "derivatives: expected finite entries, got nan at (17, 1)");
}

// The exact model x' = 1e305: every derivative is finite, but their sum over 50 samples is not. The fit
// used to come back as success with zero coefficients; it is refused, naming the cause.
TEST(SindyBadInput, SumsThatOverflowAreRefused) {
  const Eigen::MatrixXd x = smooth_data(50);
  const Eigen::MatrixXd dx = Eigen::MatrixXd::Constant(50, 2, 1e305);
  CTRLKIT_EXPECT_INVALID((void)sindy::fit(sindy::polynomial_library(2), x, dx, sindy::Stlsq{}),
                         "too large in magnitude");
  sindy::SindyStream stream(sindy::polynomial_library(2), 2);
  stream.add(x, dx);
  CTRLKIT_EXPECT_INVALID((void)stream.fit(), "too large in magnitude");
  // One huge sample among ordinary ones (a fuzzed record): its square alone overflows.
  Eigen::MatrixXd spike = smooth_data(50);
  Eigen::MatrixXd dspike = spike;
  dspike(7, 0) = -5e304;
  CTRLKIT_EXPECT_INVALID((void)sindy::fit(sindy::polynomial_library(2), spike, dspike, sindy::Stlsq{}),
                         "too large in magnitude");
}

TEST(SindyBadInput, ConstantColumnDuplicatingTheBias) {
  Eigen::MatrixXd x = smooth_data(50);
  x.col(1).setConstant(3.0);
  CTRLKIT_EXPECT_INVALID((void)sindy::fit(sindy::polynomial_library(2), x, 2, 0.1),
                         "feature 'x1' is constant on the data and duplicates the constant feature '1'");
}

TEST(SindyBadInput, MismatchedTimeVector) {
  const Eigen::MatrixXd x = smooth_data(50);
  CTRLKIT_EXPECT_INVALID((void)sindy::finite_difference(x, Eigen::VectorXd::LinSpaced(49, 0.0, 1.0)),
                         "t: expected 50 time points (one per sample), got 49");
  Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(50, 0.0, 1.0);
  t(10) = t(9);
  CTRLKIT_EXPECT_INVALID((void)sindy::finite_difference(x, t), "t must be strictly increasing");
  CTRLKIT_EXPECT_INVALID(
      (void)sindy::fit(sindy::polynomial_library(2), x, Eigen::MatrixXd(smooth_data(49)), sindy::Stlsq{}),
      "derivatives: expected 50x2, got 49x2");
}

TEST(SindyBadInput, BadOptions) {
  const Eigen::MatrixXd x = smooth_data(50);
  CTRLKIT_EXPECT_INVALID(
      (void)sindy::fit(sindy::polynomial_library(2), x, 2, 0.1, sindy::Stlsq{.threshold = -1.0}),
      "threshold must be >= 0");
  CTRLKIT_EXPECT_INVALID((void)sindy::finite_difference(x, 0.1, 3), "order must be 2 or 4, got 3");
  CTRLKIT_EXPECT_INVALID((void)sindy::savitzky_golay_smooth(x, 10, 3), "window must be odd");
}

TEST(SindyBadInput, RankDeficientRegressorIsAStatus) {
  // Features x0 and 2 x0 (a custom one) are collinear: not an error, a status.
  const Eigen::MatrixXd x = smooth_data(50);
  const sindy::FeatureLibrary lib =
      sindy::identity_library(2) + sindy::custom_library(2, {{[](double v) { return 2.0 * v; }, {}, "2{}"}});
  const sindy::SindyFit f =
      sindy::fit(lib, x, sindy::finite_difference(x, 0.1), sindy::Stlsq{.threshold = 0.0, .alpha = 0.0});
  EXPECT_EQ(f.optimizer.status, ctrlkit::Status::rank_deficient);
  EXPECT_TRUE(f.model.coefficients().allFinite());
}

// Statistics built directly from Theta and y (none of a fit's checks).
sindy::NormalEquations statistics(const Eigen::MatrixXd& theta, const Eigen::MatrixXd& y) {
  sindy::NormalEquations ne(int(theta.cols()), int(y.cols()));
  ne.add(theta, y);
  return ne;
}

// Gap 1 of docs/errors.md: with `unbias = false` the returned coefficients are the thresholding loop's own
// solves, and an exactly collinear pair (x0 and 2 x0) makes those minimum-norm: that is reported now (it
// used to be `success`, since only the unbias refit could set `rank_deficient`).
TEST(SindyOptimizerStatus, StlsqReportsARankDeficientThresholdingSolve) {
  const Eigen::MatrixXd x = smooth_data(50);
  Eigen::MatrixXd theta(50, 3);
  theta << x.col(0), 2.0 * x.col(0), x.col(1);
  const Eigen::MatrixXd y = x.col(0) + 0.5 * x.col(1);
  const sindy::OptimizerResult r =
      sindy::Stlsq{.threshold = 0.0, .alpha = 0.0, .max_iter = 1, .unbias = false}(statistics(theta, y));
  EXPECT_EQ(r.status, ctrlkit::Status::rank_deficient);
  EXPECT_LE(r.rcond, 1e-10);
  // Minimum norm in the unit-diagonal scaling (v_j = w_j ||Theta_j||): v0 = v1, i.e. w0 = 2 w1, with
  // w0 + 2 w1 = 1 on exact data: w = (0.5, 0.25), and 0.5 for x1.
  EXPECT_NEAR(r.coefficients(0, 0), 0.5, 1e-8);
  EXPECT_NEAR(r.coefficients(1, 0), 0.25, 1e-8);
  EXPECT_NEAR(r.coefficients(2, 0), 0.5, 1e-8);
}

// Gap 1: statistics whose least-squares solution overflows (features of 1e-150, derivatives of 1e165:
// w ~ 1e315). Every optimizer used to return those Inf/NaN coefficients with `success`.
TEST(SindyOptimizerStatus, NonFiniteCoefficientsAreNotASuccess) {
  const Eigen::MatrixXd x = smooth_data(50);
  const Eigen::MatrixXd theta = 1e-150 * x;
  const Eigen::MatrixXd y = 1e165 * x.col(0);
  const sindy::NormalEquations ne = statistics(theta, y);
  ASSERT_TRUE(ne.gram().allFinite() && ne.moment().allFinite());
  const sindy::OptimizerResult a = sindy::Stlsq{.threshold = 0.0, .alpha = 0.0}(ne);
  const sindy::OptimizerResult b = sindy::Sr3{.threshold = 0.0}(ne);
  const sindy::OptimizerResult c = sindy::ConstrainedLstsq{.lhs = Eigen::MatrixXd(0, 2), .rhs = {}}(ne);
  for (const sindy::OptimizerResult* r : {&a, &b, &c}) {
    EXPECT_EQ(r->status, ctrlkit::Status::no_convergence);
    EXPECT_TRUE(r->coefficients.isZero(0.0)) << r->coefficients;
    EXPECT_FALSE(r->support.any());
    EXPECT_EQ(r->rcond, 0.0);
  }
}

// Gap 2: near-duplicate features x0 and x0 + 1e-7 x1 (scaled normal rcond ~ 1e-15, above the old k eps
// limit) with a target that is x0 plus a small disturbance: the normal equations used to come back as
// `success` with coefficients of order 1e4 fitted to the disturbance. Now the solve is rank deficient and
// the minimum-norm answer splits x0's coefficient between the twins; their sum equals the one-feature
// least-squares coefficient (1 up to the disturbance's projection, checked to 1e-3).
TEST(SindyOptimizerStatus, NearDuplicateFeaturesAreRankDeficient) {
  const Eigen::MatrixXd x = smooth_data(200);
  Eigen::MatrixXd theta(200, 2);
  theta << x.col(0), x.col(0) + 1e-7 * x.col(1);
  Eigen::MatrixXd y(200, 1);
  for (Eigen::Index i = 0; i < 200; ++i) y(i, 0) = x(i, 0) + 1e-4 * std::sin(2.7 * double(i));
  const double single = x.col(0).dot(y.col(0)) / x.col(0).squaredNorm();
  const sindy::NormalEquations ne = statistics(theta, y);
  for (bool unbias : {false, true}) {
    const sindy::OptimizerResult r = sindy::Stlsq{.threshold = 0.0, .alpha = 0.0, .unbias = unbias}(ne);
    EXPECT_EQ(r.status, ctrlkit::Status::rank_deficient);
    EXPECT_LT(r.coefficients.cwiseAbs().maxCoeff(), 1.0) << r.coefficients;
    EXPECT_NEAR(r.coefficients.sum(), single, 1e-3);
  }
}

// Gap 3: SR3's least-squares start on collinear features is a minimum-norm one (reported now; without
// `unbias` nothing else could report it); nu = +inf passed `nu > 0`; a Gram matrix that is not positive
// semi-definite (negative sample weights) breaks the Cholesky factorisation of G + I/nu, which used to
// be solved regardless.
TEST(SindyOptimizerStatus, Sr3ChecksItsStartNuAndFactorisation) {
  const Eigen::MatrixXd x = smooth_data(50);
  Eigen::MatrixXd theta(50, 3);
  theta << x.col(0), 2.0 * x.col(0), x.col(1);
  const Eigen::MatrixXd y = x.col(0) + 0.5 * x.col(1);
  const sindy::OptimizerResult r = sindy::Sr3{.threshold = 0.0, .unbias = false}(statistics(theta, y));
  EXPECT_EQ(r.status, ctrlkit::Status::rank_deficient);
  CTRLKIT_EXPECT_INVALID(
      (void)sindy::Sr3{.nu = std::numeric_limits<double>::infinity()}(statistics(theta, y)),
      "ctrlkit::identification::sindy::Sr3: nu: expected finite and > 0, got inf");
  sindy::NormalEquations negative(3, 1);
  negative.add_weighted(theta, y, Eigen::VectorXd::Constant(50, -1e6));
  const sindy::OptimizerResult f = sindy::Sr3{.threshold = 0.0, .nu = 1.0}(negative);
  EXPECT_EQ(f.status, ctrlkit::Status::no_convergence);
  EXPECT_EQ(f.iterations, 0);
  EXPECT_TRUE(f.coefficients.isZero(0.0));
}

// Gap 4: one thresholding pass that removes a coefficient has not reached the fixed point (it used to be
// `success`); non-finite constraints are refused.
TEST(SindyOptimizerStatus, ConstrainedLstsqReportsAnUnsettledSupport) {
  const Eigen::MatrixXd x = smooth_data(50);
  Eigen::MatrixXd theta(50, 2);
  theta << x.col(0), x.col(1);
  const Eigen::MatrixXd y = x.col(0) + 0.01 * x.col(1);
  const sindy::NormalEquations ne = statistics(theta, y);
  const sindy::ConstrainedLstsq one{.lhs = Eigen::MatrixXd(0, 2), .rhs = {}, .threshold = 0.1, .max_iter = 1};
  EXPECT_EQ(one(ne).status, ctrlkit::Status::no_convergence);
  sindy::ConstrainedLstsq two = one;
  two.max_iter = 2;  // the second pass re-solves on {x0} and removes nothing
  const sindy::OptimizerResult r = two(ne);
  EXPECT_EQ(r.status, ctrlkit::Status::success);
  EXPECT_NEAR(r.coefficients(0, 0), x.col(0).dot(y.col(0)) / x.col(0).squaredNorm(), 1e-12);
  Eigen::MatrixXd c = Eigen::MatrixXd::Ones(1, 2);
  c(0, 1) = std::numeric_limits<double>::quiet_NaN();
  const sindy::ConstrainedLstsq bad{.lhs = c, .rhs = Eigen::VectorXd::Zero(1)};
  CTRLKIT_EXPECT_INVALID((void)bad(ne),
                         "ctrlkit::identification::sindy::ConstrainedLstsq: constraint lhs: expected finite "
                         "entries, got nan at (0, 1)");
}

// Gap 6: E-SINDy members on a library with an exactly collinear pair (x0, 2 x0) are rank deficient; the
// ensemble used to have no status at all.
TEST(SindyOptimizerStatus, EnsembleReportsRankDeficientMembers) {
  const Eigen::MatrixXd x = smooth_data(100);
  const sindy::FeatureLibrary lib =
      sindy::identity_library(2) + sindy::custom_library(2, {{[](double v) { return 2.0 * v; }, {}, "2{}"}});
  const sindy::EnsembleFit e =
      sindy::fit_ensemble(lib, x, sindy::finite_difference(x, 0.1),
                          sindy::Stlsq{.threshold = 0.0, .alpha = 0.0}, {.models = 5, .seed = 7});
  ASSERT_EQ(e.member_status.size(), 5u);
  EXPECT_EQ(e.status, ctrlkit::Status::rank_deficient);
  for (ctrlkit::Status s : e.member_status) EXPECT_EQ(s, ctrlkit::Status::rank_deficient);
  EXPECT_TRUE(e.model.coefficients().allFinite());
}

}  // namespace
