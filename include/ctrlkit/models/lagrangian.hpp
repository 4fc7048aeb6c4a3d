// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Lagrangian mechanics by automatic differentiation: from a user's kinetic energy `T(q, q')` and
/// potential energy `V(q)`, the equations of motion `M(q) q'' + h(q, q') + G(q) = B u + Q(q, q')`,
/// and forward / inverse dynamics for any `LagrangianModel`.

#include <cmath>
#include <concepts>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <ctrlkit/autodiff/dual.hpp>
#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/concepts.hpp>
#include <ctrlkit/core/math.hpp>
#include <ctrlkit/core/types.hpp>
#include <ctrlkit/models/concepts.hpp>
#include <ctrlkit/models/detail/lagrangian_traits.hpp>

namespace ctrlkit::models {

/// The energies of a mechanical system with `dof` generalized coordinates and `input_dim` inputs,
/// as templates on the scalar (checked with `double` and `ad::Dual<double>`):
/// `kinetic(q, qd)` is T(q, q') [J], which must be a quadratic form `T = ½ q'ᵀ M(q) q'` in q'
/// (true for every scleronomic mechanism), and `potential(q)` is V(q) [J].
/// Optional members: `generalized_force(q, qd)` (non-conservative forces Q(q, q') such as friction,
/// on the right-hand side) and `input_map()` (the constant B, `dof` x `input_dim`; identity if absent).
template <class E>
concept LagrangianEnergies = requires {
  { E::dof } -> std::convertible_to<int>;
  { E::input_dim } -> std::convertible_to<int>;
}
&&requires(const E& e, const Vector<double, E::dof>& q, const Vector<ad::Dual<double>, E::dof>& qa) {
  { e.kinetic(q, q) } -> std::convertible_to<double>;
  { e.potential(q) } -> std::convertible_to<double>;
  { e.kinetic(qa, qa) } -> std::convertible_to<ad::Dual<double>>;
  { e.potential(qa) } -> std::convertible_to<ad::Dual<double>>;
};

/// A mechanical system derived from its energies by automatic differentiation (Euler–Lagrange):
///
///     M(q) q'' + h(q, q') + G(q) = B u + Q(q, q'),
///
/// with `M = ∂²T/∂q'²`, `h = (∂²T/∂q'∂q) q' − ∂T/∂q` (Coriolis and centrifugal terms),
/// `G = ∂V/∂q`. Every member is a template on the scalar `S`, so the derived model can itself be
/// differentiated (for example with `S = ad::Dual<double, N>` by a controller).
/// Satisfies `LagrangianModel`; `bias_forces` is `h + G − Q`.
/// \tparam E the energies, see `LagrangianEnergies`.
///
/// Cost: `mass_matrix` evaluates T once in `Dual<Dual<S, dof>, dof>` (q' seeded at both levels),
/// `velocity_terms` once in `Dual<Dual<S, 1>, 2 dof>` (outer: q and q'; inner: the direction q'
/// of q, which turns the mixed Hessian into the product `(∂²T/∂q'∂q) q'` directly).
template <LagrangianEnergies E>
class LagrangianSystem {
 public:
  /// Number of generalized coordinates.
  static constexpr int dof = E::dof;
  /// Number of inputs u.
  static constexpr int input_dim = E::input_dim;

  /// The system with energies `energies`.
  explicit LagrangianSystem(E energies = E()) : energies_(std::move(energies)) {}

  /// The energies this system was built from.
  [[nodiscard]] const E& energies() const { return energies_; }

  /// Kinetic energy T(q, q') [J].
  template <Scalar S>
  [[nodiscard]] S kinetic_energy(const Vector<S, dof>& q, const Vector<S, dof>& qd) const {
    return energies_.kinetic(q, qd);
  }
  /// Potential energy V(q) [J].
  template <Scalar S>
  [[nodiscard]] S potential_energy(const Vector<S, dof>& q) const {
    return energies_.potential(q);
  }
  /// Total energy T + V [J] (conserved when u = 0 and Q = 0).
  template <Scalar S>
  [[nodiscard]] S total_energy(const Vector<S, dof>& q, const Vector<S, dof>& qd) const {
    return kinetic_energy(q, qd) + potential_energy(q);
  }

  /// Mass (inertia) matrix M(q) = ∂²T/∂q'², symmetric positive definite, `dof` x `dof`.
  /// T is evaluated at q' = 0 (its Hessian in q' does not depend on q' for a quadratic T).
  template <Scalar S>
  [[nodiscard]] Matrix<S, dof, dof> mass_matrix(const Vector<S, dof>& q) const {
    using Inner = ad::Dual<S, dof>;
    using Outer = ad::Dual<Inner, dof>;
    Vector<Outer, dof> qo, qdo;
    for (int i = 0; i < dof; ++i) {
      qo(i) = Outer(Inner(q(i)));
      qdo(i) = Outer(Inner(S(0), i), i);
    }
    const Outer t = energies_.kinetic(qo, qdo);
    Matrix<S, dof, dof> M;
    for (int i = 0; i < dof; ++i)
      for (int j = 0; j < dof; ++j) M(i, j) = t.derivative(i).derivative(j);
    return M;
  }

