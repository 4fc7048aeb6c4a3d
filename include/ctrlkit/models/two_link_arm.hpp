// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// A two-link planar arm in a vertical plane, modelled from its energies with the generic
/// Lagrangian machinery: `TwoLinkArm = LagrangianSystem<TwoLinkArmEnergies>`.

#include <Eigen/Core>

#include <ctrlkit/autodiff/dual.hpp>
#include <ctrlkit/core/concepts.hpp>
#include <ctrlkit/core/math.hpp>
#include <ctrlkit/core/types.hpp>
#include <ctrlkit/models/lagrangian.hpp>

namespace ctrlkit::models {

/// Parameters of the two-link arm [SI units]. The defaults are an arbitrary, physically plausible arm.
struct TwoLinkArmParams {
  double m1 = 1.0;    ///< mass of link 1 [kg]
  double m2 = 0.8;    ///< mass of link 2 [kg]
  double l1 = 0.5;    ///< length of link 1 [m]
  double l2 = 0.4;    ///< length of link 2 [m]
  double lc1 = 0.25;  ///< distance of link 1's centre of mass from the shoulder [m]
  double lc2 = 0.2;   ///< distance of link 2's centre of mass from the elbow [m]
  double i1 = 0.02;   ///< inertia of link 1 about its centre of mass [kg m²]
  double i2 = 0.011;  ///< inertia of link 2 about its centre of mass [kg m²]
  double b1 = 0.0;    ///< viscous friction of the shoulder [N m s/rad]
  double b2 = 0.0;    ///< viscous friction of the elbow [N m s/rad]
  double g = 9.81;    ///< acceleration of gravity, along −y [m/s²]
};

/// Energies of the two-link arm. q1 is the angle of link 1 from the x axis, q2 the angle of link 2
/// relative to link 1 [rad]; u = joint torques [N·m]; joint friction −b q' is a generalized force.
struct TwoLinkArmEnergies {
  /// Number of generalized coordinates.
  static constexpr int dof = 2;
  /// Number of inputs (joint torques).
  static constexpr int input_dim = 2;
  /// Physical parameters.
  TwoLinkArmParams params{};

  /// Positions of the two centres of mass (columns) [m].
  template <Scalar S>
  [[nodiscard]] Matrix<S, 2, 2> com_positions(const Vector<S, 2>& q) const {
    using math::cos, math::sin;
    const S q12 = q(0) + q(1);
    Matrix<S, 2, 2> c;
    c(0, 0) = params.lc1 * cos(q(0));
    c(1, 0) = params.lc1 * sin(q(0));
    c(0, 1) = params.l1 * cos(q(0)) + params.lc2 * cos(q12);
    c(1, 1) = params.l1 * sin(q(0)) + params.lc2 * sin(q12);
    return c;
  }

  /// T = ½ m1 |v1|² + ½ m2 |v2|² + ½ i1 q1'² + ½ i2 (q1' + q2')² [J]; velocities by AD along q'.
  template <Scalar S>
  [[nodiscard]] S kinetic(const Vector<S, 2>& q, const Vector<S, 2>& qd) const {
    using D = ad::Dual<S, 1>;
    Vector<D, 2> qt;
    for (int i = 0; i < 2; ++i) {
      qt(i) = D(q(i));
      qt(i).derivative(0) = qd(i);
    }
    const Matrix<D, 2, 2> c = com_positions(qt);
    const S v1 =
        c(0, 0).derivative(0) * c(0, 0).derivative(0) + c(1, 0).derivative(0) * c(1, 0).derivative(0);
    const S v2 =
        c(0, 1).derivative(0) * c(0, 1).derivative(0) + c(1, 1).derivative(0) * c(1, 1).derivative(0);
    const S w2 = qd(0) + qd(1);
    return 0.5 * params.m1 * v1 + 0.5 * params.m2 * v2 + 0.5 * params.i1 * qd(0) * qd(0) +
           0.5 * params.i2 * w2 * w2;
  }

  /// V = g (m1 y1 + m2 y2) [J].
  template <Scalar S>
  [[nodiscard]] S potential(const Vector<S, 2>& q) const {
    const Matrix<S, 2, 2> c = com_positions(q);
    return params.g * (params.m1 * c(1, 0) + params.m2 * c(1, 1));
  }

  /// Joint friction Q = −(b1 q1', b2 q2') [N·m].
  template <Scalar S>
  [[nodiscard]] Vector<S, 2> generalized_force(const Vector<S, 2>& /*q*/, const Vector<S, 2>& qd) const {
    return Vector<S, 2>(-params.b1 * qd(0), -params.b2 * qd(1));
  }
};

/// The two-link planar arm as a `LagrangianModel` derived by AD from `TwoLinkArmEnergies`.
using TwoLinkArm = LagrangianSystem<TwoLinkArmEnergies>;

}  // namespace ctrlkit::models
