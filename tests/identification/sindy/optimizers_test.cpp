// SPDX-License-Identifier: BSD-3-Clause
// SR3, constrained least squares, E-SINDy and weak SINDy on Lorenz, and the noisy-data cases of issue 6.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/identification/sindy.hpp>
#include <ctrlkit/models/lorenz.hpp>

#include "identification/sindy/noisy_lorenz.hpp"
#include "identification/sindy/sindy_test_data.hpp"
#include "support/test_support.hpp"

namespace {

namespace sindy = ctrlkit::identification::sindy;
namespace data = ctrlkit::testing::sindy;
constexpr double dt = 0.002;

const Eigen::MatrixXd& truth() {
  static const Eigen::MatrixXd xi = ctrlkit::models::Lorenz{}.polynomial_coefficients();
  return xi;
}

bool same_support(const Eigen::MatrixXd& xi) {
  return ((xi.array() != 0.0) == (truth().array() != 0.0)).all();
}

Eigen::MatrixXd clean_states() {
  return data::read_csv(data::data_path("lorenz_N10000.csv")).middleCols(1, 3);
}

TEST(Sr3, L0AndL1FindTheLorenzSupport) {
  const Eigen::MatrixXd x = clean_states();
  const Eigen::MatrixXd dx = sindy::finite_difference(x, dt);
  const sindy::FeatureLibrary lib = sindy::polynomial_library(3);
  for (auto penalty : {sindy::Sr3::Penalty::l0, sindy::Sr3::Penalty::l1}) {
    const sindy::SindyFit f =
        sindy::fit(lib, x, dx, sindy::Sr3{.threshold = 0.5, .nu = 1.0, .penalty = penalty, .max_iter = 200});
    EXPECT_TRUE(same_support(f.model.coefficients())) << f.model.coefficients();
    // After the unbiasing refit, SR3 equals STLSQ's least squares on the same support.
    const sindy::SindyFit s = sindy::fit(lib, x, dx);
    EXPECT_TRUE(ctrlkit::testing::near_rel(f.model.coefficients(), s.model.coefficients(), 1e-10));
  }
}

TEST(ConstrainedLstsq, EnforcesAKnownConstraintExactly) {
  // Constraint: coefficient of y in x' equals minus that of x in x' (x' = sigma (y - x)),
  // plus the bias of every equation is zero. Indices t p + j, p = 10.
  const Eigen::MatrixXd x = clean_states();
  const Eigen::MatrixXd dx = sindy::finite_difference(x, dt);
  const int p = 10;
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(4, 3 * p);
  c(0, 0 * p + 1) = 1.0;
  c(0, 0 * p + 2) = 1.0;
  for (int t = 0; t < 3; ++t) c(1 + t, t * p + 0) = 1.0;
  const sindy::ConstrainedLstsq opt{.lhs = c, .rhs = Eigen::VectorXd::Zero(4), .threshold = 0.1};
  const sindy::SindyFit f = sindy::fit(sindy::polynomial_library(3), x, dx, opt);
  const Eigen::MatrixXd& xi = f.model.coefficients();
  EXPECT_EQ(f.optimizer.status, ctrlkit::Status::success);
  // Exactly, to rounding of the KKT solve (|xi| ~ 30).
  EXPECT_NEAR(xi(1, 0) + xi(2, 0), 0.0, 1e-12);
  for (int t = 0; t < 3; ++t) EXPECT_NEAR(xi(0, t), 0.0, 1e-12);
  // Constrained coefficients are never thresholded (the biases stay as rounding-level values);
  // the rest of the support is Lorenz's.
  Eigen::MatrixXd cleaned = xi;
  cleaned.row(0).setZero();
  EXPECT_TRUE(same_support(cleaned)) << xi;
  EXPECT_NEAR(xi(2, 0), 10.0, 0.02);
}

TEST(Ensemble, BaggedStlsqFindsTheSupportWithFullInclusion) {
  const Eigen::MatrixXd x = clean_states();
  const Eigen::MatrixXd dx = sindy::finite_difference(x, dt);
  const sindy::EnsembleFit e =
      sindy::fit_ensemble(sindy::polynomial_library(3), x, dx, sindy::Stlsq{}, {.models = 20, .seed = 42});
  EXPECT_EQ(e.coefficients.size(), 20u);
  EXPECT_TRUE(same_support(e.model.coefficients()));
  EXPECT_TRUE(((e.inclusion.array() == 1.0) == (truth().array() != 0.0)).all()) << e.inclusion;
  EXPECT_LT(data::relative_error(e.model.coefficients(), truth()), 3e-3);
}

TEST(Ensemble, LibraryBaggingStillFindsTheSupportByInclusion) {
  const Eigen::MatrixXd x = clean_states();
  const Eigen::MatrixXd dx = sindy::finite_difference(x, dt);
  const sindy::EnsembleFit e =
      sindy::fit_ensemble(sindy::polynomial_library(3), x, dx, sindy::Stlsq{},
                          {.models = 30,
                           .library_bagging = true,
                           .aggregation = sindy::EnsembleOptions::Aggregation::median,
                           .inclusion_threshold = 0.5,
                           .seed = 3});
  EXPECT_TRUE(same_support(e.model.coefficients())) << e.model.coefficients();
}

TEST(NoisyLorenz, SmoothedDifferencesFindTheSupportAtOnePercentNoise) {
  // The method of `lorenz_sindy --noise 0.01`: noise of 1 % of each state's standard deviation,
  // PySINDy's SmoothedFiniteDifference pipeline (window 11, cubic, smoothed regressors) and PySINDy's
  // default STLSQ (threshold 0.1, alpha 0.05). Ten seeds, so a lucky draw cannot pass it.
  const sindy::FeatureLibrary lib = sindy::polynomial_library(3);
  double worst = 0.0;
  for (std::uint64_t seed = 11; seed <= 20; ++seed) {
    const Eigen::MatrixXd x = data::noisy_lorenz(10000, 0.01, seed);
    const sindy::SindyFit f = sindy::fit_smoothed(lib, x, 3, dt, sindy::Stlsq{});
    EXPECT_TRUE(same_support(f.model.coefficients())) << "seed " << seed << "\n" << f.model.coefficients();
    worst = std::max(worst, data::relative_error(f.model.coefficients(), truth()));
  }
  std::cout << "[ info ] 1% noise, smoothed FD + STLSQ(0.1), 10 seeds: max rel. coefficient error " << worst
            << "\n";
  EXPECT_LT(worst, 0.05);
}

TEST(NoisyLorenz, FitSmoothedIsSmoothingThenDifferencesOnTheSmoothedStates) {
  const Eigen::MatrixXd x = data::noisy_lorenz(10000, 0.01, 11);
  const Eigen::MatrixXd xs = sindy::savitzky_golay_smooth(x, 21, 3);
  const sindy::FeatureLibrary lib = sindy::polynomial_library(3);
  const sindy::SindyFit a = sindy::fit_smoothed(lib, x, 3, dt, sindy::Stlsq{}, {.window = 21});
  const sindy::SindyFit b = sindy::fit(lib, xs, sindy::finite_difference(xs, dt), sindy::Stlsq{});
  EXPECT_EQ(a.model.coefficients(), b.model.coefficients());
  EXPECT_THROW((void)sindy::fit_smoothed(lib, x, 4, dt), ctrlkit::invalid_argument);
  EXPECT_THROW((void)sindy::fit_smoothed(lib, x, 3, dt, sindy::Stlsq{}, {.window = 10}),
               ctrlkit::invalid_argument);
}

TEST(NoisyLorenz, WeakSindyFindsTheSupportAtTenPercentNoise) {
  // K = 500 subdomains of 401 samples (0.8 time units), phi = (1 - s^2)^4, threshold 0.5: with
  // these settings the support was correct for all ten noise seeds 20..29 tried; the hardest term
  // is y' ~ -1.000 y, attenuated by the noise in the regressors (errors in variables).
  const Eigen::MatrixXd x = data::noisy_lorenz(10000, 0.10, 20);
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(x.rows(), 0.0, dt * double(x.rows() - 1));
  const sindy::SindyFit f =
      sindy::fit_weak(sindy::polynomial_library(3), x, t, 3, sindy::Stlsq{.threshold = 0.5},
                      {.subdomains = 500, .half_width = 200});
  EXPECT_TRUE(same_support(f.model.coefficients())) << f.model.coefficients();
  const double err = data::relative_error(f.model.coefficients(), truth());
  std::cout << "[ info ] 10% noise, weak SINDy K=500 H=200: max rel. coefficient error " << err << "\n";
  EXPECT_LT(err, 0.1);
}

TEST(WeakSindy, CleanDataIsMoreAccurateThanFiniteDifferences) {
  const Eigen::MatrixXd x = clean_states();
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(x.rows(), 0.0, dt * double(x.rows() - 1));
  const sindy::SindyFit f = sindy::fit_weak(sindy::polynomial_library(3), x, t, 3);
  EXPECT_TRUE(same_support(f.model.coefficients()));
  // The integrals are trapezoidal on a smooth test function: far below FD's 1.5e-3.
  EXPECT_LT(data::relative_error(f.model.coefficients(), truth()), 1e-4);
}

}  // namespace
