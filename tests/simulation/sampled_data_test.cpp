// SPDX-License-Identifier: BSD-3-Clause
// The sampled-data loop (zero-order hold, CVODE between samples) against the exact discretisation
// of a linear plant: x_{k+1} = Ad x_k + Bd u_k with [Ad Bd; 0 I] = exp([A B; 0 0] h).

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include <ctrlkit/control.hpp>
#include <ctrlkit/simulation.hpp>
#include <simulation/tight_options.hpp>
#include <support/test_support.hpp>

namespace {

using ctrlkit::Matrix;
using ctrlkit::Vector;
namespace sim = ctrlkit::simulation;

/// x' = A x + B u (a lightly damped oscillator).
struct Oscillator {
  static constexpr int state_dim = 2, input_dim = 1;
  Eigen::Matrix2d A = (Eigen::Matrix2d() << 0.0, 1.0, -4.0, -0.2).finished();
  Eigen::Vector2d B{0.0, 1.0};
  template <class S>
  Vector<S, 2> drift(const Vector<S, 2>& x) const {
    return A.cast<S>() * x;
  }
  template <class S>
  Matrix<S, 2, 1> input_matrix(const Vector<S, 2>& /*x*/) const {
    return B.cast<S>();
  }
};

/// [Ad, Bd] of the zero-order-hold discretisation with sample time h.
std::pair<Eigen::Matrix2d, Eigen::Vector2d> zoh(const Oscillator& p, double h) {
  Eigen::Matrix3d Z = Eigen::Matrix3d::Zero();
  Z.topLeftCorner<2, 2>() = p.A;
  Z.topRightCorner<2, 1>() = p.B;
  const Eigen::Matrix3d E = (Z * h).exp();
  return {E.topLeftCorner<2, 2>(), E.topRightCorner<2, 1>()};
}

using ctrlkit::testing::tight;

TEST(SimulateSampled, StateFeedbackMatchesExactDiscretisation) {
  const Oscillator plant;
  const Eigen::RowVector2d K(2.0, 1.5);
  int calls = 0;
  const auto controller = [&](double, const Eigen::Vector2d& x) {
    ++calls;
    return Vector<double, 1>(-K.dot(x));
  };
  const double h = 0.1;
  const Eigen::Vector2d x0(1.0, 0.0);
  const auto r = sim::simulate_sampled(plant, controller, x0, 0.0, 3.0, h, tight());
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.t.size(), 31U);
  EXPECT_EQ(calls, 30);  // once per sample t_0 .. t_29; none at the final time
  EXPECT_EQ(r.stats.restarts, 29);
  const auto [Ad, Bd] = zoh(plant, h);
  Eigen::Vector2d x = x0;
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    EXPECT_NEAR(r.t[k], h * static_cast<double>(k), 1e-12);
    // rtol 1e-10 per interval over 30 restarts on an O(1) state: 1e-8 (~100 rtol) as elsewhere.
    EXPECT_TRUE(ctrlkit::testing::near(r.x[k], x, 1e-8)) << "k = " << k;
    if (k + 1 < r.t.size()) {
      const double u = -K.dot(x);
      EXPECT_NEAR(r.u[k](0), u, 1e-8);
      x = Ad * x + Bd * u;
    }
  }
}

TEST(SimulateSampled, DiscretePidInTheLoopMatchesExactDiscretisation) {
  const Oscillator plant;
  const double h = 0.05;
  auto p = ctrlkit::control::PidParameters<1>::uniform(4.0, 2.0, 0.5, 0.02);
  p.limit(3.0);
  ctrlkit::control::DiscretePid<1> pid(p, h), pid_ref(p, h);
  const Vector<double, 1> r1(1.0);
  const auto controller = [&](double, const Eigen::Vector2d& x) {
    return pid.update(r1, Vector<double, 1>(x(0)));
  };
  const Eigen::Vector2d x0(0.0, 0.0);
  const auto r = sim::simulate_sampled(plant, controller, x0, 0.0, 2.0, h, tight());
  ASSERT_TRUE(r.ok()) << r.message;
  const auto [Ad, Bd] = zoh(plant, h);
  Eigen::Vector2d x = x0;
  bool clipped = false;
  for (std::size_t k = 0; k + 1 < r.t.size(); ++k) {
    EXPECT_TRUE(ctrlkit::testing::near(r.x[k], x, 1e-8)) << "k = " << k;
    const Vector<double, 1> u = pid_ref.update(r1, Vector<double, 1>(x(0)));
    clipped = clipped || pid_ref.saturated()(0);
    EXPECT_NEAR(r.u[k](0), u(0), 1e-7);  // PID gains up to kd/(tf+h) ~ 7 on a 1e-8 state error
    x = Ad * x + Bd * u(0);
  }
  EXPECT_TRUE(clipped);  // the limit is active early on (the test covers the saturated branch too)
  EXPECT_TRUE(ctrlkit::testing::near(r.x.back(), x, 1e-8));
}

