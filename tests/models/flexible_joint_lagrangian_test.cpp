// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <ctrlkit/models/first_order.hpp>
#include <ctrlkit/models/flexible_joint.hpp>
#include <ctrlkit/models/lagrangian.hpp>

#include "support/test_support.hpp"

namespace {

using namespace ctrlkit;
using Derived = models::FirstOrder<models::LagrangianSystem<models::FlexibleJointEnergies>,
                                   models::StateLayout::interleaved>;
static_assert(LagrangianModel<models::LagrangianSystem<models::FlexibleJointEnergies>>);

TEST(FlexibleJointEnergies, EulerLagrangeReproducesSpongsEquations) {
  // The Lagrangian machinery (AD Hessians of T, gradient of V) against Spong's closed-form equations
  // of motion in FlexibleJoint; the interleaved layout (q1, q1', q2, q2') is FlexibleJoint's state.
  // Same arithmetic up to order and a Cholesky solve of a diagonal mass matrix: 1e-12 relative.
  const models::FlexibleJointParams p;
  const models::FlexibleJoint closed_form(p);
  const Derived derived(
      models::LagrangianSystem<models::FlexibleJointEnergies>(models::FlexibleJointEnergies{p}));
  auto gen = ctrlkit::testing::rng(87);
  for (int trial = 0; trial < 20; ++trial) {
    const Vector<double, 4> x = ctrlkit::testing::uniform_vector<4>(gen, -2, 2);
    EXPECT_TRUE(ctrlkit::testing::near_rel(derived.drift(x), closed_form.drift(x), 1e-12));
    EXPECT_TRUE(ctrlkit::testing::near_rel(derived.input_matrix(x), closed_form.input_matrix(x), 1e-12));
  }
}

}  // namespace