  /// Coriolis and centrifugal terms h(q, q') = (∂²T/∂q'∂q) q' − ∂T/∂q, `dof` entries.
  template <Scalar S>
  [[nodiscard]] Vector<S, dof> velocity_terms(const Vector<S, dof>& q, const Vector<S, dof>& qd) const {
    using Inner = ad::Dual<S, 1>;  // the direction s: q(s) = q + s q'
    using Outer = ad::Dual<Inner, 2 * dof>;
    Vector<Outer, dof> qo, qdo;
    for (int i = 0; i < dof; ++i) {
      Inner qi(q(i));
      qi.derivative(0) = qd(i);
      qo(i) = Outer(qi, i);
      qdo(i) = Outer(Inner(qd(i)), dof + i);
    }
    const Outer t = energies_.kinetic(qo, qdo);
    Vector<S, dof> h;
    for (int i = 0; i < dof; ++i) h(i) = t.derivative(dof + i).derivative(0) - t.derivative(i).value();
    return h;
  }

  /// Gravity (potential) forces G(q) = ∂V/∂q, `dof` entries.
  template <Scalar S>
  [[nodiscard]] Vector<S, dof> gravity(const Vector<S, dof>& q) const {
    using D = ad::Dual<S, dof>;
    Vector<D, dof> qa;
    for (int i = 0; i < dof; ++i) qa(i) = D(q(i), i);
    const D v = energies_.potential(qa);
    Vector<S, dof> G;
    for (int i = 0; i < dof; ++i) G(i) = v.derivative(i);
    return G;
  }

  /// Non-conservative generalized forces Q(q, q') (zero unless the energies provide
  /// `generalized_force`).
  template <Scalar S>
  [[nodiscard]] Vector<S, dof> generalized_force(const Vector<S, dof>& q, const Vector<S, dof>& qd) const {
    if constexpr (ctrlkit::detail::HasGeneralizedForce<E>)
      return energies_.generalized_force(q, qd);
    else
      return Vector<S, dof>::Constant(S(0));
  }

  /// All forces on the left-hand side except inertia: h(q, q') + G(q) − Q(q, q').
  template <Scalar S>
  [[nodiscard]] Vector<S, dof> bias_forces(const Vector<S, dof>& q, const Vector<S, dof>& qd) const {
    Vector<S, dof> b = velocity_terms(q, qd) + gravity(q);
    if constexpr (ctrlkit::detail::HasGeneralizedForce<E>) b -= energies_.generalized_force(q, qd);
    return b;
  }

  /// The input map B (`dof` x `input_dim`): the energies' `input_map()`, or the identity.
  [[nodiscard]] Matrix<double, dof, input_dim> input_map() const {
    if constexpr (ctrlkit::detail::HasInputMap<E>) {
      return energies_.input_map();
    } else {
      static_assert(dof == input_dim,
                    "ctrlkit::models::LagrangianSystem: energies without input_map() need input_dim == dof");
      return Matrix<double, dof, input_dim>::Identity();
    }
  }

 private:
  E energies_;
};

/// Forward dynamics of any `LagrangianModel`: q'' = M(q)⁻¹ (B u − bias(q, q')), by a Cholesky
/// solve with M (never an explicit inverse).
/// \param model the mechanical model
/// \param q positions (`dof`)
/// \param qd velocities (`dof`)
/// \param u inputs (`input_dim`)
/// \return the accelerations q'' (`dof`).
/// \throws ctrlkit::invalid_argument if q, q' or u is not finite, or M(q) is not positive definite.
template <LagrangianModel Model, Scalar S>
[[nodiscard]] Vector<S, Model::dof> forward_dynamics(const Model& model, const Vector<S, Model::dof>& q,
                                                     const Vector<S, Model::dof>& qd,
                                                     const Vector<S, Model::input_dim>& u) {
  constexpr const char* func = "ctrlkit::models::forward_dynamics";
  bool finite = true;
  for (int i = 0; i < Model::dof; ++i)
    finite = finite && std::isfinite(ad::scalar_value(q(i))) && std::isfinite(ad::scalar_value(qd(i)));
  for (int i = 0; i < Model::input_dim; ++i) finite = finite && std::isfinite(ad::scalar_value(u(i)));
  CTRLKIT_REQUIRE(finite, func, "q, qd and u must be finite");
  const Matrix<S, Model::dof, Model::dof> M = model.mass_matrix(q);
  const Vector<S, Model::dof> rhs = model.input_map().template cast<S>() * u - model.bias_forces(q, qd);
  const Eigen::LLT<Matrix<S, Model::dof, Model::dof>> llt(M);
  CTRLKIT_REQUIRE(llt.info() == Eigen::Success, func, "the mass matrix is not positive definite");
  return llt.solve(rhs);
}

/// Inverse dynamics of any `LagrangianModel`: the generalized input forces
/// B u = M(q) q'' + bias(q, q') that produce the accelerations `qdd` (for B = I, the torques u).
/// \param model the mechanical model
/// \param q positions (`dof`)
/// \param qd velocities (`dof`)
/// \param qdd accelerations (`dof`)
/// \return `dof` generalized forces [N·m for revolute joints].
template <LagrangianModel Model, Scalar S>
[[nodiscard]] Vector<S, Model::dof> inverse_dynamics(const Model& model, const Vector<S, Model::dof>& q,
                                                     const Vector<S, Model::dof>& qd,
                                                     const Vector<S, Model::dof>& qdd) {
  return model.mass_matrix(q) * qdd + model.bias_forces(q, qd);
}

}  // namespace ctrlkit::models
