// SPDX-License-Identifier: BSD-3-Clause
// The closed-form biped against the independent reference (biped_reference.json, converted to
// tests/data/biped5_reference.hpp) and against the generic Lagrangian derivation from its energies.
#include <cmath>
#include <random>
#include <type_traits>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <ctrlkit/models/biped5.hpp>
#include <ctrlkit/models/biped5_kinematics.hpp>
#include <ctrlkit/models/concepts.hpp>
#include <ctrlkit/models/first_order.hpp>
#include <ctrlkit/models/lagrangian.hpp>

#include "data/biped5_reference.hpp"
#include "support/test_support.hpp"

namespace {

using ctrlkit::Matrix;
using ctrlkit::Vector;
using ctrlkit::ad::Dual;
using ctrlkit::models::Biped5;
using ctrlkit::models::Biped5Energies;
using ctrlkit::models::LagrangianSystem;
using ctrlkit::testing::near_rel;
namespace ref = ctrlkit::testing::biped5_reference;
using Vec5 = Vector<double, 5>;
using Mat5 = Matrix<double, 5, 5>;

static_assert(ctrlkit::LagrangianModel<Biped5>);
static_assert(ctrlkit::LagrangianModel<LagrangianSystem<Biped5Energies>>);
static_assert(ctrlkit::LagrangianModelFor<Biped5, Dual<double, 10>>);

// The reference values are double evaluations of sympy expressions (D, H, G: a few ulps; q'' from a
// numpy solve with cond(D) ~ 1e2: ~1e-14 relative). 1e-12 relative to max(1, |entry|) leaves margin
// for ctrlkit's different operation order (addition theorems, Cholesky) without hiding any typo,
// which changes entries at the 1e-2 level.
constexpr double ref_tol = 1e-12;

Vec5 v5(const double (&a)[5]) { return Eigen::Map<const Vec5>(a); }
Mat5 m5(const double (&a)[5][5]) {
  return Eigen::Map<const Eigen::Matrix<double, 5, 5, Eigen::RowMajor>>(&a[0][0]);
}

TEST(Biped5, ParametersDefaultToThePapersValues) {
  const ctrlkit::models::Biped5Params p;
  const ref::Params r;
  EXPECT_EQ(p.m1, r.M1);
  EXPECT_EQ(p.m2, r.M2);
  EXPECT_EQ(p.m3, r.M3);
  EXPECT_EQ(p.m4, r.M4);
  EXPECT_EQ(p.m5, r.M5);
  EXPECT_EQ(p.l1, r.L1);
  EXPECT_EQ(p.l2, r.L2);
  EXPECT_EQ(p.l4, r.L4);
  EXPECT_EQ(p.l5, r.L5);
  EXPECT_EQ(p.d1, r.D1);
  EXPECT_EQ(p.d2, r.D2);
  EXPECT_EQ(p.d3, r.D3);
  EXPECT_EQ(p.d4, r.D4);
  EXPECT_EQ(p.d5, r.D5);
  EXPECT_EQ(p.i1, r.I1);
  EXPECT_EQ(p.i2, r.I2);
  EXPECT_EQ(p.i3, r.I3);
  EXPECT_EQ(p.i4, r.I4);
  EXPECT_EQ(p.i5, r.I5);
  EXPECT_EQ(p.g, r.G);
}

TEST(Biped5, CoefficientsMatchReference) {
  const Biped5 biped;
  const ctrlkit::models::Biped5Coefficients& c = biped.coefficients();
  const ref::Coefficients r;
  // Products of the exact decimal parameters: a few ulps of values up to 350.
  const double t = 1e-13;
  EXPECT_NEAR(c.d11, r.d11, t);
  EXPECT_NEAR(c.d22, r.d22, t);
  EXPECT_NEAR(c.d33, r.d33, t);
  EXPECT_NEAR(c.d44, r.d44, t);
  EXPECT_NEAR(c.d55, r.d55, t);
  EXPECT_NEAR(c.a12, r.a12, t);
  EXPECT_NEAR(c.a13, r.a13, t);
  EXPECT_NEAR(c.a14, r.a14, t);
  EXPECT_NEAR(c.a15, r.a15, t);
  EXPECT_NEAR(c.a23, r.a23, t);
  EXPECT_NEAR(c.a24, r.a24, t);
  EXPECT_NEAR(c.a25, r.a25, t);
  EXPECT_NEAR(c.a45, r.a45, t);
  EXPECT_NEAR(c.g1, r.g1, 1e-12);
  EXPECT_NEAR(c.g2, r.g2, 1e-12);
  EXPECT_NEAR(c.g3, r.g3, 1e-12);
  EXPECT_NEAR(c.g4, r.g4, 1e-12);
  EXPECT_NEAR(c.g5, r.g5, 1e-12);
}

TEST(Biped5, ClosedFormMatchesReferenceStates) {
  const Biped5 biped;
  for (const ref::Case& c : ref::cases) {
    const Vec5 q = v5(c.q), qd = v5(c.qd), tau = v5(c.tau);
    EXPECT_TRUE(near_rel(biped.mass_matrix(q), m5(c.D), ref_tol));
    EXPECT_TRUE(near_rel(biped.velocity_coefficients(q), m5(c.Hjj), ref_tol));
    EXPECT_TRUE(near_rel(biped.velocity_terms(q, qd), v5(c.H), ref_tol));
    EXPECT_TRUE(near_rel(biped.gravity(q), v5(c.G), ref_tol));
    EXPECT_TRUE(near_rel(ctrlkit::models::forward_dynamics(biped, q, qd, tau), v5(c.qdd), ref_tol));
    EXPECT_NEAR(biped.mass_matrix(q).determinant(), c.det_D, ref_tol * c.det_D);
    EXPECT_TRUE(near_rel(biped.mass_matrix(q).inverse().eval(), m5(c.D_inv), ref_tol));
    EXPECT_TRUE(
        near_rel(ctrlkit::models::forward_dynamics(biped, q, qd, Vec5::Zero().eval()), v5(c.Lf2h), ref_tol));
  }
}

TEST(Biped5, GenericLagrangianMatchesReferenceStates) {
  const LagrangianSystem<Biped5Energies> generic;
  for (const ref::Case& c : ref::cases) {
    const Vec5 q = v5(c.q), qd = v5(c.qd), tau = v5(c.tau);
    EXPECT_TRUE(near_rel(generic.mass_matrix(q), m5(c.D), ref_tol));
    EXPECT_TRUE(near_rel(generic.velocity_terms(q, qd), v5(c.H), ref_tol));
    EXPECT_TRUE(near_rel(generic.gravity(q), v5(c.G), ref_tol));
    EXPECT_TRUE(near_rel(ctrlkit::models::forward_dynamics(generic, q, qd, tau), v5(c.qdd), ref_tol));
  }
}

// Negative test: the literal (A84), which uses H533 (= 0) instead of H522 for the θ2'² term of H5,
// is what the reference's H_printed_A84_literal holds, and it differs from ctrlkit's H5.
TEST(Biped5, PrintedA84TypoDiffersFromCorrectedH5) {
  const Biped5 biped;
  for (const ref::Case& c : ref::cases) {
    const Vec5 q = v5(c.q), qd = v5(c.qd);
    const Mat5 Hjj = biped.velocity_coefficients(q);
    // (A84) as printed: H5 = H511 θ1'² + H533 θ2'² + H533 θ3'² + H544 θ4'²
    const double h5_printed = Hjj(4, 0) * qd(0) * qd(0) + Hjj(4, 2) * qd(1) * qd(1) +
                              Hjj(4, 2) * qd(2) * qd(2) + Hjj(4, 3) * qd(3) * qd(3);
    EXPECT_NEAR(h5_printed, c.H_a84_literal[4], ref_tol * std::max(1.0, std::abs(c.H_a84_literal[4])));
    const Vec5 H = biped.velocity_terms(q, qd);
    // The two differ by H522 θ2'² (2.5e-4 to 0.15 at the reference states), far above the 1e-12
    // agreement of two correct derivations: the reference tolerance would catch the typo.
    EXPECT_GT(std::abs(H(4) - c.H_a84_literal[4]), 1e-6);
    EXPECT_NEAR(H(4) - h5_printed, Hjj(4, 1) * qd(1) * qd(1), 1e-12);
  }
}

// Closed form vs generic AD: two derivations of the same quantities, compared at random states.
// Both evaluate the same trigonometric functions; the generic path sums about 50 products in another
// order, so agreement is at the 1e-15 level and 1e-12 relative is a safe bound.
TEST(Biped5, ClosedFormAgreesWithGenericLagrangianAtRandomStates) {
  const Biped5 closed;
  const LagrangianSystem<Biped5Energies> generic;
  auto gen = ctrlkit::testing::rng(7);
  for (int k = 0; k < 50; ++k) {
    const Vec5 q = ctrlkit::testing::uniform_vector<5>(gen, -M_PI, M_PI);
    const Vec5 qd = ctrlkit::testing::uniform_vector<5>(gen, -5, 5);
    const Vec5 tau = ctrlkit::testing::uniform_vector<5>(gen, -100, 100);
    EXPECT_TRUE(near_rel(generic.mass_matrix(q), closed.mass_matrix(q), 1e-12));
    EXPECT_TRUE(near_rel(generic.velocity_terms(q, qd), closed.velocity_terms(q, qd), 1e-12));
    EXPECT_TRUE(near_rel(generic.gravity(q), closed.gravity(q), 1e-12));
    EXPECT_TRUE(near_rel(generic.bias_forces(q, qd), closed.bias_forces(q, qd), 1e-12));
    EXPECT_TRUE(near_rel(ctrlkit::models::forward_dynamics(generic, q, qd, tau),
                         ctrlkit::models::forward_dynamics(closed, q, qd, tau), 1e-12));
  }
}

// The one-pass D(q) and H + G that forward_dynamics uses, against the generic AD derivation (an
// independent route), in double and with a plain q and dual q' (as in a Lie-derivative sweep). Both
// sides are ~1e-15 accurate; 1e-12 as in the test above.
TEST(Biped5, MassMatrixAndBiasForcesAgreeWithGenericLagrangian) {
  const Biped5 closed;
  const LagrangianSystem<Biped5Energies> generic;
  using D = Dual<double, 2>;
  auto gen = ctrlkit::testing::rng(13);
  for (int k = 0; k < 20; ++k) {
    const Vec5 q = ctrlkit::testing::uniform_vector<5>(gen, -M_PI, M_PI);
    const Vec5 qd = ctrlkit::testing::uniform_vector<5>(gen, -5, 5);
    const auto mb = closed.mass_matrix_and_bias_forces(q, qd);
    EXPECT_TRUE(near_rel(mb.mass_matrix, generic.mass_matrix(q), 1e-12));
    EXPECT_TRUE(near_rel(mb.bias_forces, generic.bias_forces(q, qd), 1e-12));

    const Vec5 dir0 = ctrlkit::testing::uniform_vector<5>(gen, -1, 1);
    const Vec5 dir1 = ctrlkit::testing::uniform_vector<5>(gen, -1, 1);
    Vector<D, 5> qda, qa;
    for (int i = 0; i < 5; ++i) {
      qda(i) = D(qd(i));
      qda(i).derivative(0) = dir0(i), qda(i).derivative(1) = dir1(i);
      qa(i) = D(q(i));
    }
    const auto mixed = closed.mass_matrix_and_bias_forces(q, qda);
    static_assert(std::is_same_v<decltype(mixed.bias_forces), Vector<D, 5>>);
    const Vector<D, 5> expected = generic.bias_forces(qa, qda);
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 2; ++j)
        EXPECT_NEAR(mixed.bias_forces(i).derivative(j), expected(i).derivative(j),
                    1e-12 * (1 + std::abs(expected(i).derivative(j))));
  }
}

