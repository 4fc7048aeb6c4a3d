// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Planar mechanisms of rigid links described by their kinematics alone (each link's mass, inertia,
/// centre-of-mass position and absolute angle as functions of q): `PlanarLinkEnergies` builds the
/// energies from them, and `LagrangianSystem<PlanarLinkEnergies<K>>` derives the equations of motion
/// by automatic differentiation of the kinematics.

#include <concepts>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include <ctrlkit/autodiff/dual.hpp>
#include <ctrlkit/core/concepts.hpp>
#include <ctrlkit/core/types.hpp>
#include <ctrlkit/models/detail/lagrangian_traits.hpp>

namespace ctrlkit::models {

/// The kinematics of a planar mechanism of `link_count` rigid links with `dof` generalized
/// coordinates and `input_dim` inputs, x horizontal and y up. Members, the position functions as
/// templates on the scalar (checked with `double` and `ad::Dual<double>`):
/// `masses()` and `inertias()` (about each centre of mass) [kg, kg m²], `gravity()` g [m/s², along
/// −y], `com_positions(q)` (2 x `link_count`, column i the centre of mass of link i [m]) and
/// `link_angles(q)` (`link_count` absolute angles [rad], whose rates are the links' angular
/// velocities). Optional, as for `LagrangianEnergies`: `input_map()` and `generalized_force(q, qd)`.
template <class K>
concept PlanarLinkKinematics = requires {
  { K::dof } -> std::convertible_to<int>;
  { K::input_dim } -> std::convertible_to<int>;
  { K::link_count } -> std::convertible_to<int>;
}
&&requires(const K& k, const Vector<double, K::dof>& q, const Vector<ad::Dual<double>, K::dof>& qa) {
  { k.masses() } -> std::convertible_to<Vector<double, K::link_count>>;
  { k.inertias() } -> std::convertible_to<Vector<double, K::link_count>>;
  { k.gravity() } -> std::convertible_to<double>;
  { k.com_positions(q) } -> std::convertible_to<Matrix<double, 2, K::link_count>>;
  { k.com_positions(qa) } -> std::convertible_to<Matrix<ad::Dual<double>, 2, K::link_count>>;
  { k.link_angles(q) } -> std::convertible_to<Vector<double, K::link_count>>;
  { k.link_angles(qa) } -> std::convertible_to<Vector<ad::Dual<double>, K::link_count>>;
};

/// The energies of the planar mechanism `K`, a `LagrangianEnergies`:
/// T = Σ ½ m_i |v_ci|² + ½ I_i φ_i'² and V = Σ m_i g y_ci, with the velocities by AD of the positions.
/// `LagrangianSystem<PlanarLinkEnergies<K>>` recognises them and derives M, h and G from the link
/// Jacobians instead of from T (the same equations, for a fraction of the cost; see `LagrangianSystem`).
template <PlanarLinkKinematics K>
struct PlanarLinkEnergies {
  /// Number of generalized coordinates.
  static constexpr int dof = K::dof;
  /// Number of inputs.
  static constexpr int input_dim = K::input_dim;
  /// Number of links.
  static constexpr int link_count = K::link_count;
  /// The mechanism.
  K kinematics{};

  /// Kinetic energy T [J]. q and q' may have different scalar types (one a constant of the other, e.g.
  /// `double` and `ad::Dual<double>`), so that `LagrangianSystem` can keep q plain where it
  /// differentiates in q' only. Two equivalent routes, chosen by type for cost: when q' is the richer
  /// type, the velocities are J(q) q' with the link Jacobian J from one `Dual<Q, dof>` sweep (see
  /// `jacobian`), so the kinematics never see q' 's derivative directions; otherwise they are
  /// d/ds of the positions and angles at q + s q', by one directional dual.
  /// \return T in the richer of the two scalar types.
  template <Scalar Q, Scalar V>
  [[nodiscard]] auto kinetic(const Vector<Q, dof>& q, const Vector<V, dof>& qd) const {
    using R = decltype(std::declval<Q>() * std::declval<V>());
    constexpr int n = K::link_count;
    // The speeds (ẋ_ci, ẏ_ci, φ_i') stacked as rows 2i, 2i + 1 and 2n + i.
    Vector<R, 3 * n> v;
    if constexpr (std::is_same_v<R, V> && !std::is_same_v<Q, V>) {
      const Matrix<Q, 3 * n, dof> J = jacobian(q);
      for (int r = 0; r < 3 * n; ++r) {
        R s(0);
        for (int j = 0; j < dof; ++j) s += J(r, j) * qd(j);
        v(r) = s;
      }
    } else {
      using D = ad::Dual<R, 1>;
      Vector<D, dof> qt;
      for (int i = 0; i < dof; ++i) {
        qt(i) = D(R(q(i)));
        qt(i).derivative(0) = R(qd(i));
      }
      const Matrix<D, 2, n> c = kinematics.com_positions(qt);
      const Vector<D, n> phi = kinematics.link_angles(qt);
      for (int i = 0; i < n; ++i) {
        v(2 * i) = c(0, i).derivative(0);
        v(2 * i + 1) = c(1, i).derivative(0);
        v(2 * n + i) = phi(i).derivative(0);
      }
    }
    const Vector<double, 3 * n> w = weights();
    R t(0);
    for (int r = 0; r < 3 * n; ++r) t += (0.5 * w(r)) * (v(r) * v(r));
    return t;
  }

