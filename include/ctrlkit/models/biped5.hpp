// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// The planar five-link human biped robot (FLHBR) in closed form: D(q) q'' + H(q, q') + G(q) = tau,
/// Appendix A of the biped paper as corrected by an independent derivation (see docs/biped-model.md).

#include <utility>

#include <Eigen/Core>

#include <ctrlkit/core/concepts.hpp>
#include <ctrlkit/core/math.hpp>
#include <ctrlkit/core/types.hpp>
#include <ctrlkit/models/concepts.hpp>
#include <ctrlkit/models/detail/biped5_trig.hpp>
#include <ctrlkit/models/mass_matrix_and_bias.hpp>

namespace ctrlkit::models {

/// Physical parameters of the five-link biped, in SI units; the defaults are the paper's values
/// (Section 2 and Appendix A). Link 1: stance shank, 2: stance thigh, 3: torso, 4: swing thigh,
/// 5: swing shank. `d_i` is the distance of link i's centre of mass from its lower joint (so links
/// 4 and 5, which hang below the hip, have theirs at `l_i − d_i` from their upper joint).
/// The paper gives no torso length `l3`: it enters neither the dynamics nor the centre-of-mass
/// positions, only the drawn head point of the kinematics (default 2 `d3`).
struct Biped5Params {
  double m1 = 4.55;   ///< mass of link 1 [kg]
  double m2 = 7.63;   ///< mass of link 2 [kg]
  double m3 = 49.0;   ///< mass of link 3 [kg]
  double m4 = 7.63;   ///< mass of link 4 [kg]
  double m5 = 4.55;   ///< mass of link 5 [kg]
  double l1 = 0.502;  ///< length of link 1 [m]
  double l2 = 0.431;  ///< length of link 2 [m]
  double l3 =
      0.56;  ///< torso length [m]: not in the paper and used only for the head point of the kinematics
  double l4 = 0.431;  ///< length of link 4 [m]
  double l5 = 0.502;  ///< length of link 5 [m]
  double d1 = 0.247;  ///< distance of link 1's centre of mass from its lower joint [m]
  double d2 = 0.247;  ///< distance of link 2's centre of mass from its lower joint [m]
  double d3 = 0.28;   ///< distance of link 3's centre of mass from its lower joint [m]
  double d4 = 0.247;  ///< distance of link 4's centre of mass from its lower joint [m]
  double d5 = 0.247;  ///< distance of link 5's centre of mass from its lower joint [m]
  double i1 = 0.105;  ///< moment of inertia of link 1 about its centre of mass [kg m²]
  double i2 = 0.089;  ///< moment of inertia of link 2 about its centre of mass [kg m²]
  double i3 = 2.35;   ///< moment of inertia of link 3 about its centre of mass [kg m²]
  double i4 = 0.089;  ///< moment of inertia of link 4 about its centre of mass [kg m²]
  double i5 = 0.105;  ///< moment of inertia of link 5 about its centre of mass [kg m²]
  double g = 9.8;     ///< acceleration of gravity [m/s²]
};

/// The constant coefficients of the closed form: `D_ii = dii`, `D_ij = aij cos(θi ∓ θj)`,
/// `G_i = gi sin θi` (Appendix A, (A12)–(A16), (A24)–(A72)).
struct Biped5Coefficients {
  double d11 = 0;  ///< D11 [kg m²]
  double d22 = 0;  ///< D22 [kg m²]
  double d33 = 0;  ///< D33 [kg m²]
  double d44 = 0;  ///< D44 [kg m²]
  double d55 = 0;  ///< D55 [kg m²]
  double a12 = 0;  ///< amplitude of D12 [kg m²]
  double a13 = 0;  ///< amplitude of D13 [kg m²]
  double a14 = 0;  ///< amplitude of D14 [kg m²]
  double a15 = 0;  ///< amplitude of D15 [kg m²]
  double a23 = 0;  ///< amplitude of D23 [kg m²]
  double a24 = 0;  ///< amplitude of D24 [kg m²]
  double a25 = 0;  ///< amplitude of D25 [kg m²]
  double a45 = 0;  ///< amplitude of D45 [kg m²]
  double g1 = 0;   ///< amplitude of G1 [N m]
  double g2 = 0;   ///< amplitude of G2 [N m]
  double g3 = 0;   ///< amplitude of G3 [N m]
  double g4 = 0;   ///< amplitude of G4 [N m]
  double g5 = 0;   ///< amplitude of G5 [N m]