// H_ijj = ∂D_ij/∂θj by AD of the closed-form D: checks the signs of (A29)–(A76) independently.
TEST(Biped5, VelocityCoefficientsAreDerivativesOfMassMatrix) {
  const Biped5 biped;
  auto gen = ctrlkit::testing::rng(11);
  using D = Dual<double, 5>;
  for (int k = 0; k < 10; ++k) {
    const Vec5 q = ctrlkit::testing::uniform_vector<5>(gen, -1.5, 1.5);
    Vector<D, 5> qa;
    for (int i = 0; i < 5; ++i) qa(i) = D(q(i), i);
    const Matrix<D, 5, 5> Da = biped.mass_matrix(qa);
    Mat5 dD;
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j) dD(i, j) = Da(i, j).derivative(j);
    EXPECT_TRUE(ctrlkit::testing::near(biped.velocity_coefficients(q), dD, 1e-13));
  }
}

// Evaluates in a Dual scalar (as a controller does), and the derivative of D along a direction
// matches a central difference.
TEST(Biped5, EvaluatesWithDualScalar) {
  const Biped5 biped;
  const Vec5 q(0.1, -0.2, 0.3, 0.25, -0.15), dir(0.3, -0.1, 0.7, 0.2, 0.5);
  Vector<Dual<double>, 5> qa;
  for (int i = 0; i < 5; ++i) qa(i) = Dual<double>(q(i)), qa(i).derivative(0) = dir(i);
  const auto bias = biped.bias_forces(qa, qa);
  const double h = ctrlkit::testing::tol::fd_step;
  const Vec5 fd = (biped.bias_forces((q + h * dir).eval(), (q + h * dir).eval()) -
                   biped.bias_forces((q - h * dir).eval(), (q - h * dir).eval())) /
                  (2 * h);
  for (int i = 0; i < 5; ++i) {
    EXPECT_DOUBLE_EQ(bias(i).value(), biped.bias_forces(q, q)(i));
    // Central differences: truncation h² f''' ~ 1e-10 and rounding eps |f| / h ~ 1e-8 for |f| ~ 100.
    EXPECT_NEAR(bias(i).derivative(0), fd(i), 1e-6);
  }
}

TEST(Biped5, ForwardDynamicsRejectsNonFiniteState) {
  const Biped5 biped;
  Vec5 q = Vec5::Zero();
  q(2) = std::nan("");
  try {
    (void)ctrlkit::models::forward_dynamics(biped, q, Vec5::Zero().eval(), Vec5::Zero().eval());
    FAIL() << "expected ctrlkit::invalid_argument";
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ctrlkit::models::forward_dynamics: q, qd and u must be finite"),
              std::string::npos);
  }
}

}  // namespace
