// SPDX-License-Identifier: BSD-3-Clause
// The continuous closed loop x' = f(x) + g(x) u(t, x) + q(x) w(t) against matrix exponentials of
// linear plants, and the continuous PID integrated with its plant.

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include <autodiff/lie_test_models.hpp>
#include <ctrlkit/control.hpp>
#include <ctrlkit/models/concepts.hpp>
#include <ctrlkit/simulation.hpp>
#include <simulation/tight_options.hpp>
#include <support/test_support.hpp>

namespace {

using ctrlkit::Matrix;
using ctrlkit::Vector;
namespace sim = ctrlkit::simulation;

/// x' = A x + B u + E w: a damped oscillator with one input and one disturbance.
struct LinearPlant {
  static constexpr int state_dim = 2, input_dim = 1, disturbance_dim = 1;
  Eigen::Matrix2d A = (Eigen::Matrix2d() << 0.0, 1.0, -2.0, -0.3).finished();
  Eigen::Vector2d B{0.0, 1.0};
  Eigen::Vector2d E{0.5, 1.0};
  template <class S>
  Vector<S, 2> drift(const Vector<S, 2>& x) const {
    return A.cast<S>() * x;
  }
  template <class S>
  Matrix<S, 2, 1> input_matrix(const Vector<S, 2>& /*x*/) const {
    return B.cast<S>();
  }
  template <class S>
  Matrix<S, 2, 1> disturbance_matrix(const Vector<S, 2>& /*x*/) const {
    return E.cast<S>();
  }
};
static_assert(ctrlkit::ControlAffineModel<LinearPlant>);
static_assert(ctrlkit::DisturbedModel<LinearPlant>);

/// u = -K x, a template on the scalar (AD passes through it).
struct StateFeedback {
  Eigen::RowVector2d K{3.0, 2.0};
  template <class S>
  Vector<S, 1> operator()(double /*t*/, const Vector<S, 2>& x) const {
    return Vector<S, 1>(-(K.cast<S>() * x)(0));
  }
};

/// e'' = u.
struct DoubleIntegrator {
  static constexpr int state_dim = 2, input_dim = 1;
  template <class S>
  Vector<S, 2> drift(const Vector<S, 2>& x) const {
    return Vector<S, 2>(x(1), S(0.0));
  }
  template <class S>
  Matrix<S, 2, 1> input_matrix(const Vector<S, 2>& /*x*/) const {
    return Matrix<S, 2, 1>(S(0.0), S(1.0));
  }
};

/// x' = -a x + b u.
struct FirstOrder {
  static constexpr int state_dim = 1, input_dim = 1;
  double a = 1.0, b = 2.0;
  template <class S>
  Vector<S, 1> drift(const Vector<S, 1>& x) const {
    return Vector<S, 1>(-a * x(0));
  }
  template <class S>
  Matrix<S, 1, 1> input_matrix(const Vector<S, 1>& /*x*/) const {
    return Matrix<S, 1, 1>(S(b));
  }
};

/// x' = u.
struct Integrator {
  static constexpr int state_dim = 1, input_dim = 1;
  template <class S>
  Vector<S, 1> drift(const Vector<S, 1>& /*x*/) const {
    return Vector<S, 1>(S(0.0));
  }
  template <class S>
  Matrix<S, 1, 1> input_matrix(const Vector<S, 1>& /*x*/) const {
    return Matrix<S, 1, 1>(S(1.0));
  }
};

using ctrlkit::testing::tight;

// Global error at rtol 1e-10 on these O(1), well-damped loops over 5 s: observed ~1e-10; 1e-8 is
// the ~100 rtol envelope used throughout the simulation tests.
constexpr double sim_tol = 1e-8;

TEST(SimulateClosedLoop, LinearStateFeedbackMatchesMatrixExponential) {
  const LinearPlant plant;
  const StateFeedback u;
  const Eigen::Vector2d x0(1.0, -0.5);
  const auto grid = sim::time_grid(0.0, 5.0, 26);
  const auto r = sim::simulate_closed_loop(plant, u, x0, grid, tight());
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.jacobian_by_ad);
  const Eigen::Matrix2d Acl = plant.A - plant.B * u.K;
  ASSERT_EQ(r.u.size(), grid.size());
  for (std::size_t k = 0; k < grid.size(); ++k) {
    const Eigen::Vector2d exact = (Acl * grid[k]).exp() * x0;
    EXPECT_TRUE(ctrlkit::testing::near(r.x[k], exact, sim_tol)) << "t = " << grid[k];
    EXPECT_NEAR(r.u[k](0), -u.K.dot(r.x[k]),
                ctrlkit::testing::tol::exact);  // u recorded at the output states
  }
}

