// SPDX-License-Identifier: BSD-3-Clause
// Properties every correct mechanical model has, checked on the closed-form biped, the biped derived
// by AD from its energies, and the two-link arm: M = Mᵀ ≻ 0, M' − 2C skew-symmetric, C q' = h,
// energy conservation without inputs, inverse dynamics inverting forward dynamics.
#include <array>
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <ctrlkit/models/biped5.hpp>
#include <ctrlkit/models/biped5_kinematics.hpp>
#include <ctrlkit/models/concepts.hpp>
#include <ctrlkit/models/lagrangian.hpp>
#include <ctrlkit/models/two_link_arm.hpp>

#include "support/test_support.hpp"

namespace {

using ctrlkit::Matrix;
using ctrlkit::Vector;
using ctrlkit::ad::Dual;
using ctrlkit::models::Biped5;
using ctrlkit::models::Biped5Energies;
using ctrlkit::models::LagrangianSystem;
using ctrlkit::models::TwoLinkArm;

// ---- helpers ------------------------------------------------------------------------------------

// ∂M/∂q_k for every k, by AD of the model's mass matrix.
template <class Model>
std::array<Matrix<double, Model::dof, Model::dof>, Model::dof> mass_matrix_partials(
    const Model& model, const Vector<double, Model::dof>& q) {
  constexpr int n = Model::dof;
  using D = Dual<double, n>;
  Vector<D, n> qa;
  for (int i = 0; i < n; ++i) qa(i) = D(q(i), i);
  const Matrix<D, n, n> Ma = model.mass_matrix(qa);
  std::array<Matrix<double, n, n>, n> dM;
  for (int k = 0; k < n; ++k)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) dM[k](i, j) = Ma(i, j).derivative(k);
  return dM;
}

// The Coriolis matrix from the Christoffel symbols of the first kind:
// C_kj = Σ_i c_ijk q'_i, c_ijk = ½ (∂M_kj/∂q_i + ∂M_ki/∂q_j − ∂M_ij/∂q_k).
template <class Model>
Matrix<double, Model::dof, Model::dof> christoffel_coriolis(const Model& model,
                                                            const Vector<double, Model::dof>& q,
                                                            const Vector<double, Model::dof>& qd) {
  constexpr int n = Model::dof;
  const auto dM = mass_matrix_partials(model, q);
  Matrix<double, n, n> C = Matrix<double, n, n>::Zero();
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) C(k, j) += 0.5 * (dM[i](k, j) + dM[j](k, i) - dM[k](i, j)) * qd(i);
  return C;
}

// M'(q, q') = d/dt M(q(t)) = derivative of M along the direction q', by a one-direction dual.
template <class Model>
Matrix<double, Model::dof, Model::dof> mass_matrix_rate(const Model& model,
                                                        const Vector<double, Model::dof>& q,
                                                        const Vector<double, Model::dof>& qd) {
  constexpr int n = Model::dof;
  Vector<Dual<double>, n> qa;
  for (int i = 0; i < n; ++i) qa(i) = Dual<double>(q(i)), qa(i).derivative(0) = qd(i);
  const Matrix<Dual<double>, n, n> Ma = model.mass_matrix(qa);
  Matrix<double, n, n> Md;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) Md(i, j) = Ma(i, j).derivative(0);
  return Md;
}

// ---- typed over the models ----------------------------------------------------------------------

template <class Model>
class MechanicalModel : public ::testing::Test {
 protected:
  using Vec = Vector<double, Model::dof>;
  Model model{};
  std::mt19937_64 gen = ctrlkit::testing::rng(20261213);
  Vec random_q() { return ctrlkit::testing::uniform_vector<Model::dof>(gen, -M_PI, M_PI); }
  Vec random_qd() { return ctrlkit::testing::uniform_vector<Model::dof>(gen, -3, 3); }
};

using Models = ::testing::Types<Biped5, LagrangianSystem<Biped5Energies>, TwoLinkArm>;
TYPED_TEST_SUITE(MechanicalModel, Models);

TYPED_TEST(MechanicalModel, SatisfiesLagrangianModelConcept) {
  static_assert(ctrlkit::LagrangianModel<TypeParam>);
  static_assert(ctrlkit::LagrangianModelFor<TypeParam, Dual<double, 4>>);
}