  /// The coefficients of the biped with parameters `p`.
  [[nodiscard]] static constexpr Biped5Coefficients from(const Biped5Params& p) {
    const double l4c = p.l4 - p.d4, l5c = p.l5 - p.d5;  // c.o.m. of links 4, 5 below their upper joint
    Biped5Coefficients c{};
    c.d11 = p.i1 + p.m1 * p.d1 * p.d1 + (p.m2 + p.m3 + p.m4 + p.m5) * p.l1 * p.l1;  // (A24)
    c.d22 = p.i2 + p.m2 * p.d2 * p.d2 + (p.m3 + p.m4 + p.m5) * p.l2 * p.l2;         // (A36)
    c.d33 = p.i3 + p.m3 * p.d3 * p.d3;                                              // (A48)
    c.d44 = p.i4 + p.m4 * l4c * l4c + p.m5 * p.l4 * p.l4;                           // (A60)
    c.d55 = p.i5 + p.m5 * l5c * l5c;                                                // (A72)
    c.a12 = p.m2 * p.d2 * p.l1 + (p.m3 + p.m4 + p.m5) * p.l1 * p.l2;                // (A25)
    c.a13 = p.m3 * p.l1 * p.d3;                                                     // (A26)
    c.a14 = p.m4 * p.l1 * l4c + p.m5 * p.l1 * p.l4;                                 // (A27)
    c.a15 = p.m5 * p.l1 * l5c;                                                      // (A28)
    c.a23 = p.m3 * p.l2 * p.d3;                                                     // (A37)
    c.a24 = p.m4 * p.l2 * l4c + p.m5 * p.l2 * p.l4;                                 // (A38)
    c.a25 = p.m5 * p.l2 * l5c;                                                      // (A39)
    c.a45 = p.m5 * p.l4 * l5c;                                                      // (A61)
    c.g1 = -p.g * (p.m1 * p.d1 + (p.m2 + p.m3 + p.m4 + p.m5) * p.l1);               // (A12)
    c.g2 = -p.g * (p.m2 * p.d2 + (p.m3 + p.m4 + p.m5) * p.l2);                      // (A13)
    c.g3 = -p.g * p.m3 * p.d3;                                                      // (A14)
    c.g4 = p.g * (p.m4 * l4c + p.m5 * p.l4);                                        // (A15)
    c.g5 = p.g * p.m5 * l5c;                                                        // (A16)
    return c;
  }
};

/// Five-link planar biped (FLHBR), paper Appendix A, in closed form:
///
///     D(q) q'' + H(q, q') + G(q) = tau.
///
/// q = (θ1, …, θ5) are absolute link angles [rad]: links 1–3 from the upward vertical, links 4–5
/// (swing leg, hanging below the hip) from the downward vertical, all positive towards +x.
/// u = tau, the five generalized torques [N·m] (B = I). Satisfies `LagrangianModel`; the
/// first-order form is `FirstOrder<Biped5>` (first_order.hpp).
class Biped5 {
 public:
  /// Number of generalized coordinates.
  static constexpr int dof = 5;
  /// Number of inputs (torques).
  static constexpr int input_dim = 5;

  /// The biped with parameters `p` (default: the paper's values).
  explicit Biped5(const Biped5Params& p = {}) : params_(p), coeff_(Biped5Coefficients::from(p)) {}

  /// The parameters.
  [[nodiscard]] const Biped5Params& params() const { return params_; }
  /// The constant coefficients of the closed form.
  [[nodiscard]] const Biped5Coefficients& coefficients() const { return coeff_; }

  /// Mass matrix D(q), (A24)–(A72) and (A78): symmetric positive definite, D34 = D35 = 0.
  template <Scalar S>
  [[nodiscard]] Matrix<S, dof, dof> mass_matrix(const Vector<S, dof>& q) const {
    return mass_matrix_from(ctrlkit::detail::Biped5Trig<S>(q));
  }

  /// The coefficients H_ijj = ∂D_ij/∂θj of (A29)–(A76), as a matrix (row i, column j; zero
  /// diagonal). The full Coriolis/centrifugal vector is H_i = Σ_j H_ijj θj'² exactly: the cross
  /// products θi' θj' cancel because D_ij depends on θi and θj only and D_ii is constant.
  template <Scalar S>
  [[nodiscard]] Matrix<S, dof, dof> velocity_coefficients(const Vector<S, dof>& q) const {
    return velocity_coefficients_from(ctrlkit::detail::Biped5Trig<S>(q));
  }

  /// Coriolis and centrifugal terms H(q, q'), (A79)–(A84) with the (A84) typo corrected
  /// (H5 uses H522 for θ2'²).
  template <Scalar S>
  [[nodiscard]] Vector<S, dof> velocity_terms(const Vector<S, dof>& q, const Vector<S, dof>& qd) const {
    return velocity_terms_from(ctrlkit::detail::Biped5Trig<S>(q), qd);
  }

  /// Gravity terms G(q) = ∂V/∂q, (A12)–(A16).
  template <Scalar S>
  [[nodiscard]] Vector<S, dof> gravity(const Vector<S, dof>& q) const {
    return gravity_from(ctrlkit::detail::Biped5Trig<S>(q));
  }