TEST(SimulateClosedLoop, AdJacobianPassesThroughModelAndController) {
  const LinearPlant plant;
  const StateFeedback u;
  const sim::NoDisturbance w;
  const sim::detail::StaticLoopRhs<LinearPlant, StateFeedback, sim::NoDisturbance> rhs{plant, u, w};
  static_assert(sim::ad_differentiable<decltype(rhs), 2>);
  const Eigen::Matrix2d J = sim::rhs_jacobian<2>(rhs, 0.0, Eigen::Vector2d(0.3, -0.2));
  EXPECT_TRUE(
      ctrlkit::testing::near(J, Eigen::Matrix2d(plant.A - plant.B * u.K), ctrlkit::testing::tol::exact));
}

TEST(SimulateClosedLoop, SinusoidalDisturbanceMatchesAugmentedExponential) {
  const LinearPlant plant;
  const StateFeedback u;
  const double w = 2.0;
  const auto disturbance = [w](double t) { return Vector<double, 1>(std::sin(w * t)); };
  const Eigen::Vector2d x0(0.2, 0.0);
  const auto grid = sim::time_grid(0.0, 5.0, 11);
  const auto r = sim::simulate_closed_loop(plant, u, disturbance, x0, grid, tight());
  ASSERT_TRUE(r.ok()) << r.message;
  // [x; s; c] with s' = w c, c' = -w s, s(0) = 0, c(0) = 1 generates s = sin(w t) exactly.
  Eigen::Matrix4d Z = Eigen::Matrix4d::Zero();
  Z.topLeftCorner<2, 2>() = plant.A - plant.B * u.K;
  Z.block<2, 1>(0, 2) = plant.E;
  Z(2, 3) = w;
  Z(3, 2) = -w;
  const Eigen::Vector4d z0(x0(0), x0(1), 0.0, 1.0);
  for (std::size_t k = 0; k < grid.size(); ++k) {
    const Eigen::Vector4d exact = (Z * grid[k]).exp() * z0;
    EXPECT_TRUE(ctrlkit::testing::near(r.x[k], exact.head<2>(), sim_tol)) << "t = " << grid[k];
  }
}

TEST(SimulateClosedLoop, DoubleOnlyControllerUsesDifferenceQuotients) {
  const LinearPlant plant;
  const Eigen::RowVector2d K(3.0, 2.0);
  const auto u = [K](double, const Eigen::Vector2d& x) { return Vector<double, 1>(-K.dot(x)); };
  const Eigen::Vector2d x0(1.0, -0.5);
  const auto r = sim::simulate_closed_loop(plant, u, x0, sim::time_grid(0.0, 5.0, 6), tight());
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r.jacobian_by_ad);
  EXPECT_GT(r.stats.rhs_evals_jacobian, 0);
  EXPECT_TRUE(ctrlkit::testing::near(r.x.back(), Eigen::Vector2d(((plant.A - plant.B * K) * 5.0).exp() * x0),
                                     sim_tol));
}

