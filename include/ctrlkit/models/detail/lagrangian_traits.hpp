// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Internal to ctrlkit/models/lagrangian.hpp: detection of the optional members of user energies.

#include <concepts>

#include <Eigen/Core>

#include <ctrlkit/autodiff/dual.hpp>
#include <ctrlkit/autodiff/hessian_dual.hpp>
#include <ctrlkit/core/types.hpp>

namespace ctrlkit::detail {
template <class E>
concept HasGeneralizedForce = requires(const E& e, const Vector<double, E::dof>& q) {
  { e.generalized_force(q, q) } -> std::convertible_to<Vector<double, E::dof>>;
};
/// The energies accept q and q' of different scalar types (q plain, q' dual, and the reverse).
template <class E>
concept HasMixedKinetic = requires(const E& e, const Vector<double, E::dof>& q,
                                   const Vector<ad::Dual<double>, E::dof>& qa) {
  { e.kinetic(q, qa) } -> std::convertible_to<ad::Dual<double>>;
  { e.kinetic(qa, q) } -> std::convertible_to<ad::Dual<double>>;
};
/// The energies accept a plain q of scalar S with q' in `ad::HessianDual<S, dof>` (the cheapest mass
/// matrix).
template <class E, class S>
concept HasHessianDualKinetic = HasMixedKinetic<E> &&
    requires(const E& e, const Vector<S, E::dof>& q, const Vector<ad::HessianDual<S, E::dof>, E::dof>& qd) {
  { e.kinetic(q, qd) } -> std::convertible_to<ad::HessianDual<S, E::dof>>;
};
template <class E>
concept HasInputMap = requires(const E& e) {
  { e.input_map() } -> std::convertible_to<Matrix<double, E::dof, E::input_dim>>;
};
}  // namespace ctrlkit::detail
