// SPDX-License-Identifier: BSD-3-Clause
// The receding-horizon loop: a static-gain controller against the closed-form trajectory, the mpc_s
// reference loop (its states x0seq, generated with the exact MPC and the stored noise w), and
// LinearMpc on a continuous double integrator (CVODE, ZOH) against the same loop on the exact ZOH
// discretisation.

#include <cmath>
#include <filesystem>
#include <limits>
#include <string_view>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/control/linear_mpc.hpp>
#include <ctrlkit/core/types.hpp>
#include <ctrlkit/simulation/receding_horizon.hpp>
#include <optimization/qp_problems.hpp>
#include <support/test_support.hpp>

namespace {

namespace ctl = ctrlkit::control;
namespace sim = ctrlkit::simulation;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// u = −K m, with the fields the loop records.
struct StaticGain {
  MatrixXd K;
  struct Result {
    VectorXd u;
    double solve_time = 0.0;
    int iterations = 0;
    int active_constraints = 0;
  } res;
  const Result& step(const VectorXd& m, const VectorXd& r) {
    res.u = -K * m + r;
    res.iterations = 1;
    return res;
  }
};

static_assert(sim::RecedingHorizonController<StaticGain>);
static_assert(sim::RecedingHorizonController<ctl::LinearMpc>);
static_assert(!sim::RecedingHorizonController<int>);

struct DoubleIntegrator {
  static constexpr int state_dim = 2, input_dim = 1;
  template <class S>
  ctrlkit::Vector<S, 2> drift(const ctrlkit::Vector<S, 2>& x) const {
    return ctrlkit::Vector<S, 2>(x(1), S(0.0));
  }
  template <class S>
  ctrlkit::Matrix<S, 2, 1> input_matrix(const ctrlkit::Vector<S, 2>& /*x*/) const {
    return ctrlkit::Matrix<S, 2, 1>(S(0.0), S(1.0));
  }
};

// The discrete loop with u = −K x (+ r) is x_{k+1} = (A − B K) x_k (+ B r): exact to rounding.
TEST(RecedingHorizon, DiscreteLoopFollowsClosedForm) {
  const MatrixXd A = (MatrixXd(2, 2) << 1.0, 0.1, 0.0, 1.0).finished(),
                 B = (MatrixXd(2, 1) << 0.005, 0.1).finished();
  StaticGain c{(MatrixXd(1, 2) << 3.0, 2.5).finished(), {}};
  const sim::DiscretePlant plant{A, B, MatrixXd::Identity(2, 2), MatrixXd::Zero(2, 1)};
  const VectorXd x0 = (VectorXd(2) << 1.0, -0.5).finished();
  const auto steps = sim::run_receding_horizon(c, plant, x0, 40, VectorXd::Zero(1));
  ASSERT_EQ(steps.size(), 40u);
  VectorXd x = x0;
  double worst = 0.0;
  for (const sim::RecedingHorizonStep& s : steps) {
    worst = std::max(worst, (s.x - x).lpNorm<Eigen::Infinity>());
    x = (A - B * c.K) * x;
  }
  EXPECT_LT(worst, 1e-14);
  EXPECT_EQ(sim::summarize(steps).total_iterations, 40.0);
  EXPECT_TRUE(steps[3].status.empty());
}

// Measured::output gives the controller y_k = C x_k + D u_{k−1}; a reference callable r(k) is used.
TEST(RecedingHorizon, OutputMeasurementAndReferenceCallable) {
  const MatrixXd A = 0.5 * MatrixXd::Identity(2, 2), B = MatrixXd::Ones(2, 1);
  const MatrixXd C = (MatrixXd(1, 2) << 1.0, 2.0).finished(), D = MatrixXd::Constant(1, 1, 0.5);
  StaticGain c{MatrixXd::Constant(1, 1, 0.2), {}};
  const auto steps = sim::run_receding_horizon(
      c, sim::DiscretePlant{A, B, C, D}, VectorXd::Ones(2), 10,
      [](double k) { return VectorXd::Constant(1, 0.1 * k); }, sim::Measured::output);
  for (std::size_t k = 1; k < steps.size(); ++k) {
    const VectorXd y = C * steps[k].x + D * steps[k - 1].u;
    EXPECT_LT((steps[k].measurement - y).norm(), 1e-15);
    EXPECT_DOUBLE_EQ(steps[k].reference(0), 0.1 * static_cast<double>(k));
  }
}

// The mpc_s reference loop: x0seq was simulated with x_{k+1} = A x_k + B u0*(x_k) + w_k and the exact
// MPC; LinearMpc in the loop with the same w reproduces every state (to 1e-9: the 1e-12 plan errors
// are propagated by A, spectral radius 1, over 100 steps) and records the constrained steps.
TEST(RecedingHorizon, ReproducesTheMpcSReferenceLoop) {
  const std::filesystem::path dir =
      std::filesystem::path(CTRLKIT_DATA_DIR) / ".." / "reference" / "qp" / "mpc_s";
  if (!std::filesystem::exists(dir / "w.txt")) GTEST_SKIP() << "no " << dir;
  const ctrlkit::test_qp::MpcData d = ctrlkit::test_qp::load_mpc(dir);
  const MatrixXd w = ctrlkit::test_qp::read_matrix(dir / "w.txt");
  const Eigen::Index nx = d.A.rows(), nu = d.B.cols();
  ctl::MpcWeights wt;
  wt.Q = d.Q;
  wt.R = d.R;
  wt.P = d.P;
  ctl::MpcConstraints c;
  c.u_min = d.umin;
  c.u_max = d.umax;
  c.x_min = d.xmin;
  c.x_max = d.xmax;
  ctl::MpcSettings s;
  s.horizon = d.N;
  ctl::LinearMpc mpc(d.A, d.B, MatrixXd::Identity(nx, nx), MatrixXd::Zero(nx, nu), wt, c, s);
  const auto steps = sim::run_receding_horizon(
      mpc, sim::DiscretePlant{d.A, d.B, MatrixXd::Identity(nx, nx), MatrixXd::Zero(nx, nu)},
      VectorXd(d.x0seq.row(0).transpose()), static_cast<int>(d.x0seq.rows()), VectorXd::Zero(nx),
      sim::Measured::state,
      [&](double k) { return VectorXd(w.row(static_cast<Eigen::Index>(k)).transpose()); });
  double worst = 0.0;
  int constrained = 0, expected_constrained = 0;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    worst = std::max(
        worst,
        (steps[k].x - d.x0seq.row(static_cast<Eigen::Index>(k)).transpose()).lpNorm<Eigen::Infinity>());
    constrained += steps[k].active_constraints > 0;
    expected_constrained += d.nactref(static_cast<Eigen::Index>(k)) > 0;
    EXPECT_EQ(steps[k].status, std::string_view("solved"));
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_EQ(constrained, expected_constrained);
  EXPECT_EQ(sim::summarize(steps).constrained_steps, expected_constrained);
}

// LinearMpc (ZOH model, |u| ≤ 1, position ≤ 1.05 soft) on the continuous double integrator in CVODE
// against the same controller on the exact ZOH model: the samples agree to the integrator's accuracy
// (rtol 1e-10: 1e-7), the input box holds at every step, and constraints are active in the transient.
TEST(RecedingHorizon, ContinuousPlantMatchesDiscreteLoop) {
  const double h = 0.1;
  const MatrixXd Ac = (MatrixXd(2, 2) << 0, 1, 0, 0).finished(), Bc = (MatrixXd(2, 1) << 0, 1).finished();
  const MatrixXd C = (MatrixXd(1, 2) << 1, 0).finished(), D = MatrixXd::Zero(1, 1);
  ctl::MpcWeights w;
  w.Q = MatrixXd::Identity(1, 1);
  w.R = 0.05 * MatrixXd::Identity(1, 1);
  ctl::MpcConstraints c;
  c.u_min = VectorXd::Constant(1, -1.0);
  c.u_max = VectorXd::Constant(1, 1.0);
  c.y_max = VectorXd::Constant(1, 1.05);
  c.soft_output = true;
  ctl::MpcSettings s;
  s.horizon = 20;
  ctl::LinearMpc a = ctl::LinearMpc::from_continuous(Ac, Bc, C, D, h, w, c, s), b = a;
  const VectorXd r = VectorXd::Constant(1, 1.0);
  sim::Options o;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  const auto run = sim::run_receding_horizon(DoubleIntegrator{}, a, ctrlkit::Vector<double, 2>(0.0, 0.0), 0.0,
                                             4.0, h, r, sim::StateMeasurement{}, o);
  ASSERT_TRUE(run.trajectory.ok());
  ASSERT_EQ(run.steps.size(), 40u);
  const auto disc =
      sim::run_receding_horizon(b, sim::DiscretePlant{b.A(), b.B(), C, D}, VectorXd::Zero(2), 40, r);
  double worst = 0.0, umax = 0.0;
  for (std::size_t k = 0; k < disc.size(); ++k) {
    worst = std::max(worst, (run.steps[k].x - disc[k].x).lpNorm<Eigen::Infinity>());
    umax = std::max(umax, run.steps[k].u.lpNorm<Eigen::Infinity>());
  }
  EXPECT_LT(worst, 1e-7);
  EXPECT_LE(umax, 1.0 + 1e-9);
  const sim::RecedingHorizonSummary sum = sim::summarize(run.steps);
  EXPECT_GT(sum.constrained_steps, 0);
  EXPECT_GT(sum.max_solve_time, 0.0);
  EXPECT_LT(std::abs(run.trajectory.x.back()(0) - 1.0), 1e-2);  // settled at r within 4 s
}

TEST(RecedingHorizon, BadInputThrows) {
  StaticGain c{MatrixXd::Ones(1, 2), {}};
  const sim::DiscretePlant plant{MatrixXd::Identity(2, 2), MatrixXd::Ones(2, 1), MatrixXd::Ones(1, 2),
                                 MatrixXd::Zero(1, 1)};
  EXPECT_THROW((void)sim::run_receding_horizon(c, plant, VectorXd::Ones(3), 5, VectorXd::Zero(1)),
               ctrlkit::invalid_argument);
  EXPECT_THROW((void)sim::run_receding_horizon(c, plant, VectorXd::Ones(2), 0, VectorXd::Zero(1)),
               ctrlkit::invalid_argument);
  StaticGain wrong{MatrixXd::Ones(2, 2), {}};  // returns u of size 2 for a 1-input plant
  EXPECT_THROW((void)sim::run_receding_horizon(wrong, plant, VectorXd::Ones(2), 5, VectorXd::Zero(2)),
               ctrlkit::invalid_argument);
}

// Gap 18 of docs/errors.md: the span and h are checked before the step records are reserved. A negative
// span used to convert a negative double to size_t and a NaN end time likewise (undefined behaviour, in
// practice std::length_error); now both are the documented error under the called function's name, and
// a valid span still runs (10 steps of h = 0.1).
TEST(RecedingHorizon, BadSpanOrSampleTimeIsRefusedBeforeAnyWork) {
  StaticGain c{MatrixXd::Ones(1, 2), {}};
  const ctrlkit::Vector<double, 2> x0(1.0, 0.0);
  const VectorXd r = VectorXd::Zero(1);
  CTRLKIT_EXPECT_INVALID(
      (void)sim::run_receding_horizon(DoubleIntegrator{}, c, x0, 1.0, -1.0, 0.1, r, sim::StateMeasurement{}),
      "ctrlkit::simulation::run_receding_horizon: need finite t0 < tf, got t0 = 1, tf = -1");
  CTRLKIT_EXPECT_INVALID((void)sim::run_receding_horizon(DoubleIntegrator{}, c, x0, 0.0,
                                                         std::numeric_limits<double>::quiet_NaN(), 0.1, r,
                                                         sim::StateMeasurement{}),
                         "ctrlkit::simulation::run_receding_horizon: need finite t0 < tf");
  CTRLKIT_EXPECT_INVALID(
      (void)sim::run_receding_horizon(DoubleIntegrator{}, c, x0, 0.0, 1.0, -0.1, r, sim::StateMeasurement{}),
      "ctrlkit::simulation::run_receding_horizon: sample_time must be positive and finite, got -0.1");
  const auto run =
      sim::run_receding_horizon(DoubleIntegrator{}, c, x0, 0.0, 1.0, 0.1, r, sim::StateMeasurement{});
  EXPECT_TRUE(run.trajectory.ok());
  EXPECT_EQ(run.steps.size(), 10u);
}

}  // namespace
