// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Spong's single-link flexible-joint robot: a link driven through a torsional spring by a motor.

#include <ctrlkit/core/concepts.hpp>
#include <ctrlkit/core/math.hpp>
#include <ctrlkit/core/types.hpp>

namespace ctrlkit::models {

/// Physical parameters of `FlexibleJoint`, SI units. The defaults are representative laboratory
/// values (a light arm on a small geared motor); they are illustrative, not a specific rig.
struct FlexibleJointParams {
  double link_inertia = 0.031;   ///< I: link inertia about the joint axis [kg m^2]
  double rotor_inertia = 0.004;  ///< J: motor rotor inertia, reflected through the gear [kg m^2]
  double stiffness = 7.13;       ///< k: joint (spring) stiffness [N m / rad]
  double mass = 0.5;             ///< M: link mass [kg]
  double com_distance = 0.15;    ///< L: distance from the joint axis to the link's centre of mass [m]
  double gravity = 9.81;         ///< g: gravitational acceleration [m / s^2]
};

/// Spong's single-link flexible-joint robot (M. W. Spong, "Modeling and control of elastic joint
/// robots", 1987):
/// `I q1'' + M g L sin(q1) + k (q1 - q2) = 0`, `J q2'' - k (q1 - q2) = u`, output the link angle q1.
/// State `x = (q1, q1', q2, q2')` [rad, rad/s, rad, rad/s], input u = motor torque [N m].
/// With `a = M g L / I`, `b = k / I`, `c = k / J`:
/// `f(x) = (x2, -a sin x1 - b (x1 - x3), x4, c (x1 - x3))`, `g = (0, 0, 0, 1/J)`, `h(x) = x1`.
/// The relative degree is 4 = n everywhere (`L_g L_f^3 h = k / (I J)`): the model is fully
/// feedback linearisable.
class FlexibleJoint {
 public:
  static constexpr int state_dim = 4;   ///< x = (q1, q1', q2, q2')
  static constexpr int input_dim = 1;   ///< motor torque u [N m]
  static constexpr int output_dim = 1;  ///< link angle q1 [rad]

  /// A robot with the given parameters (all must be positive; not checked here).
  explicit FlexibleJoint(const FlexibleJointParams& p = {}) : p_(p) {}

  /// The parameters.
  [[nodiscard]] const FlexibleJointParams& params() const { return p_; }

  /// Drift `f(x) = (x2, -a sin x1 - b (x1 - x3), x4, c (x1 - x3))`.
  template <Scalar S>
  [[nodiscard]] Vector<S, 4> drift(const Vector<S, 4>& x) const {
    using ctrlkit::math::sin;
    const double a = p_.mass * p_.gravity * p_.com_distance / p_.link_inertia;
    const double b = p_.stiffness / p_.link_inertia;
    const double c = p_.stiffness / p_.rotor_inertia;
    const S spring = x(0) - x(2);
    return Vector<S, 4>(x(1), -a * sin(x(0)) - b * spring, x(3), c * spring);
  }
  /// Input matrix `g = (0, 0, 0, 1/J)`.
  template <Scalar S>
  [[nodiscard]] Matrix<S, 4, 1> input_matrix(const Vector<S, 4>& /*x*/) const {
    return Matrix<S, 4, 1>(S(0), S(0), S(0), S(1.0 / p_.rotor_inertia));
  }
  /// Output `h(x) = x1`, the link angle.
  template <Scalar S>
  [[nodiscard]] Vector<S, 1> output(const Vector<S, 4>& x) const {
    Vector<S, 1> y;
    y(0) = x(0);
    return y;
  }

 private:
  FlexibleJointParams p_;
};

/// The same robot as a Lagrangian system, for `LagrangianSystem<FlexibleJointEnergies>`: coordinates
/// q = (q1, q2) (link, motor), T = I q1'^2 / 2 + J q2'^2 / 2, V = M g L (1 - cos q1) + k (q1 - q2)^2 / 2,
/// and the motor torque acting on q2 (B = (0, 1)). Its first-order form is `FlexibleJoint` up to the
/// order of the state entries.
struct FlexibleJointEnergies {
  static constexpr int dof = 2;        ///< q = (q1, q2)
  static constexpr int input_dim = 1;  ///< motor torque u [N m]
  FlexibleJointParams params;          ///< the physical parameters

  /// Kinetic energy [J].
  template <Scalar S>
  [[nodiscard]] S kinetic(const Vector<S, 2>& /*q*/, const Vector<S, 2>& qd) const {
    return 0.5 * params.link_inertia * qd(0) * qd(0) + 0.5 * params.rotor_inertia * qd(1) * qd(1);
  }
  /// Potential energy [J]: gravity on the link and the joint spring.
  template <Scalar S>
  [[nodiscard]] S potential(const Vector<S, 2>& q) const {
    using ctrlkit::math::cos;
    const S spring = q(0) - q(1);
    return params.mass * params.gravity * params.com_distance * (1.0 - cos(q(0))) +
           0.5 * params.stiffness * spring * spring;
  }
  /// The motor torque drives q2 only.
  [[nodiscard]] Matrix<double, 2, 1> input_map() const { return Matrix<double, 2, 1>(0.0, 1.0); }
};

}  // namespace ctrlkit::models
