// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// The model concepts: a model must evaluate in `double` and in the AD scalar, so that every
/// derivative ctrlkit needs comes from automatic differentiation of the one model the user wrote.

#include <concepts>

#include <ctrlkit/autodiff/dual.hpp>
#include <ctrlkit/core/concepts.hpp>
#include <ctrlkit/core/types.hpp>

namespace ctrlkit {

namespace detail {
template <class M>
concept HasStaticDims = requires {
  { M::state_dim } -> std::convertible_to<int>;
  { M::input_dim } -> std::convertible_to<int>;
};
}  // namespace detail

/// An input-affine model `x' = f(x) + g(x) u` with static `state_dim` and `input_dim`, whose
/// `drift` and `input_matrix` are templates on the scalar (checked with `double` and `ad::Dual<double>`).
/// Example:
/// \code
/// struct Pendulum {
///   static constexpr int state_dim = 2, input_dim = 1, output_dim = 1;
///   template <class S> Vector<S, 2> drift(const Vector<S, 2>& x) const;
///   template <class S> Matrix<S, 2, 1> input_matrix(const Vector<S, 2>& x) const;
///   template <class S> Vector<S, 1> output(const Vector<S, 2>& x) const;
/// };
/// \endcode
template <class M>
concept ControlAffineModel = detail::HasStaticDims<M> && ControlAffineModelFor<M, double> &&
    ControlAffineModelFor<M, ad::Dual<double>>;

/// A control-affine model with an output map `y = h(x)` and a static `output_dim`.
template <class M>
concept ControlAffineSystem = ControlAffineModel<M> && requires {
  { M::output_dim } -> std::convertible_to<int>;
} && OutputModelFor<M, double> && OutputModelFor<M, ad::Dual<double>>;

/// A model with disturbance inputs, `x' = f(x) + g(x) u + q(x) w`, and a static `disturbance_dim`.
template <class M>
concept DisturbedModel = ControlAffineModel<M> && requires {
  { M::disturbance_dim } -> std::convertible_to<int>;
} && DisturbedModelFor<M, double> && DisturbedModelFor<M, ad::Dual<double>>;

/// A mechanical model `D(q) q'' + H(q, q') + G(q) = B u` with static `dof` and `input_dim`.
template <class M>
concept LagrangianModel = requires {
  { M::dof } -> std::convertible_to<int>;
  { M::input_dim } -> std::convertible_to<int>;
}
&&LagrangianModelFor<M, double>&& LagrangianModelFor<M, ad::Dual<double>>;

}  // namespace ctrlkit
