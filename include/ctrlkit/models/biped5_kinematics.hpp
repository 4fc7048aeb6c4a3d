// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Kinematics of the five-link biped (centre-of-mass positions (A1)–(A10), joint and foot
/// positions) and its energies, from which `LagrangianSystem<Biped5Energies>` derives the same
/// dynamics as the closed form `Biped5`.

#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include <ctrlkit/autodiff/dual.hpp>
#include <ctrlkit/autodiff/taylor.hpp>
#include <ctrlkit/core/concepts.hpp>
#include <ctrlkit/core/math.hpp>
#include <ctrlkit/core/types.hpp>
#include <ctrlkit/models/biped5.hpp>
#include <ctrlkit/models/planar_links.hpp>

namespace ctrlkit::models {

/// Centre-of-mass positions of the five links, (A1)–(A10): column i is (x_ci, y_ci) [m], with the
/// stance foot at the origin, x forward and y up.
/// \param p parameters, \param q absolute link angles [rad].
template <Scalar S>
[[nodiscard]] Matrix<S, 2, 5> biped5_com_positions(const Biped5Params& p, const Vector<S, 5>& q) {
  S s1, s2, s3, s4, s5, c1, c2, c3, c4, c5;  // one fused sin/cos per angle
  ad::detail::sin_cos(q(0), s1, c1);
  ad::detail::sin_cos(q(1), s2, c2);
  ad::detail::sin_cos(q(2), s3, c3);
  ad::detail::sin_cos(q(3), s4, c4);
  ad::detail::sin_cos(q(4), s5, c5);
  const S hx = p.l1 * s1 + p.l2 * s2, hy = p.l1 * c1 + p.l2 * c2;  // the hip
  Matrix<S, 2, 5> c;
  c(0, 0) = p.d1 * s1;                            // (A1)
  c(1, 0) = p.d1 * c1;                            // (A2)
  c(0, 1) = p.l1 * s1 + p.d2 * s2;                // (A3)
  c(1, 1) = p.l1 * c1 + p.d2 * c2;                // (A4)
  c(0, 2) = hx + p.d3 * s3;                       // (A5)
  c(1, 2) = hy + p.d3 * c3;                       // (A6)
  c(0, 3) = hx + (p.l4 - p.d4) * s4;              // (A7)
  c(1, 3) = hy - (p.l4 - p.d4) * c4;              // (A8): link 4 hangs below the hip
  c(0, 4) = hx + p.l4 * s4 + (p.l5 - p.d5) * s5;  // (A9)
  c(1, 4) = hy - p.l4 * c4 - (p.l5 - p.d5) * c5;  // (A10)
  return c;
}

/// Joint and end positions [m], columns: 0 stance foot (the origin), 1 stance knee, 2 hip,
/// 3 head (torso top, at `l3` from the hip), 4 swing knee, 5 swing foot.
template <Scalar S>
[[nodiscard]] Matrix<S, 2, 6> biped5_joint_positions(const Biped5Params& p, const Vector<S, 5>& q) {
  using math::cos, math::sin;
  Matrix<S, 2, 6> j;
  j.col(0).setConstant(S(0));
  j(0, 1) = p.l1 * sin(q(0));
  j(1, 1) = p.l1 * cos(q(0));
  j(0, 2) = j(0, 1) + p.l2 * sin(q(1));
  j(1, 2) = j(1, 1) + p.l2 * cos(q(1));
  j(0, 3) = j(0, 2) + p.l3 * sin(q(2));
  j(1, 3) = j(1, 2) + p.l3 * cos(q(2));
  j(0, 4) = j(0, 2) + p.l4 * sin(q(3));
  j(1, 4) = j(1, 2) - p.l4 * cos(q(3));
  j(0, 5) = j(0, 4) + p.l5 * sin(q(4));
  j(1, 5) = j(1, 4) - p.l5 * cos(q(4));
  return j;
}

/// The biped as a planar mechanism of five links: masses, inertias, centres of mass (A1)–(A10), and
/// absolute link angles (the coordinates themselves).
struct Biped5Links {
  /// Number of generalized coordinates.
  static constexpr int dof = 5;
  /// Number of inputs (torques; B = I).
  static constexpr int input_dim = 5;
  /// Number of links.
  static constexpr int link_count = 5;
  /// Physical parameters.
  Biped5Params params{};

  /// Link masses [kg].
  [[nodiscard]] Vector<double, 5> masses() const {
    return Vector<double, 5>(params.m1, params.m2, params.m3, params.m4, params.m5);
  }
  /// Link inertias about their centres of mass [kg m²].
  [[nodiscard]] Vector<double, 5> inertias() const {
    return Vector<double, 5>(params.i1, params.i2, params.i3, params.i4, params.i5);
  }
  /// g [m/s²].
  [[nodiscard]] double gravity() const { return params.g; }
  /// Centres of mass, (A1)–(A10).
  template <Scalar S>
  [[nodiscard]] Matrix<S, 2, 5> com_positions(const Vector<S, 5>& q) const {
    return biped5_com_positions(params, q);
  }
  /// Absolute link angles: the coordinates.
  template <Scalar S>
  [[nodiscard]] Vector<S, 5> link_angles(const Vector<S, 5>& q) const {
    return q;
  }
};

/// The biped's energies, built from the kinematics alone: use as `LagrangianSystem<Biped5Energies>`
/// for the generic (AD) derivation of the dynamics that `Biped5` gives in closed form.
using Biped5Energies = PlanarLinkEnergies<Biped5Links>;

}  // namespace ctrlkit::models
