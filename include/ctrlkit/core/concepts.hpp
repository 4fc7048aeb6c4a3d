// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// The scalar concept and the per-scalar model contracts (`*For<M, S>`). The full model concepts,
/// which also require the AD scalar, are in `ctrlkit/models/concepts.hpp`.

#include <concepts>

#include <ctrlkit/core/types.hpp>

namespace ctrlkit {

/// A real scalar that generic model code may compute with: `double`, or an AD type.
template <class S>
concept Scalar = std::regular<S> && requires(S a, S b, double d) {
  { a + b } -> std::convertible_to<S>;
  { a - b } -> std::convertible_to<S>;
  { a * b } -> std::convertible_to<S>;
  { a / b } -> std::convertible_to<S>;
  { d * a } -> std::convertible_to<S>;
  { -a } -> std::convertible_to<S>;
  S(d);
};

/// `x' = f(x) + g(x) u` evaluated in scalar `S`: `drift(x)` is f, `input_matrix(x)` is g.
template <class M, class S>
concept ControlAffineModelFor = Scalar<S> && requires(const M& m, const Vector<S, M::state_dim>& x) {
  { m.drift(x) } -> std::convertible_to<Vector<S, M::state_dim>>;
  { m.input_matrix(x) } -> std::convertible_to<Matrix<S, M::state_dim, M::input_dim>>;
};

/// `y = h(x)` evaluated in scalar `S`: `output(x)` is h.
template <class M, class S>
concept OutputModelFor = Scalar<S> && requires(const M& m, const Vector<S, M::state_dim>& x) {
  { m.output(x) } -> std::convertible_to<Vector<S, M::output_dim>>;
};

/// Disturbance directions `q(x)` of `x' = f(x) + g(x) u + q(x) w`, evaluated in scalar `S`.
template <class M, class S>
concept DisturbedModelFor = Scalar<S> && requires(const M& m, const Vector<S, M::state_dim>& x) {
  { m.disturbance_matrix(x) } -> std::convertible_to<Matrix<S, M::state_dim, M::disturbance_dim>>;
};

/// `D(q) q'' + H(q, q') + G(q) = B u` evaluated in scalar `S`: `mass_matrix(q)` is D,
/// `bias_forces(q, q')` is H + G and `input_map()` is the constant B.
template <class M, class S>
concept LagrangianModelFor = Scalar<S> && requires(const M& m, const Vector<S, M::dof>& q) {
  { m.mass_matrix(q) } -> std::convertible_to<Matrix<S, M::dof, M::dof>>;
  { m.bias_forces(q, q) } -> std::convertible_to<Vector<S, M::dof>>;
  { m.input_map() } -> std::convertible_to<Matrix<double, M::dof, M::input_dim>>;
};

}  // namespace ctrlkit