TYPED_TEST(MechanicalModel, MassMatrixIsSymmetricPositiveDefinite) {
  constexpr int n = TypeParam::dof;
  for (int k = 0; k < 100; ++k) {
    const Matrix<double, n, n> M = this->model.mass_matrix(this->random_q());
    // The AD Hessian is symmetric only up to rounding of the two mixed-derivative orders.
    EXPECT_TRUE(ctrlkit::testing::near(M, M.transpose(), 1e-13));
    // Dynamic size: one solver for the three models, not one instantiation per size (seconds each).
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Eigen::MatrixXd(M), Eigen::EigenvaluesOnly);
    // Smallest eigenvalue: biped ~0.07 kg m², arm ~0.005 kg m²; far from zero at every state.
    EXPECT_GT(es.eigenvalues().minCoeff(), 1e-3);
  }
}

TYPED_TEST(MechanicalModel, MassMatrixRateMinusTwoCoriolisIsSkewSymmetric) {
  constexpr int n = TypeParam::dof;
  for (int k = 0; k < 30; ++k) {
    const auto q = this->random_q();
    const auto qd = this->random_qd();
    const Matrix<double, n, n> C = christoffel_coriolis(this->model, q, qd);
    const Matrix<double, n, n> N = mass_matrix_rate(this->model, q, qd) - 2 * C;
    // Exact identity M' = C + Cᵀ; entries are sums of ~25 products of size ~10: 1e-12 absolute.
    EXPECT_TRUE(ctrlkit::testing::near(N, (-N.transpose()).eval(), 1e-12));
    // And the Christoffel form reproduces the velocity terms: C q' = h (bias without gravity/friction).
    const Vector<double, n> zero = Vector<double, n>::Zero();
    const Vector<double, n> h = this->model.bias_forces(q, qd) - this->model.bias_forces(q, zero);
    // For the arm, bias includes friction −(−b q'), zero here by the default b = 0.
    EXPECT_TRUE(ctrlkit::testing::near_rel((C * qd).eval(), h, 1e-12));
  }
}

TYPED_TEST(MechanicalModel, InverseDynamicsInvertsForwardDynamics) {
  constexpr int n = TypeParam::dof;
  for (int k = 0; k < 100; ++k) {
    const auto q = this->random_q();
    const auto qd = this->random_qd();
    const Vector<double, n> tau = ctrlkit::testing::uniform_vector<n>(this->gen, -50, 50);
    const Vector<double, n> qdd = ctrlkit::models::forward_dynamics(this->model, q, qd, tau);
    const Vector<double, n> back = ctrlkit::models::inverse_dynamics(this->model, q, qd, qdd);
    // cond(M) <= ~1e3 and |tau| ~ 50: the solve loses ~1e-13 * 50 * 1e3 at worst, below 1e-10.
    EXPECT_TRUE(ctrlkit::testing::near(back, tau, 1e-10));
  }
}

// ---- energy conservation --------------------------------------------------------------------------

// Classical fixed-step RK4 on (q, q') with u = 0, integrating `model` and measuring the energy of
// `energies` (a LagrangianSystem of the same mechanism).
struct EnergyDrift {
  double drift = 0;        // max |E(t) − E(0)| [J]
  double max_kinetic = 0;  // max T(t) [J]: the scale of the energy exchanged, independent of V's datum
};
template <class Model, class Energies>
EnergyDrift rk4_energy_drift(const Model& model, const Energies& energies, Vector<double, Model::dof> q,
                             Vector<double, Model::dof> qd, double t_end, double h) {
  constexpr int n = Model::dof;
  using Vec = Vector<double, n>;
  const Vector<double, Model::input_dim> u = Vector<double, Model::input_dim>::Zero();
  auto acc = [&](const Vec& qq, const Vec& vv) {
    return ctrlkit::models::forward_dynamics(model, qq, vv, u);
  };
  const double e0 = energies.total_energy(q, qd);
  EnergyDrift r;
  const int steps = static_cast<int>(std::lround(t_end / h));
  for (int s = 0; s < steps; ++s) {
    const Vec k1q = qd, k1v = acc(q, qd);
    const Vec k2q = qd + 0.5 * h * k1v, k2v = acc(q + 0.5 * h * k1q, k2q);
    const Vec k3q = qd + 0.5 * h * k2v, k3v = acc(q + 0.5 * h * k2q, k3q);
    const Vec k4q = qd + h * k3v, k4v = acc(q + h * k3q, k4q);
    q += h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
    qd += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    r.drift = std::max(r.drift, std::abs(energies.total_energy(q, qd) - e0));
    r.max_kinetic = std::max(r.max_kinetic, energies.kinetic_energy(q, qd));
  }
  return r;
}

