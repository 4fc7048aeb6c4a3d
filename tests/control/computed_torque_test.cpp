// SPDX-License-Identifier: BSD-3-Clause
#include <random>

#include <gtest/gtest.h>

#include <ctrlkit/control/computed_torque.hpp>
#include <ctrlkit/control/feedback_linearization.hpp>
#include <ctrlkit/models/biped5.hpp>
#include <ctrlkit/models/first_order.hpp>

#include "support/test_support.hpp"

namespace {

using namespace ctrlkit;
using control::SinusoidReference;
using control::TrackingGains;
using Plant = models::FirstOrder<models::Biped5, models::StateLayout::interleaved>;

SinusoidReference<5> joint_reference() {
  Vector<double, 5> amplitude, omega, phase, offset;
  amplitude << 0.1, 0.2, 0.05, 0.15, 0.1;
  omega << 1, 2, 0.5, 1.5, 3;
  phase << 0, 0.3, 1, -0.5, 2;
  offset << 0.0, 0.1, -0.1, 0.05, 0.0;
  return SinusoidReference<5>(amplitude, omega, phase, offset);
}

TEST(ComputedTorque, EqualsTheGenericLieDerivativeControllerOnTheBiped) {
  // tau = D(q) v + H + G is the generic u = A^-1 (-b + v) with A = D^-1 and b = -D^-1 (H + G): two
  // different computations (closed-form dynamics vs Taylor-mode AD of the first-order model and an LU
  // solve of A). Agreement to 1e-9 relative leaves room for cond(D) ~ 1e3 times rounding.
  const auto gains = TrackingGains::uniform(5, Eigen::Vector2d(1000, 1000), 0.1);
  const control::ComputedTorque<models::Biped5, SinusoidReference<5>> ct(models::Biped5{}, gains,
                                                                         joint_reference());
  const control::FeedbackLinearization<2, Plant, SinusoidReference<5>> fl(
      Plant{}, Eigen::Matrix<int, 5, 1>::Constant(2), gains, joint_reference());
  auto gen = ctrlkit::testing::rng(5);
  for (int trial = 0; trial < 10; ++trial) {
    const Vector<double, 5> q = ctrlkit::testing::uniform_vector<5>(gen, -0.6, 0.6);
    const Vector<double, 5> qd = ctrlkit::testing::uniform_vector<5>(gen, -2, 2);
    const double t = 0.37 * trial;
    const Vector<double, 5> tau = ct.torque(t, q, qd);
    const auto step = fl.evaluate(t, Plant::state(q, qd));
    ASSERT_EQ(step.status, Status::success);
    EXPECT_TRUE(ctrlkit::testing::near(step.u, tau, 1e-9 * tau.cwiseAbs().maxCoeff())) << "trial " << trial;
  }
}

TEST(ComputedTorque, RejectsGainsOfTheWrongOrder) {
  EXPECT_THROW(
      (control::ComputedTorque<models::Biped5, SinusoidReference<5>>(
          models::Biped5{}, TrackingGains::uniform(5, Eigen::Vector3d(1, 3, 3), 1.0), joint_reference())),
      ctrlkit::invalid_argument);
  EXPECT_THROW(
      (control::ComputedTorque<models::Biped5, SinusoidReference<5>>(
          models::Biped5{}, TrackingGains::uniform(4, Eigen::Vector2d(1, 2), 1.0), joint_reference())),
      ctrlkit::invalid_argument);
}

}  // namespace