TEST(SimulateClosedLoop, StiffLoopWithPaperPolesNeedsFewBdfSteps) {
  // e'' = u with u = -99900 e - 10000 e': poles -10 and -9990 (the paper's loop at eps = 0.1).
  const auto u = [](double, const auto& x) {
    using S = typename std::remove_cvref_t<decltype(x)>::Scalar;
    return Vector<S, 1>(-99900.0 * x(0) - 10000.0 * x(1));
  };
  const Eigen::Vector2d x0(0.2, 0.0);
  const auto r = sim::simulate_closed_loop(DoubleIntegrator{}, u, x0, sim::time_grid(0.0, 10.0, 101));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.jacobian_by_ad);
  EXPECT_LT(r.stats.steps, 200);  // an explicit method needs ~50000 steps (|h| < 2/9990) on [0, 10]
  const Eigen::Matrix2d Acl = (Eigen::Matrix2d() << 0.0, 1.0, -99900.0, -10000.0).finished();
  const Eigen::Vector2d exact = (Acl * 1.0).exp() * x0;
  // rtol 1e-3 on a decaying mode (see Integrate.StiffSystemBdfTakesFewStepsAndMeetsTolerance): 50 (rtol |x| +
  // atol).
  EXPECT_LT(std::abs(r.x[10](0) - exact(0)), 50.0 * (1e-3 * std::abs(exact(0)) + 1e-6));
}

TEST(SimulateClosedLoop, ExceptionFromControllerIsRethrown) {
  const LinearPlant plant;
  const auto u = [](double t, const auto& x) {
    using S = typename std::remove_cvref_t<decltype(x)>::Scalar;
    if (t > 1.0) throw std::runtime_error("controller fault");
    return Vector<S, 1>(-x(0));
  };
  EXPECT_THROW(
      (void)sim::simulate_closed_loop(plant, u, Eigen::Vector2d(1.0, 0.0), sim::time_grid(0.0, 2.0, 3)),
      std::runtime_error);
}

// First-order plant x' = -a x + b u, y = x, under the continuous PID with r = 1: the closed loop
// [x; I; y_f] is linear (no limits), so with the constant r as a fourth state it is exp(Z t) z0.
TEST(ContinuousPid, ClosedLoopOnFirstOrderPlantMatchesMatrixExponential) {
  const FirstOrder plant;
  const double kp = 2.0, ki = 3.0, kd = 0.2, tf = 0.05, rr = 1.0;
  const ctrlkit::control::ContinuousPid<1> pid(ctrlkit::control::PidParameters<1>::uniform(kp, ki, kd, tf));
  const auto loop = ctrlkit::control::make_pid_loop<1>(
      pid, [](const auto& x) { return x; }, [rr](double) { return Vector<double, 1>(rr); });
  const Vector<double, 1> x0(0.0);
  const auto grid = sim::time_grid(0.0, 5.0, 26);
  const auto r = sim::simulate_closed_loop_dynamic(plant, loop, x0, loop.initial_state(x0), grid, tight());
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.jacobian_by_ad);
  // u = kp (r - x) + I - kd/tf (x - y_f); x' = -a x + b u; I' = ki (r - x); y_f' = (x - y_f)/tf.
  const double a = plant.a, b = plant.b, g = kd / tf;
  Eigen::Matrix4d Z;
  Z << -a - b * kp - b * g, b, b * g, b * kp,  //
      -ki, 0.0, 0.0, ki,                       //
      1.0 / tf, 0.0, -1.0 / tf, 0.0,           //
      0.0, 0.0, 0.0, 0.0;
  const Eigen::Vector4d z0(0.0, 0.0, 0.0, rr);
  for (std::size_t k = 0; k < grid.size(); ++k) {
    const Eigen::Vector4d exact = (Z * grid[k]).exp() * z0;
    EXPECT_TRUE(ctrlkit::testing::near(r.x[k], exact.head<3>(), sim_tol)) << "t = " << grid[k];
    const double u_exact = kp * (rr - exact(0)) + exact(1) - g * (exact(0) - exact(2));
    EXPECT_NEAR(r.u[k](0), u_exact, sim_tol * 10.0);  // u mixes states with gains up to kd/tf = 4
  }
  // Integral action drives the error to zero; at t = 5 the slowest closed-loop mode leaves 2.3e-4.
  EXPECT_NEAR(r.x.back()(0), rr, 1e-3);
}

