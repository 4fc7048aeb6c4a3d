// SPDX-License-Identifier: BSD-3-Clause
// Planar link mechanisms: LagrangianSystem<PlanarLinkEnergies<K>> derives M, h and G from the link
// Jacobians; checked against the derivation from the energies T and V alone (a different AD route
// through the same kinematics) and against closed forms, for the biped (absolute angles) and a
// two-link arm (a relative angle, joint friction), in double, dual and Taylor scalars.
#include <cmath>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/autodiff/dual.hpp>
#include <ctrlkit/autodiff/taylor.hpp>
#include <ctrlkit/core/math.hpp>
#include <ctrlkit/models/biped5.hpp>
#include <ctrlkit/models/biped5_kinematics.hpp>
#include <ctrlkit/models/concepts.hpp>
#include <ctrlkit/models/lagrangian.hpp>
#include <ctrlkit/models/planar_links.hpp>
#include <ctrlkit/models/two_link_arm.hpp>

#include "support/energies_only.hpp"
#include "support/test_support.hpp"

namespace {

using ctrlkit::Matrix;
using ctrlkit::Vector;
using ctrlkit::ad::Dual;
using ctrlkit::models::Biped5;
using ctrlkit::models::Biped5Energies;
using ctrlkit::models::LagrangianSystem;
using ctrlkit::models::PlanarLinkEnergies;
using ctrlkit::testing::near_rel;
namespace tol = ctrlkit::testing::tol;
using Vec5 = Vector<double, 5>;

// The two-link arm of two_link_arm.hpp described by its links: link 2's absolute angle is q1 + q2.
struct ArmLinks {
  static constexpr int dof = 2, input_dim = 2, link_count = 2;
  ctrlkit::models::TwoLinkArmParams params{};
  Vector<double, 2> masses() const { return {params.m1, params.m2}; }
  Vector<double, 2> inertias() const { return {params.i1, params.i2}; }
  double gravity() const { return params.g; }
  template <ctrlkit::Scalar S>
  Matrix<S, 2, 2> com_positions(const Vector<S, 2>& q) const {
    return ctrlkit::models::TwoLinkArmEnergies{params}.com_positions(q);
  }
  template <ctrlkit::Scalar S>
  Vector<S, 2> link_angles(const Vector<S, 2>& q) const {
    return Vector<S, 2>(q(0), q(0) + q(1));
  }
  template <ctrlkit::Scalar S>
  Vector<S, 2> generalized_force(const Vector<S, 2>& /*q*/, const Vector<S, 2>& qd) const {
    return Vector<S, 2>(-params.b1 * qd(0), -params.b2 * qd(1));
  }
};

// The double pendulum of docs/biped-model.md: two uniform rods hanging from the origin.
struct Pendulum2 {
  static constexpr int dof = 2, input_dim = 2, link_count = 2;
  double m = 1, l = 0.5, g = 9.81;
  Vector<double, 2> masses() const { return {m, m}; }
  Vector<double, 2> inertias() const { return {m * l * l / 12, m * l * l / 12}; }
  double gravity() const { return g; }
  template <ctrlkit::Scalar S>
  Matrix<S, 2, 2> com_positions(const Vector<S, 2>& q) const {
    using std::cos, std::sin;
    Matrix<S, 2, 2> c;
    c << l / 2 * sin(q(0)), l * sin(q(0)) + l / 2 * sin(q(1)), -l / 2 * cos(q(0)),
        -l * cos(q(0)) - l / 2 * cos(q(1));
    return c;
  }
  template <ctrlkit::Scalar S>
  Vector<S, 2> link_angles(const Vector<S, 2>& q) const {
    return q;
  }
};

static_assert(ctrlkit::models::PlanarLinkKinematics<ctrlkit::models::Biped5Links>);
static_assert(ctrlkit::models::PlanarLinkKinematics<ArmLinks>);
static_assert(!ctrlkit::models::PlanarLinkKinematics<ctrlkit::models::Biped5Params>);
static_assert(ctrlkit::models::LagrangianEnergies<PlanarLinkEnergies<ArmLinks>>);
static_assert(ctrlkit::LagrangianModel<LagrangianSystem<PlanarLinkEnergies<ArmLinks>>>);

// Every term of the link route agrees with the energy route and with the closed form at random states.
// Tolerance: three derivations of the same O(1..100) quantities in double, relative 1e-12.
TEST(PlanarLinks, BipedAgreesWithEnergyRouteAndClosedForm) {
  const LagrangianSystem<Biped5Energies> links;
  const LagrangianSystem<ctrlkit::testing::EnergiesOnly<Biped5Energies>> energies;
  const Biped5 closed;
  auto gen = ctrlkit::testing::rng(31);
  for (int k = 0; k < 20; ++k) {
    const Vec5 q = ctrlkit::testing::uniform_vector<5>(gen, -M_PI, M_PI);
    const Vec5 qd = ctrlkit::testing::uniform_vector<5>(gen, -3, 3);
    const Vec5 u = ctrlkit::testing::uniform_vector<5>(gen, -40, 40);
    for (const auto& [a, b, what] :
         {std::tuple{links.mass_matrix(q), energies.mass_matrix(q), "M links/energies"},
          std::tuple{links.mass_matrix(q), closed.mass_matrix(q), "M links/closed"}})
      EXPECT_TRUE(near_rel(a, b, tol::tight)) << what << ", state " << k;
    EXPECT_TRUE(near_rel(links.velocity_terms(q, qd), energies.velocity_terms(q, qd), tol::tight)) << k;
    EXPECT_TRUE(near_rel(links.velocity_terms(q, qd), closed.velocity_terms(q, qd), tol::tight)) << k;
    EXPECT_TRUE(near_rel(links.gravity(q), energies.gravity(q), tol::tight)) << k;
    EXPECT_TRUE(near_rel(links.gravity(q), closed.gravity(q), tol::tight)) << k;
    const auto mb = links.mass_matrix_and_bias_forces(q, qd);
    EXPECT_TRUE(near_rel(mb.mass_matrix, links.mass_matrix(q), tol::exact)) << k;
    EXPECT_TRUE(near_rel(mb.bias_forces, closed.bias_forces(q, qd), tol::tight)) << k;
    EXPECT_TRUE(near_rel(links.bias_forces(q, qd), energies.bias_forces(q, qd), tol::tight)) << k;
    // q'' = M⁻¹ (u − b) amplifies the 1e-13 differences in M and b by cond(M) ≲ 1e2.
    EXPECT_TRUE(near_rel(forward_dynamics(links, q, qd, u), forward_dynamics(closed, q, qd, u), 1e-11)) << k;
  }
}

// Through dual and Taylor scalars (as the Lie-derivative core and controllers use it): the
// derivative parts of q'' agree with the closed form's. Tolerance as for q'' above.
TEST(PlanarLinks, BipedForwardDynamicsInDualAndTaylorScalars) {
  const LagrangianSystem<Biped5Energies> links;
  const Biped5 closed;
  const Vec5 q(0.3, -0.2, 0.5, 0.4, -0.6), qd(1.1, -0.7, 0.4, 2.0, -1.5), u(5, -3, 2, 8, -1);
  {
    using D = Dual<double, 3>;
    Vector<D, 5> qa, qda, ua;
    for (int i = 0; i < 5; ++i) qa(i) = D(q(i), i % 3), qda(i) = D(qd(i), (i + 1) % 3), ua(i) = D(u(i));
    const Vector<D, 5> a = forward_dynamics(links, qa, qda, ua), b = forward_dynamics(closed, qa, qda, ua);
    for (int i = 0; i < 5; ++i)
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(a(i).derivative(k), b(i).derivative(k), 1e-11 * (1 + std::abs(b(i).derivative(k))));
  }
  {
    using T = ctrlkit::ad::Taylor<double, 3>;  // q(t) = q + t q', q'(t) = q' + t u / 10
    Vector<T, 5> qt, qdt, ut;
    for (int i = 0; i < 5; ++i) {
      qt(i) = T(q(i)), qt(i)[1] = qd(i);
      qdt(i) = T(qd(i)), qdt(i)[1] = u(i) / 10;
      ut(i) = T(u(i));
    }
    const Vector<T, 5> a = forward_dynamics(links, qt, qdt, ut), b = forward_dynamics(closed, qt, qdt, ut);
    for (int i = 0; i < 5; ++i)
      for (int k = 0; k <= 3; ++k) EXPECT_NEAR(a(i)[k], b(i)[k], 1e-11 * (1 + std::abs(b(i)[k])));
  }
}

// A relative angle (link 2 turns with q1 + q2) and joint friction: the link route agrees with the arm's
// energy route (TwoLinkArm, nested duals through T), to the same 1e-12.
TEST(PlanarLinks, TwoLinkArmAgreesWithEnergyRoute) {
  ctrlkit::models::TwoLinkArmParams p;
  p.b1 = 0.3, p.b2 = 0.15;
  const LagrangianSystem<PlanarLinkEnergies<ArmLinks>> links{{ArmLinks{p}}};
  const ctrlkit::models::TwoLinkArm energies{ctrlkit::models::TwoLinkArmEnergies{p}};
  auto gen = ctrlkit::testing::rng(32);
  for (int k = 0; k < 20; ++k) {
    const Vector<double, 2> q = ctrlkit::testing::uniform_vector<2>(gen, -M_PI, M_PI);
    const Vector<double, 2> qd = ctrlkit::testing::uniform_vector<2>(gen, -3, 3);
    const Vector<double, 2> u = ctrlkit::testing::uniform_vector<2>(gen, -10, 10);
    EXPECT_TRUE(near_rel(links.mass_matrix(q), energies.mass_matrix(q), tol::tight)) << k;
    EXPECT_TRUE(near_rel(links.velocity_terms(q, qd), energies.velocity_terms(q, qd), tol::tight)) << k;
    EXPECT_TRUE(near_rel(links.gravity(q), energies.gravity(q), tol::tight)) << k;
    EXPECT_TRUE(near_rel(links.bias_forces(q, qd), energies.bias_forces(q, qd), tol::tight)) << k;
    EXPECT_TRUE(near_rel(forward_dynamics(links, q, qd, u), forward_dynamics(energies, q, qd, u), 1e-11))
        << k;
    EXPECT_NEAR(links.total_energy(q, qd), energies.total_energy(q, qd), tol::tight * 10);
  }
}

// The double pendulum against its textbook closed form: with a = m l² / 2,
// M = [4/3 m l², a cos(θ1 − θ2); ·, 1/3 m l²], h = a sin(θ1 − θ2) (θ2'², −θ1'²),
// G = m g l (3/2 sin θ1, 1/2 sin θ2). Tolerance: the same O(1) numbers in double, 1e-13.
TEST(PlanarLinks, DoublePendulumMatchesClosedForm) {
  const Pendulum2 p;
  const LagrangianSystem<PlanarLinkEnergies<Pendulum2>> pendulum;
  auto gen = ctrlkit::testing::rng(34);
  for (int k = 0; k < 20; ++k) {
    const Vector<double, 2> q = ctrlkit::testing::uniform_vector<2>(gen, -M_PI, M_PI);
    const Vector<double, 2> qd = ctrlkit::testing::uniform_vector<2>(gen, -3, 3);
    const double ml2 = p.m * p.l * p.l, a = ml2 / 2, d = q(0) - q(1);
    Matrix<double, 2, 2> M;
    M << 4 * ml2 / 3, a * std::cos(d), a * std::cos(d), ml2 / 3;
    const Vector<double, 2> h(a * std::sin(d) * qd(1) * qd(1), -a * std::sin(d) * qd(0) * qd(0));
    const Vector<double, 2> G(1.5 * p.m * p.g * p.l * std::sin(q(0)), 0.5 * p.m * p.g * p.l * std::sin(q(1)));
    EXPECT_TRUE(near_rel(pendulum.mass_matrix(q), M, tol::exact)) << k;
    EXPECT_TRUE(near_rel(pendulum.velocity_terms(q, qd), h, tol::exact)) << k;
    EXPECT_TRUE(near_rel(pendulum.gravity(q), G, tol::exact)) << k;
  }
}

// An underactuated variant (only the elbow driven, B = (0, 1)ᵀ): the link energies forward the
// mechanism's input_map, and q'' = M⁻¹ (B u − b) equals the fully actuated arm's with torques B u.
struct AcrobotLinks : ArmLinks {
  static constexpr int input_dim = 1;
  Matrix<double, 2, 1> input_map() const { return {0.0, 1.0}; }
};

TEST(PlanarLinks, ForwardsTheInputMap) {
  const LagrangianSystem<PlanarLinkEnergies<AcrobotLinks>> acrobot;
  const ctrlkit::models::TwoLinkArm arm;
  EXPECT_TRUE(near_rel(acrobot.input_map(), Matrix<double, 2, 1>(0.0, 1.0), 0.0));
  const Vector<double, 2> q(0.4, -0.9), qd(1.2, 0.3);
  const Vector<double, 1> u(2.5);
  EXPECT_TRUE(near_rel(forward_dynamics(acrobot, q, qd, u),
                       forward_dynamics(arm, q, qd, Vector<double, 2>(0.0, 2.5)), 1e-11));
}

// T's two routes (Jacobian times q' when only q' carries derivatives, directional dual otherwise)
// give the same number, and it is the quadratic form ½ q'ᵀ M q' of the link route's M.
TEST(PlanarLinks, KineticEnergyRoutesAgreeAndMatchMassMatrix) {
  const Biped5Energies e;
  const LagrangianSystem<Biped5Energies> links;
  auto gen = ctrlkit::testing::rng(33);
  for (int k = 0; k < 20; ++k) {
    const Vec5 q = ctrlkit::testing::uniform_vector<5>(gen, -M_PI, M_PI);
    const Vec5 qd = ctrlkit::testing::uniform_vector<5>(gen, -3, 3);
    using D = Dual<double, 5>;
    Vector<D, 5> qda, qa;
    for (int i = 0; i < 5; ++i) qda(i) = D(qd(i), i), qa(i) = D(q(i));
    const D jacobian_route = e.kinetic(q, qda), directional_route = e.kinetic(qa, qda);
    const double t = 0.5 * qd.dot(links.mass_matrix(q) * qd);
    EXPECT_NEAR(jacobian_route.value(), t, tol::tight * t);
    EXPECT_NEAR(directional_route.value(), t, tol::tight * t);
    for (int i = 0; i < 5; ++i)
      EXPECT_NEAR(jacobian_route.derivative(i), directional_route.derivative(i), tol::tight * t);
  }
}

}  // namespace
