// SPDX-License-Identifier: BSD-3-Clause
// The two-link arm derived by AD from its energies against the textbook closed form
// (Spong, Hutchinson & Vidyasagar, Robot Modeling and Control, the planar elbow manipulator).
#include <cmath>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <ctrlkit/models/concepts.hpp>
#include <ctrlkit/models/lagrangian.hpp>
#include <ctrlkit/models/two_link_arm.hpp>

#include "support/test_support.hpp"

namespace {

using ctrlkit::Matrix;
using ctrlkit::Vector;
using ctrlkit::models::TwoLinkArm;
using ctrlkit::models::TwoLinkArmEnergies;
using ctrlkit::models::TwoLinkArmParams;
using Vec2 = Vector<double, 2>;
using Mat2 = Matrix<double, 2, 2>;

static_assert(ctrlkit::LagrangianModel<TwoLinkArm>);

// Textbook closed form: M q'' + C(q, q') q' + g(q) + B q' = tau with
// M11 = m1 lc1² + m2 (l1² + lc2² + 2 l1 lc2 cos q2) + I1 + I2, M12 = m2 (lc2² + l1 lc2 cos q2) + I2,
// M22 = m2 lc2² + I2; with hh = −m2 l1 lc2 sin q2: C q' = (2 hh q1' q2' + hh q2'², −hh q1'²);
// g1 = (m1 lc1 + m2 l1) g cos q1 + m2 lc2 g cos(q1 + q2), g2 = m2 lc2 g cos(q1 + q2).
Mat2 textbook_mass(const TwoLinkArmParams& p, const Vec2& q) {
  const double c2 = std::cos(q(1));
  Mat2 M;
  M(0, 0) = p.m1 * p.lc1 * p.lc1 + p.m2 * (p.l1 * p.l1 + p.lc2 * p.lc2 + 2 * p.l1 * p.lc2 * c2) + p.i1 + p.i2;
  M(0, 1) = M(1, 0) = p.m2 * (p.lc2 * p.lc2 + p.l1 * p.lc2 * c2) + p.i2;
  M(1, 1) = p.m2 * p.lc2 * p.lc2 + p.i2;
  return M;
}
Vec2 textbook_bias(const TwoLinkArmParams& p, const Vec2& q, const Vec2& qd) {
  const double hh = -p.m2 * p.l1 * p.lc2 * std::sin(q(1));
  const double c1 = std::cos(q(0)), c12 = std::cos(q(0) + q(1));
  const Vec2 coriolis(2 * hh * qd(0) * qd(1) + hh * qd(1) * qd(1), -hh * qd(0) * qd(0));
  const Vec2 gravity((p.m1 * p.lc1 + p.m2 * p.l1) * p.g * c1 + p.m2 * p.lc2 * p.g * c12,
                     p.m2 * p.lc2 * p.g * c12);
  const Vec2 friction(p.b1 * qd(0), p.b2 * qd(1));
  return coriolis + gravity + friction;
}

TEST(TwoLinkArm, MatchesTextbookClosedForm) {
  TwoLinkArmParams p;
  p.b1 = 0.05, p.b2 = 0.03;
  const TwoLinkArm arm(TwoLinkArmEnergies{p});
  auto gen = ctrlkit::testing::rng(3);
  for (int k = 0; k < 100; ++k) {
    const Vec2 q = ctrlkit::testing::uniform_vector<2>(gen, -M_PI, M_PI);
    const Vec2 qd = ctrlkit::testing::uniform_vector<2>(gen, -4, 4);
    const Vec2 tau = ctrlkit::testing::uniform_vector<2>(gen, -10, 10);
    // Two derivations of the same O(1)-O(10) quantities: 1e-12 relative.
    EXPECT_TRUE(ctrlkit::testing::near_rel(arm.mass_matrix(q), textbook_mass(p, q), 1e-12));
    EXPECT_TRUE(ctrlkit::testing::near_rel(arm.bias_forces(q, qd), textbook_bias(p, q, qd), 1e-12));
    const Vec2 expected = textbook_mass(p, q).llt().solve(tau - textbook_bias(p, q, qd));
    EXPECT_TRUE(
        ctrlkit::testing::near_rel(ctrlkit::models::forward_dynamics(arm, q, qd, tau), expected, 1e-12));
  }
}

TEST(TwoLinkArm, GravityIsGradientOfPotentialAndInputMapIsIdentity) {
  const TwoLinkArm arm;
  const Vec2 q(0.4, -1.1);
  const TwoLinkArmParams& p = arm.energies().params;
  const double c1 = std::cos(q(0)), c12 = std::cos(q(0) + q(1));
  const Vec2 g((p.m1 * p.lc1 + p.m2 * p.l1) * p.g * c1 + p.m2 * p.lc2 * p.g * c12, p.m2 * p.lc2 * p.g * c12);
  EXPECT_TRUE(ctrlkit::testing::near(arm.gravity(q), g, 1e-14));
  EXPECT_TRUE(ctrlkit::testing::near(arm.input_map(), Mat2::Identity(), 0.0));
}

}  // namespace
