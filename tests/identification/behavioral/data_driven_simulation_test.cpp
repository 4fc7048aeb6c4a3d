// SPDX-License-Identifier: BSD-3-Clause
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include <ctrlkit/identification/behavioral.hpp>
#include <ctrlkit/identification/subspace.hpp>
#include <ctrlkit/lti/state_space.hpp>
#include <data/subspace/sys4.hpp>
#include <support/test_support.hpp>

namespace {

namespace id = ctrlkit::identification::behavioral;
namespace lti = ctrlkit::lti;

Eigen::MatrixXd white(Eigen::Index n, Eigen::Index m, std::uint64_t seed) {
  auto gen = ctrlkit::testing::rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::MatrixXd u(n, m);
  for (Eigen::Index k = 0; k < n; ++k)
    for (Eigen::Index c = 0; c < m; ++c) u(k, c) = nd(gen);
  return u;
}

// A trajectory of sys4 from a nonzero initial state: the past T_ini samples and the future τ samples.
struct Experiment {
  Eigen::MatrixXd u_ini, y_ini, u, y;
};
Experiment experiment(Eigen::Index tini, Eigen::Index tau) {
  const auto sys = ctrlkit::testing::sys4();
  const Eigen::MatrixXd u = white(tini + tau, 2, 99);
  Eigen::VectorXd x0(4);
  x0 << 0.3, -1.0, 0.5, 2.0;
  const Eigen::MatrixXd y = lti::simulate(sys, u, x0);
  return {u.topRows(tini), y.topRows(tini), u.bottomRows(tau), y.bottomRows(tau)};
}

// Fundamental lemma on exact data: the prediction equals the true future output. Tolerance 1e-12 relative
// to max |y| (~5): the minimum-norm solve of a 68 x 377 system whose nonzero singular values span ~1e3.
TEST(SimulateDataDriven, ReproducesExactTrajectory) {
  const auto sys = ctrlkit::testing::sys4();
  const Eigen::MatrixXd ud = white(400, 2, 1);
  const Eigen::MatrixXd yd = lti::simulate(sys, ud);
  const auto e = experiment(4, 20);
  const auto r = id::simulate_data_driven(ud, yd, e.u_ini, e.y_ini, e.u);
  EXPECT_EQ(r.status, ctrlkit::Status::success);
  EXPECT_TRUE(r.persistently_exciting);
  EXPECT_FALSE(r.tini_below_lag);
  EXPECT_EQ(r.estimated_order, 4);
  EXPECT_EQ(r.estimated_lag, 2);  // observability index of sys4 (p = 2, n = 4)
  EXPECT_TRUE(ctrlkit::testing::near_rel(r.y, e.y, 1e-12));
  EXPECT_LT(r.residual, 1e-10);
}

// T_ini below the lag: y_ini does not fix the state, the output is not unique, and the result says so.
TEST(SimulateDataDriven, FlagsInitialTrajectoryShorterThanLag) {
  const auto sys = ctrlkit::testing::sys4();
  const Eigen::MatrixXd ud = white(400, 2, 1);
  const Eigen::MatrixXd yd = lti::simulate(sys, ud);
  const auto e = experiment(1, 10);
  const auto r = id::simulate_data_driven(ud, yd, e.u_ini, e.y_ini, e.u);
  EXPECT_TRUE(r.tini_below_lag);
  EXPECT_EQ(r.status, ctrlkit::Status::rank_deficient);
}

// Too little data for the lemma: 60 samples cannot be persistently exciting of order L + n = 28 with m = 2
// (needs at least 28 * 2 + 27 = 83 samples).
TEST(SimulateDataDriven, FlagsInsufficientExcitation) {
  const auto sys = ctrlkit::testing::sys4();
  const Eigen::MatrixXd ud = white(60, 2, 1);
  const Eigen::MatrixXd yd = lti::simulate(sys, ud);
  const auto e = experiment(4, 20);
  id::DataDrivenOptions o;
  o.order = 4;
  const auto r = id::simulate_data_driven(ud, yd, e.u_ini, e.y_ini, e.u, o);
  EXPECT_FALSE(r.persistently_exciting);
  EXPECT_EQ(r.status, ctrlkit::Status::rank_deficient);
}

// Noisy data (5 % output noise, 200 samples): the regularised variants predict the clean output better than
// the exact-constraint minimum-norm solution, which fits the noise. Measured fits: 90.40 % plain, 90.50 %
// ridge (λ = 0.1); the low-rank variant (rank L m + n) reaches 88.3 % here, so it is only required to stay
// a usable predictor (> 85 %).
TEST(SimulateDataDriven, RegularisationHelpsOnNoisyData) {
  const auto sys = ctrlkit::testing::sys4();
  const Eigen::MatrixXd ud = white(200, 2, 1);
  Eigen::MatrixXd yd = lti::simulate(sys, ud);
  const Eigen::MatrixXd noise = white(200, 2, 2);
  for (int c = 0; c < 2; ++c) {
    const double sd = std::sqrt((yd.col(c).array() - yd.col(c).mean()).square().mean());
    yd.col(c) += 0.05 * sd * noise.col(c);
  }
  const auto e = experiment(10, 30);
  const auto plain = id::simulate_data_driven(ud, yd, e.u_ini, e.y_ini, e.u);
  EXPECT_EQ(plain.estimated_order, -1);  // noisy Hankel has full rank: order not determinable from ranks
  id::DataDrivenOptions o;
  o.regularization = 0.1;
  const auto ridge = id::simulate_data_driven(ud, yd, e.u_ini, e.y_ini, e.u, o);
  o.regularization = 0.0;
  o.order = 4;
  o.low_rank = true;
  const auto lowrank = id::simulate_data_driven(ud, yd, e.u_ini, e.y_ini, e.u, o);
  const double fit_plain = lti::fit_percent(e.y, plain.y).minCoeff();
  const double fit_ridge = lti::fit_percent(e.y, ridge.y).minCoeff();
  const double fit_low = lti::fit_percent(e.y, lowrank.y).minCoeff();
  EXPECT_GT(fit_ridge, fit_plain);
  EXPECT_GT(fit_low, 85.0);
}

TEST(SimulateDataDriven, BadInputGivesClearErrors) {
  const Eigen::MatrixXd ud = white(100, 2, 1), yd = white(100, 2, 2);
  const auto e = experiment(4, 20);
  EXPECT_THROW((void)id::simulate_data_driven(ud, yd.topRows(99), e.u_ini, e.y_ini, e.u),
               ctrlkit::invalid_argument);
  try {
    (void)id::simulate_data_driven(ud, yd, e.u_ini, e.y_ini.leftCols(1), e.u);
    ADD_FAILURE() << "no exception";
  } catch (const ctrlkit::invalid_argument& ex) {
    EXPECT_NE(std::string(ex.what()).find("y_ini: expected 4x2, got 4x1"), std::string::npos) << ex.what();
  }
  id::DataDrivenOptions o;
  o.regularization = -1.0;
  EXPECT_THROW((void)id::simulate_data_driven(ud, yd, e.u_ini, e.y_ini, e.u, o), ctrlkit::invalid_argument);
}

// Gap 12 of docs/errors.md: λ = +inf passed `>= 0` (and gave g = 0, y = 0 with `success`), and
// `rank_tolerance` was not checked at all (a negative or NaN one made every rank decision meaningless).
TEST(SimulateDataDriven, RegularizationAndRankToleranceAreChecked) {
  const Eigen::MatrixXd ud = white(100, 2, 1), yd = white(100, 2, 2);
  const auto run = experiment(4, 20);
  id::DataDrivenOptions o;
  o.regularization = std::numeric_limits<double>::infinity();
  CTRLKIT_EXPECT_INVALID(
      (void)id::simulate_data_driven(ud, yd, run.u_ini, run.y_ini, run.u, o),
      "ctrlkit::identification::behavioral::simulate_data_driven: regularization: expected finite and >= 0, "
      "got inf");
  for (double tol : {-1e-10, 0.0, 1.0, std::numeric_limits<double>::quiet_NaN()}) {
    id::DataDrivenOptions t;
    t.rank_tolerance = tol;
    CTRLKIT_EXPECT_INVALID(
        (void)id::simulate_data_driven(ud, yd, run.u_ini, run.y_ini, run.u, t),
        "ctrlkit::identification::behavioral::simulate_data_driven: rank_tolerance: expected in (0, 1), got ");
  }
}

// White noise of length N is persistently exciting of every order L with N - L + 1 >= L m; a constant input
// only of order 1; a single sinusoid (two-dimensional span) of order 2 exactly.
TEST(PersistencyOfExcitation, OrdersOfKnownSignals) {
  const Eigen::MatrixXd w = white(200, 1, 4);
  EXPECT_EQ(id::excitation_order(w, 50), 50);
  EXPECT_EQ(id::excitation_order(Eigen::MatrixXd::Ones(100, 1), 10), 1);
  Eigen::MatrixXd sine(100, 1);
  for (int k = 0; k < 100; ++k) sine(k, 0) = std::sin(0.3 * k);
  EXPECT_EQ(id::excitation_order(sine, 10), 2);
  EXPECT_TRUE(id::is_persistently_exciting(white(100, 2, 5), 10));
  EXPECT_FALSE(id::is_persistently_exciting(white(30, 2, 5), 11));  // 20 columns < 22 rows
}

TEST(TrajectoryHankel, InterleavesInputsAndOutputs) {
  Eigen::MatrixXd u(4, 1), y(4, 1);
  u << 1, 2, 3, 4;
  y << 10, 20, 30, 40;
  Eigen::MatrixXd expected(4, 3);
  expected << 1, 2, 3, 10, 20, 30, 2, 3, 4, 20, 30, 40;
  EXPECT_TRUE(ctrlkit::testing::near(id::trajectory_hankel(u, y, 2), expected, 0.0));
}

// Signals with no column are refused by name (found by tests/fuzz/hankel_fuzz.cpp: Eigen indexed a null
// pointer inside block_hankel).
TEST(TrajectoryHankel, NoSignalIsAnError) {
  const Eigen::MatrixXd none(30, 0);
  CTRLKIT_EXPECT_INVALID((void)id::trajectory_hankel(none, none, 3),
                         "ctrlkit::identification::behavioral::trajectory_hankel: u, y: expected at least one signal");
  CTRLKIT_EXPECT_INVALID((void)id::is_persistently_exciting(none, 3),
                         "ctrlkit::identification::behavioral::is_persistently_exciting: u: expected at least one input");
}

}  // namespace