// The closed-form dynamics conserve the energy built from the kinematics (a check of D, H and G
// together against T and V). Start: hanging from the stance foot (links 1–3 near θ = π, swing leg
// down) with 0.3–1 rad/s; the chain swings through large angles and reaches |q'| ≈ 9 rad/s and
// T ≈ 23 J. (Starting upright, the unactuated chain falls and whips its light swing shank to ~90 rad/s,
// which only measures how small a step RK4 needs for that.)
// Drift is measured against max T, not E(0): E(0) depends on the datum of V (here ~ −780 J) and
// dividing by it would flatter the result 30x. Step h = 2.5e-4 s: RK4's error is O(h⁴ |q'|⁴) per
// unit time; measured 1.5e-9 of max T (4.4e-8 at h = 5e-4, 1.3e-6 at 1e-3), so 1e-8 holds with a
// 6x margin. The ratio between the drifts at h and 2h (~29, 4th order: 16–32) shows it is
// integration error, not a modelling error (which would not shrink with h).
TEST(Biped5Energy, ConservedWithoutTorquesOverFiveSeconds) {
  const Biped5 biped;
  const LagrangianSystem<Biped5Energies> energies;
  const Vector<double, 5> q0(M_PI + 0.3, M_PI - 0.2, M_PI + 0.1, 0.2, -0.1), qd0(0.5, -0.4, 0.3, 1.0, -0.8);
  const EnergyDrift fine = rk4_energy_drift(biped, energies, q0, qd0, 5.0, 2.5e-4);
  EXPECT_LT(fine.drift / fine.max_kinetic, 1e-8)
      << "drift " << fine.drift << " J, max T " << fine.max_kinetic;
  const EnergyDrift coarse = rk4_energy_drift(biped, energies, q0, qd0, 5.0, 5e-4);
  EXPECT_GT(coarse.drift / fine.drift, 8.0) << "coarse " << coarse.drift << ", fine " << fine.drift;
}

// Same for the arm derived by AD (its dynamics and energies come from the same T and V, so this
// checks the Euler–Lagrange derivation itself). h = 5e-4 s: measured drift 5e-10 of max T (7e-9 at 1e-3).
TEST(TwoLinkArmEnergy, ConservedWithoutTorquesOrFriction) {
  const TwoLinkArm arm;
  const Vector<double, 2> q0(0.3, 1.2), qd0(1.0, -2.0);
  const EnergyDrift r = rk4_energy_drift(arm, arm, q0, qd0, 5.0, 5e-4);
  EXPECT_LT(r.drift / r.max_kinetic, 1e-8) << "drift " << r.drift << " J, max T " << r.max_kinetic;
}

TEST(TwoLinkArmEnergy, FrictionDissipatesAtRateMinusQdTransposeBQd) {
  ctrlkit::models::TwoLinkArmParams p;
  p.b1 = 0.3, p.b2 = 0.2;
  const TwoLinkArm arm(ctrlkit::models::TwoLinkArmEnergies{p});
  const Vector<double, 2> q(0.3, 1.2), qd(1.0, -2.0);
  // dE/dt = ∂E/∂q q' + ∂E/∂q' q'' = q'ᵀ Q = −(b1 q1'² + b2 q2'²), with q'' from forward dynamics.
  const Vector<double, 2> qdd =
      ctrlkit::models::forward_dynamics(arm, q, qd, Vector<double, 2>::Zero().eval());
  Vector<Dual<double>, 2> qa, qda;
  for (int i = 0; i < 2; ++i) {
    qa(i) = Dual<double>(q(i)), qa(i).derivative(0) = qd(i);
    qda(i) = Dual<double>(qd(i)), qda(i).derivative(0) = qdd(i);
  }
  const double rate = arm.total_energy(qa, qda).derivative(0);
  EXPECT_NEAR(rate, -(p.b1 * qd(0) * qd(0) + p.b2 * qd(1) * qd(1)), 1e-12);
}

// ---- errors and custom energies -----------------------------------------------------------------

