// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <ctrlkit/autodiff/lie_derivative.hpp>
#include <ctrlkit/models/additive_disturbance.hpp>
#include <ctrlkit/models/biped5.hpp>
#include <ctrlkit/models/first_order.hpp>

#include "support/test_support.hpp"

namespace {

using namespace ctrlkit;
using Plant = models::FirstOrder<models::Biped5, models::StateLayout::interleaved>;
using Disturbed = models::AdditiveDisturbance<Plant, 1>;
static_assert(DisturbedModel<Disturbed>);
static_assert(ControlAffineSystem<Disturbed>);

TEST(AdditiveDisturbance, PaperDirectionEntersTheFirstJointsAcceleration) {
  // q_noise_1 = (0, 0.1, 0, ..., 0) in x = (th1, th1', ...): L_q h = 0 and L_q L_f h = (0.1, 0, 0, 0, 0)
  // because L_f h_i = th_i' (Lie derivatives along q by AD, checked against the direction itself).
  Matrix<double, 10, 1> Q = Matrix<double, 10, 1>::Zero();
  Q(1) = 0.1;
  const Disturbed model(Plant{}, Q);
  const Vector<double, 5> q = Vector<double, 5>::Constant(0.2), qd = Vector<double, 5>::Constant(-0.3);
  const Vector<double, 10> x = Plant::state(q, qd);
  const auto mixed = ad::disturbance_lie_derivatives<1>(model, x);
  EXPECT_TRUE(
      ctrlkit::testing::near(mixed.along[0], Vector<double, 5>::Zero(), ctrlkit::testing::tol::exact));
  Vector<double, 5> expected = Vector<double, 5>::Zero();
  expected(0) = 0.1;
  EXPECT_TRUE(ctrlkit::testing::near(mixed.along[1], expected, ctrlkit::testing::tol::exact));
  EXPECT_TRUE(ctrlkit::testing::near(model.drift(x), Plant{}.drift(x), 0.0));
}

}  // namespace