TEST(ContinuousPid, OutputLimitsHoldInTheLoopAndBackCalculationLimitsWindup) {
  auto p = ctrlkit::control::PidParameters<1>::uniform(5.0, 5.0, 0.0);
  p.limit(1.0);
  p.anti_windup = ctrlkit::control::AntiWindup::back_calculation;
  p.kb.setConstant(10.0);
  const auto measure = [](const auto& x) { return x; };
  const auto reference = [](double) { return Vector<double, 1>(2.0); };
  const auto loop =
      ctrlkit::control::make_pid_loop<1>(ctrlkit::control::ContinuousPid<1>(p), measure, reference);
  const Vector<double, 1> x0(0.0);
  const auto r = sim::simulate_closed_loop_dynamic(Integrator{}, loop, x0, loop.initial_state(x0),
                                                   sim::time_grid(0.0, 1.0, 11), tight());
  ASSERT_TRUE(r.ok()) << r.message;
  for (const auto& uk : r.u) EXPECT_LE(std::abs(uk(0)), 1.0);
  // Saturated from t = 0 (v = 5 * 2 > 1): x = t exactly while u = 1 (plant x' = u).
  EXPECT_NEAR(r.x[5](0), 0.5, sim_tol);
  // Back-calculation keeps I where v stays near the limit: I' = ki e + kb (1 - v) balances at
  // v - 1 = ki e / kb, so I stays O(1) instead of growing like ki e t.
  EXPECT_LT(r.x[5](1), 0.0);  // I = v - kp e < 0 at the balance: kp e = 7.5 > 1 + ki e / kb
}

// Gap 13 of docs/errors.md: a closed loop whose controller reports `singular_decoupling` at every output
// time (u = 0 from x1 = 0) used to come back as `success`. Now the controller's status is the
// trajectory's, with the time in the message, and the samples are kept: x1 = 0 and x2 = 0.5 e^{-t}
// (the exact solution with u = 0; tight tolerances, 1e-8). From x1 = 0.5 the same loop is a success.
TEST(SimulateClosedLoop, ControllerStatusIsTheTrajectorysStatus) {
  using Fl = ctrlkit::control::FeedbackLinearization<1, ctrlkit::testing::GainVanishesOnAxis,
                                                     ctrlkit::control::ConstantReference<1>>;
  const Fl fl(ctrlkit::testing::GainVanishesOnAxis{}, Eigen::Matrix<int, 1, 1>(1),
              ctrlkit::control::TrackingGains::uniform(1, Vector<double, 1>(2.0), 1.0),
              ctrlkit::control::ConstantReference<1>(Vector<double, 1>(1.0)));
  const std::vector<double> grid = sim::time_grid(0.0, 1.0, 11);
  const auto r = sim::simulate_closed_loop(ctrlkit::testing::GainVanishesOnAxis{}, fl,
                                           Eigen::Vector2d(0.0, 0.5), grid, tight());
  EXPECT_EQ(r.status, ctrlkit::Status::singular_decoupling);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.message.find("the controller reported singular_decoupling at t = 0"), std::string::npos)
      << r.message;
  ASSERT_EQ(r.t.size(), grid.size());
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    EXPECT_EQ(r.x[k](0), 0.0);
    EXPECT_NEAR(r.x[k](1), 0.5 * std::exp(-r.t[k]), 1e-8);
    EXPECT_EQ(r.u[k](0), 0.0);
  }
  const auto ok = sim::simulate_closed_loop(ctrlkit::testing::GainVanishesOnAxis{}, fl,
                                            Eigen::Vector2d(0.5, 0.5), grid, tight());
  EXPECT_EQ(ok.status, ctrlkit::Status::success);
}

}  // namespace