// A user's own mechanism, as the docs show it: a pendulum on a cart (x, φ) with a force on the cart.
struct CartPendulum {
  static constexpr int dof = 2, input_dim = 1;
  double mc = 1.0, mp = 0.2, l = 0.5, g = 9.81;

  template <class S>
  S kinetic(const Vector<S, 2>& q, const Vector<S, 2>& qd) const {
    using std::cos;
    const S c = cos(q(1));
    return 0.5 * (mc + mp) * qd(0) * qd(0) + mp * l * c * qd(0) * qd(1) + 0.5 * mp * l * l * qd(1) * qd(1);
  }
  template <class S>
  S potential(const Vector<S, 2>& q) const {
    using std::cos;
    return mp * g * l * cos(q(1));
  }
  Matrix<double, 2, 1> input_map() const { return Matrix<double, 2, 1>(1.0, 0.0); }
};

TEST(LagrangianSystem, DerivesCartPendulumFromEnergies) {
  const LagrangianSystem<CartPendulum> cart;
  static_assert(ctrlkit::LagrangianModel<LagrangianSystem<CartPendulum>>);
  const Vector<double, 2> q(0.4, 0.7), qd(-0.3, 1.1);
  const double c = std::cos(q(1)), s = std::sin(q(1));
  const CartPendulum& p = cart.energies();
  Matrix<double, 2, 2> M;
  M << p.mc + p.mp, p.mp * p.l * c, p.mp * p.l * c, p.mp * p.l * p.l;
  // Textbook: h = (−mp l sin φ φ'², 0), G = (0, −mp g l sin φ) for φ measured from the upward vertical.
  const Vector<double, 2> bias(-p.mp * p.l * s * qd(1) * qd(1), -p.mp * p.g * p.l * s);
  EXPECT_TRUE(ctrlkit::testing::near(cart.mass_matrix(q), M, 1e-14));
  EXPECT_TRUE(ctrlkit::testing::near(cart.bias_forces(q, qd), bias, 1e-14));
  EXPECT_TRUE(ctrlkit::testing::near(cart.input_map(), Matrix<double, 2, 1>(1.0, 0.0), 0.0));
  const Vector<double, 1> f(2.0);
  const Vector<double, 2> qdd = ctrlkit::models::forward_dynamics(cart, q, qd, f);
  EXPECT_TRUE(ctrlkit::testing::near((M * qdd + bias).eval(), (cart.input_map() * f).eval(), 1e-13));
}

// A "mass matrix" that is not positive definite (negative kinetic energy) is a broken model.
struct NegativeMass {
  static constexpr int dof = 1, input_dim = 1;
  template <class S>
  S kinetic(const Vector<S, 1>&, const Vector<S, 1>& qd) const {
    return -0.5 * qd(0) * qd(0);
  }
  template <class S>
  S potential(const Vector<S, 1>& q) const {
    return 0.5 * q(0) * q(0);
  }
};

TEST(LagrangianSystem, ForwardDynamicsRejectsIndefiniteMassMatrix) {
  const LagrangianSystem<NegativeMass> bad;
  const Vector<double, 1> z(0.0);
  try {
    (void)ctrlkit::models::forward_dynamics(bad, z, z, z);
    FAIL() << "expected ctrlkit::invalid_argument";
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "ctrlkit::models::forward_dynamics: the mass matrix is not positive definite"),
              std::string::npos);
  }
}

struct NotEnergies {
  static constexpr int dof = 1, input_dim = 1;
  double kinetic(double) const { return 0; }
};
static_assert(!ctrlkit::models::LagrangianEnergies<NotEnergies>);
static_assert(ctrlkit::models::LagrangianEnergies<Biped5Energies>);

// The generic model can itself be differentiated: M(q) evaluated with a dual scalar gives ∂M/∂q
// that matches the closed form's ∂D/∂q (derivative of a derivative, three nested levels).
TEST(LagrangianSystem, DifferentiableAgainThroughDualScalar) {
  const LagrangianSystem<Biped5Energies> generic;
  const Biped5 closed;
  const Vector<double, 5> q(0.2, -0.3, 0.1, 0.4, -0.2);
  const auto a = mass_matrix_partials(generic, q);
  const auto b = mass_matrix_partials(closed, q);
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(ctrlkit::testing::near(a[k], b[k], 1e-12)) << "k = " << k;
}

}  // namespace