  /// Potential energy V = Σ m_i g y_ci [J].
  template <Scalar S>
  [[nodiscard]] S potential(const Vector<S, dof>& q) const {
    const Matrix<S, 2, K::link_count> c = kinematics.com_positions(q);
    const Vector<double, K::link_count> m = kinematics.masses();
    S v(0);
    for (int i = 0; i < K::link_count; ++i) v += (m(i) * kinematics.gravity()) * c(1, i);
    return v;
  }

  /// The mechanism's `generalized_force`, if it has one.
  template <Scalar S>
  requires ctrlkit::detail::HasGeneralizedForce<K>
  [[nodiscard]] Vector<S, dof> generalized_force(const Vector<S, dof>& q, const Vector<S, dof>& qd) const {
    return kinematics.generalized_force(q, qd);
  }
  /// The mechanism's `input_map`, if it has one.
  [[nodiscard]] Matrix<double, dof, input_dim> input_map() const requires ctrlkit::detail::HasInputMap<K> {
    return kinematics.input_map();
  }

  /// The link Jacobian at q, by one `Dual<S, dof>` sweep of the kinematics: rows 2i and 2i + 1 are
  /// ∂(x_ci, y_ci)/∂q, row 2n + i is ∂φ_i/∂q (n = `link_count`).
  template <Scalar S>
  [[nodiscard]] Matrix<S, 3 * K::link_count, dof> jacobian(const Vector<S, dof>& q) const {
    constexpr int n = K::link_count;
    using D = ad::Dual<S, dof>;
    Vector<D, dof> qa;
    for (int i = 0; i < dof; ++i) qa(i) = D(q(i), i);
    const Matrix<D, 2, n> c = kinematics.com_positions(qa);
    const Vector<D, n> phi = kinematics.link_angles(qa);
    Matrix<S, 3 * n, dof> J;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < dof; ++j) {
        J(2 * i, j) = c(0, i).derivative(j);
        J(2 * i + 1, j) = c(1, i).derivative(j);
        J(2 * n + i, j) = phi(i).derivative(j);
      }
    return J;
  }

  /// The velocity-product accelerations J'(q, q') q' = d²/dt² of the positions and angles along
  /// q(t) = q + t q' (the accelerations when q'' = 0), rows as in `jacobian`: one sweep in
  /// `Dual<Dual<S, 1>, 1>` with both directions along q'.
  template <Scalar S>
  [[nodiscard]] Vector<S, 3 * K::link_count> velocity_accelerations(const Vector<S, dof>& q,
                                                                    const Vector<S, dof>& qd) const {
    constexpr int n = K::link_count;
    using A = ad::Dual<S, 1>;
    using B = ad::Dual<A, 1>;
    Vector<B, dof> qt;
    for (int i = 0; i < dof; ++i) {
      A a(q(i));
      a.derivative(0) = qd(i);
      qt(i) = B(a);
      qt(i).derivative(0) = A(qd(i));
    }
    const Matrix<B, 2, n> c = kinematics.com_positions(qt);
    const Vector<B, n> phi = kinematics.link_angles(qt);
    Vector<S, 3 * n> a;
    for (int i = 0; i < n; ++i) {
      a(2 * i) = c(0, i).derivative(0).derivative(0);
      a(2 * i + 1) = c(1, i).derivative(0).derivative(0);
      a(2 * n + i) = phi(i).derivative(0).derivative(0);
    }
    return a;
  }

  /// The gravity loads on the rows of `jacobian`: m_i g on each height y_ci, zero elsewhere, so that
  /// G = Jᵀ `gravity_loads()`.
  [[nodiscard]] Vector<double, 3 * K::link_count> gravity_loads() const {
    const Vector<double, K::link_count> m = kinematics.masses();
    Vector<double, 3 * K::link_count> f = Vector<double, 3 * K::link_count>::Zero();
    for (int i = 0; i < K::link_count; ++i) f(2 * i + 1) = m(i) * kinematics.gravity();
    return f;
  }

  /// The weights of T = ½ vᵀ diag(w) v in the rows of `jacobian`: (m_i, m_i) per link, then the I_i.
  [[nodiscard]] Vector<double, 3 * K::link_count> weights() const {
    constexpr int n = K::link_count;
    const Vector<double, n> m = kinematics.masses(), in = kinematics.inertias();
    Vector<double, 3 * n> w;
    for (int i = 0; i < n; ++i) w(2 * i) = w(2 * i + 1) = m(i), w(2 * n + i) = in(i);
    return w;
  }
};

}  // namespace ctrlkit::models

namespace ctrlkit::detail {
/// The number of links of `PlanarLinkEnergies`, 0 for other energies.
template <class E>
inline constexpr int planar_link_count = 0;
template <class K>
inline constexpr int planar_link_count<models::PlanarLinkEnergies<K>> = K::link_count;
}  // namespace ctrlkit::detail