TEST(SimulateSampled, ShortLastIntervalEndsAtFinalTime) {
  const Oscillator plant;
  const auto controller = [](double, const Eigen::Vector2d&) { return Vector<double, 1>(0.0); };
  const auto r = sim::simulate_sampled(plant, controller, Eigen::Vector2d(1.0, 0.0), 0.0, 1.05, 0.1, tight());
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.t.back(), 1.05);
  EXPECT_EQ(r.t.size(), 12U);  // 0, 0.1, ..., 1.0 (11 samples), then 1.05
  EXPECT_TRUE(ctrlkit::testing::near(
      r.x.back(), Eigen::Vector2d((plant.A * 1.05).exp() * Eigen::Vector2d(1.0, 0.0)), 1e-8));
}

TEST(SimulateSampled, RejectsBadSampleTime) {
  const Oscillator plant;
  const auto controller = [](double, const Eigen::Vector2d&) { return Vector<double, 1>(0.0); };
  try {
    (void)sim::simulate_sampled(plant, controller, Eigen::Vector2d(1.0, 0.0), 0.0, 1.0, 0.0);
    FAIL();
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_NE(
        std::string(e.what()).find("ctrlkit::simulation::simulate_sampled: sample_time must be positive"),
        std::string::npos)
        << e.what();
  }
}

/// x' = A x + B u + E w(t) with w = NaN after t = 1 (a disturbance record that ends in garbage).
struct OscillatorWithBrokenDisturbance : Oscillator {
  static constexpr int disturbance_dim = 1;
  template <class S>
  Matrix<S, 2, 1> disturbance_matrix(const Vector<S, 2>& /*x*/) const {
    return Matrix<S, 2, 1>(S(0.0), S(1.0));
  }
};

// Gap 14 of docs/errors.md: the right-hand side fails from the first step after the sample at t = 1,
// so CVODE stops where that interval began. The state there used to be appended again (a second sample
// at t = 1); now the failed result ends with the last sample, once, and t, x and u stay aligned. The
// samples up to t = 1 are the exact zero-order-hold solution (u = 0: e^{A t} x0, relative 1e-8 as in
// ShortLastIntervalEndsAtFinalTime).
TEST(SimulateSampled, FailureAtAnIntervalStartAddsNoSample) {
  const OscillatorWithBrokenDisturbance plant;
  const auto controller = [](double, const Eigen::Vector2d&) { return Vector<double, 1>(0.0); };
  const auto w = [](double t) {
    return Vector<double, 1>(t > 1.0 ? std::numeric_limits<double>::quiet_NaN() : 0.0);
  };
  const auto r =
      sim::simulate_sampled(plant, controller, Eigen::Vector2d(1.0, 0.0), 0.0, 3.0, 1.0, tight(), w);
  EXPECT_EQ(r.status, ctrlkit::Status::integration_failure);
  ASSERT_EQ(r.t.size(), 2u);
  EXPECT_EQ(r.x.size(), 2u);
  EXPECT_EQ(r.u.size(), 2u);
  EXPECT_EQ(r.t.back(), 1.0);
  EXPECT_EQ(r.t_reached, 1.0);
  EXPECT_TRUE(
      ctrlkit::testing::near(r.x.back(), Eigen::Vector2d(plant.A.exp() * Eigen::Vector2d(1.0, 0.0)), 1e-8));
}

}  // namespace
