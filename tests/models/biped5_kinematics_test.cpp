// SPDX-License-Identifier: BSD-3-Clause
// Kinematics and energies of the biped, and the confirmation (with ctrlkit's AD) of the typos in the
// paper's intermediate formulas (A14), (A16), (A20) and (A67) listed in the reference notes.
#include <cmath>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <ctrlkit/models/biped5.hpp>
#include <ctrlkit/models/biped5_kinematics.hpp>
#include <ctrlkit/models/lagrangian.hpp>

#include "support/test_support.hpp"

namespace {

using ctrlkit::Matrix;
using ctrlkit::Vector;
using ctrlkit::ad::Dual;
using ctrlkit::models::Biped5;
using ctrlkit::models::Biped5Energies;
using ctrlkit::models::Biped5Params;
using Vec5 = Vector<double, 5>;

TEST(Biped5Kinematics, UprightPoseHasLinksStackedOnTheVertical) {
  const Biped5Params p;
  const Vec5 q = Vec5::Zero();
  const Matrix<double, 2, 6> j = ctrlkit::models::biped5_joint_positions(p, q);
  const Matrix<double, 2, 5> c = ctrlkit::models::biped5_com_positions(p, q);
  EXPECT_TRUE(j.row(0).isZero(0.0));
  EXPECT_TRUE(c.row(0).isZero(0.0));
  const double hip = p.l1 + p.l2;
  EXPECT_DOUBLE_EQ(j(1, 2), hip);
  EXPECT_DOUBLE_EQ(j(1, 3), hip + p.l3);
  EXPECT_DOUBLE_EQ(j(1, 5), hip - p.l4 - p.l5);  // the swing foot hangs below the hip
  EXPECT_DOUBLE_EQ(c(1, 3), hip - (p.l4 - p.d4));
}

TEST(Biped5Kinematics, CentresOfMassLieOnTheirLinks) {
  const Biped5Params p;
  auto gen = ctrlkit::testing::rng(5);
  const double len[5] = {p.l1, p.l2, p.l3, p.l4, p.l5};
  // Link i runs from joint lo[i] to hi[i]; its c.o.m. is d_i from the lower end.
  const int lo[5] = {0, 1, 2, 4, 5}, hi[5] = {1, 2, 3, 2, 4};
  const double d[5] = {p.d1, p.d2, p.d3, p.d4, p.d5};
  for (int k = 0; k < 20; ++k) {
    const Vec5 q = ctrlkit::testing::uniform_vector<5>(gen, -M_PI, M_PI);
    const Matrix<double, 2, 6> j = ctrlkit::models::biped5_joint_positions(p, q);
    const Matrix<double, 2, 5> c = ctrlkit::models::biped5_com_positions(p, q);
    for (int i = 0; i < 5; ++i) {
      const Eigen::Vector2d a = j.col(lo[i]), b = j.col(hi[i]);
      EXPECT_NEAR((b - a).norm(), len[i], 1e-15);
      if (i == 2) {
        // The torso's c.o.m. is d3 along the torso direction from the hip.
        EXPECT_NEAR((c.col(2) - a).norm(), d[2], 1e-15);
        EXPECT_NEAR((c.col(2) - a).dot(b - a), d[2] * len[2], 1e-15);
      } else {
        EXPECT_TRUE(ctrlkit::testing::near(c.col(i), (a + d[i] / len[i] * (b - a)).eval(), 1e-15))
            << "link " << i + 1;
      }
    }
  }
}

TEST(Biped5Kinematics, KineticEnergyIsQuadraticFormOfClosedFormMassMatrix) {
  const Biped5 biped;
  const Biped5Energies e;
  auto gen = ctrlkit::testing::rng(9);
  for (int k = 0; k < 20; ++k) {
    const Vec5 q = ctrlkit::testing::uniform_vector<5>(gen, -M_PI, M_PI);
    const Vec5 qd = ctrlkit::testing::uniform_vector<5>(gen, -3, 3);
    const double t = e.kinetic(q, qd);
    EXPECT_NEAR(t, 0.5 * qd.dot(biped.mass_matrix(q) * qd), 1e-12 * std::max(1.0, t));
  }
}

// (A14) and (A16) carry wrong labels (d/dθ2 for G3, "G3" for ∂V/∂θ5), but their right-hand sides
// are ∂V/∂θ3 and ∂V/∂θ5: checked by AD of the potential (A11) built from (A1)–(A10).
TEST(Biped5PaperTypos, GravityFormulasA14A16AreDerivativesWrtTheta3AndTheta5) {
  const Biped5Energies e;
  const Biped5Params& p = e.kinematics.params;
  const Vec5 q(0.3, -0.2, 0.5, 0.4, -0.6);
  using D = Dual<double, 5>;
  Vector<D, 5> qa;
  for (int i = 0; i < 5; ++i) qa(i) = D(q(i), i);
  const D v = e.potential(qa);
  EXPECT_NEAR(v.derivative(2), -p.g * std::sin(q(2)) * p.m3 * p.d3, 1e-13);          // (A14)
  EXPECT_NEAR(v.derivative(4), p.g * std::sin(q(4)) * p.m5 * (p.l5 - p.d5), 1e-13);  // (A16)
}

// Kinetic energy of link i alone, from the c.o.m. velocities (AD of (A1)–(A10) along q').
double link_kinetic_energy(const Biped5Params& p, const Vec5& q, const Vec5& qd, int i) {
  Vector<Dual<double>, 5> qa;
  for (int k = 0; k < 5; ++k) qa(k) = Dual<double>(q(k)), qa(k).derivative(0) = qd(k);
  const Matrix<Dual<double>, 2, 5> c = ctrlkit::models::biped5_com_positions(p, qa);
  const double m[5] = {p.m1, p.m2, p.m3, p.m4, p.m5}, in[5] = {p.i1, p.i2, p.i3, p.i4, p.i5};
  const double vx = c(0, i).derivative(0), vy = c(1, i).derivative(0);
  return 0.5 * m[i] * (vx * vx + vy * vy) + 0.5 * in[i] * qd(i) * qd(i);
}

// (A20): K4 prints "L2 (θ2')²" for L2² (θ2')² and cos(θ2 − θ4) for cos(θ2 + θ4); K5 has the same
// L2 error and lacks ½ M5 L4² θ4'². The corrected formulas match the kinematics to rounding; the
// printed ones do not (differences of order 1 J at this state).
TEST(Biped5PaperTypos, KineticEnergiesK4K5AsPrintedDifferFromKinematics) {
  const Biped5Params p;
  const Vec5 q(0.3, -0.2, 0.5, 0.4, -0.6), w(1.1, -0.9, 0.7, 1.3, -1.2);
  const double c12 = std::cos(q(0) - q(1)), c14 = std::cos(q(0) + q(3)), c24p = std::cos(q(1) + q(3)),
               c24m = std::cos(q(1) - q(3)), c15 = std::cos(q(0) + q(4)), c25 = std::cos(q(1) + q(4)),
               c45 = std::cos(q(3) - q(4));
  const double l4c = p.l4 - p.d4, l5c = p.l5 - p.d5;
  auto k4 = [&](double l2_sq, double c24) {
    return 0.5 * (p.m4 * l4c * l4c + p.i4) * w(3) * w(3) +
           0.5 * p.m4 *
               (p.l1 * p.l1 * w(0) * w(0) + l2_sq * w(1) * w(1) + 2 * p.l1 * p.l2 * c12 * w(0) * w(1) +
                2 * p.l1 * l4c * c14 * w(0) * w(3) + 2 * p.l2 * l4c * c24 * w(1) * w(3));
  };
  auto k5 = [&](double l2_sq, double l4_sq) {
    return 0.5 * (p.m5 * l5c * l5c + p.i5) * w(4) * w(4) +
           0.5 * p.m5 *
               (p.l1 * p.l1 * w(0) * w(0) + l2_sq * w(1) * w(1) + l4_sq * w(3) * w(3) +
                2 * p.l1 * p.l2 * c12 * w(0) * w(1) + 2 * p.l1 * p.l4 * c14 * w(0) * w(3) +
                2 * p.l2 * p.l4 * c24p * w(1) * w(3) + 2 * p.l1 * l5c * c15 * w(0) * w(4) +
                2 * p.l2 * l5c * c25 * w(1) * w(4) + 2 * p.l4 * l5c * c45 * w(3) * w(4));
  };
  const double t4 = link_kinetic_energy(p, q, w, 3), t5 = link_kinetic_energy(p, q, w, 4);
  EXPECT_NEAR(k4(p.l2 * p.l2, c24p), t4, 1e-13);  // corrected
  EXPECT_NEAR(k5(p.l2 * p.l2, p.l4 * p.l4), t5, 1e-13);
  EXPECT_GT(std::abs(k4(p.l2, c24m) - t4), 0.1);  // as printed
  EXPECT_GT(std::abs(k5(p.l2, 0.0) - t5), 0.1);
}

// (A67): d/dt(∂T/∂θ5') = Σ D5j θj'' + r5 with r5 = ((∂²T/∂q'∂q) q')_5. With only θ4', θ5' non-zero,
// r5 = H544 θ4'² + a45 sin(θ4 − θ5) θ4' θ5' (the paper prints −); with only θ2', θ5',
// r5 = H522 θ2'² − a25 sin(θ2 + θ5) θ2' θ5' (the paper's sign is lost at a line break).
double r5(const Biped5Energies& e, const Vec5& q, const Vec5& qd) {
  using Inner = Dual<double, 1>;  // q(s) = q + s q'
  using Outer = Dual<Inner, 5>;   // ∂/∂q'
  Vector<Outer, 5> qa, qda;
  for (int i = 0; i < 5; ++i) {
    Inner qi(q(i));
    qi.derivative(0) = qd(i);
    qa(i) = Outer(qi);
    qda(i) = Outer(Inner(qd(i)), i);
  }
  return e.kinetic(qa, qda).derivative(4).derivative(0);
}

TEST(Biped5PaperTypos, A67CrossTermSigns) {
  const Biped5Energies e;
  const Biped5 biped;
  const auto& k = biped.coefficients();
  const Vec5 q(0.3, -0.2, 0.5, 0.4, -0.6);
  const auto Hjj = biped.velocity_coefficients(q);
  {
    const Vec5 qd(0, 0, 0, 1.3, -1.2);
    const double square = Hjj(4, 3) * qd(3) * qd(3), cross = k.a45 * std::sin(q(3) - q(4)) * qd(3) * qd(4);
    EXPECT_NEAR(r5(e, q, qd), square + cross, 1e-13);
    EXPECT_GT(std::abs(r5(e, q, qd) - (square - cross)), 0.1);  // the printed sign
  }
  {
    const Vec5 qd(0, 0.9, 0, 0, -1.2);
    const double square = Hjj(4, 1) * qd(1) * qd(1), cross = k.a25 * std::sin(q(1) + q(4)) * qd(1) * qd(4);
    EXPECT_NEAR(r5(e, q, qd), square - cross, 1e-13);
    EXPECT_GT(std::abs(r5(e, q, qd) - (square + cross)), 0.05);
  }
}

// The θi' θj' products cancel in H (so H_i = Σ_j H_ijj θj'² is complete): the AD velocity terms of
// the generic derivation are a quadratic form without cross terms, checked by polarisation.
TEST(Biped5PaperTypos, NoCrossProductsInVelocityTerms) {
  const ctrlkit::models::LagrangianSystem<Biped5Energies> generic;
  const Vec5 q(0.3, -0.2, 0.5, 0.4, -0.6);
  for (int a = 0; a < 5; ++a)
    for (int b = a + 1; b < 5; ++b) {
      const Vec5 ea = Vec5::Unit(a), eb = Vec5::Unit(b);
      const Vec5 cross = generic.velocity_terms(q, (ea + eb).eval()) - generic.velocity_terms(q, ea) -
                         generic.velocity_terms(q, eb);
      EXPECT_TRUE(cross.isZero(1e-13)) << "pair " << a + 1 << ", " << b + 1 << ": " << cross.transpose();
    }
}

}  // namespace