  /// H(q, q') + G(q). q and q' may have different scalar types (one a constant of the other, e.g.
  /// `double` and `ad::Dual<double, n>`); the result is in the richer one. `forward_dynamics` uses
  /// this to keep a derivative-free q plain.
  template <Scalar Q, Scalar V>
  [[nodiscard]] Vector<decltype(std::declval<Q>() * std::declval<V>()), dof> bias_forces(
      const Vector<Q, dof>& q, const Vector<V, dof>& qd) const {
    return bias_forces_from(ctrlkit::detail::Biped5Trig<Q>(q), qd);
  }

  /// D(q) and H(q, q') + G(q) from one evaluation of the trigonometric terms, for `forward_dynamics`
  /// (the sines and cosines are most of the cost of each). Scalar types as in `bias_forces`.
  template <Scalar Q, Scalar V>
  [[nodiscard]] MassMatrixAndBias<Q, decltype(std::declval<Q>() * std::declval<V>()), dof>
  mass_matrix_and_bias_forces(const Vector<Q, dof>& q, const Vector<V, dof>& qd) const {
    const ctrlkit::detail::Biped5Trig<Q> t(q);
    return {mass_matrix_from(t), bias_forces_from(t, qd)};
  }

  /// The input map: the identity (each torque acts on its own coordinate).
  [[nodiscard]] Matrix<double, dof, input_dim> input_map() const {
    return Matrix<double, dof, input_dim>::Identity();
  }

 private:
  template <class S>
  Matrix<S, dof, dof> mass_matrix_from(const ctrlkit::detail::Biped5Trig<S>& t) const {
    const Biped5Coefficients& k = coeff_;
    Matrix<S, dof, dof> D;
    const S d12 = k.a12 * t.c12, d13 = k.a13 * t.c13, d14 = k.a14 * t.c14, d15 = k.a15 * t.c15;
    const S d23 = k.a23 * t.c23, d24 = k.a24 * t.c24, d25 = k.a25 * t.c25, d45 = k.a45 * t.c45;
    const S z(0);
    D << S(k.d11), d12, d13, d14, d15,  //
        d12, S(k.d22), d23, d24, d25,   //
        d13, d23, S(k.d33), z, z,       //
        d14, d24, z, S(k.d44), d45,     //
        d15, d25, z, d45, S(k.d55);
    return D;
  }

  template <class S>
  Matrix<S, dof, dof> velocity_coefficients_from(const ctrlkit::detail::Biped5Trig<S>& t) const {
    const Biped5Coefficients& k = coeff_;
    // ∂/∂θj of aij cos(θi − θj) is +aij sin(θi − θj), of aij cos(θi + θj) is −aij sin(θi + θj).
    const S h12 = k.a12 * t.s12, h13 = k.a13 * t.s13, h23 = k.a23 * t.s23, h45 = k.a45 * t.s45;
    const S h14 = -k.a14 * t.s14, h15 = -k.a15 * t.s15, h24 = -k.a24 * t.s24, h25 = -k.a25 * t.s25;
    const S z(0);
    Matrix<S, dof, dof> H;
    H << z, h12, h13, h14, h15,  // (A29)–(A32)
        -h12, z, h23, h24, h25,  // (A40)–(A43)
        -h13, -h23, z, z, z,     // (A51)–(A54)
        h14, h24, z, z, h45,     // (A62)–(A65)
        h15, h25, z, -h45, z;    // (A73)–(A76)
    return H;
  }

  template <class S>
  Vector<S, dof> velocity_terms_from(const ctrlkit::detail::Biped5Trig<S>& t,
                                     const Vector<S, dof>& qd) const {
    const Vector<S, dof> w = qd.cwiseProduct(qd);
    return velocity_coefficients_from(t) * w;
  }

  template <class Q, class V>
  Vector<decltype(std::declval<Q>() * std::declval<V>()), dof> bias_forces_from(
      const ctrlkit::detail::Biped5Trig<Q>& t, const Vector<V, dof>& qd) const {
    using R = decltype(std::declval<Q>() * std::declval<V>());
    const Matrix<Q, dof, dof> H = velocity_coefficients_from(t);
    const Vector<Q, dof> G = gravity_from(t);
    Vector<R, dof> b;
    for (int i = 0; i < dof; ++i) {
      R bi(G(i));
      for (int j = 0; j < dof; ++j) bi += H(i, j) * (qd(j) * qd(j));
      b(i) = bi;
    }
    return b;
  }

  template <class S>
  Vector<S, dof> gravity_from(const ctrlkit::detail::Biped5Trig<S>& t) const {
    const Biped5Coefficients& k = coeff_;
    Vector<S, dof> G;
    G << k.g1 * t.s[0], k.g2 * t.s[1], k.g3 * t.s[2], k.g4 * t.s[3], k.g5 * t.s[4];
    return G;
  }

  Biped5Params params_;
  Biped5Coefficients coeff_;
};

}  // namespace ctrlkit::models
