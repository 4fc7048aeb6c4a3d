// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// The first-order, input-affine form x' = f(x) + g(x) u, y = q of any `LagrangianModel`, in the
/// block state layout x = [q; q'] (default) or the paper's interleaved layout (θ1, θ1', θ2, …).

#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/concepts.hpp>
#include <ctrlkit/core/types.hpp>
#include <ctrlkit/models/concepts.hpp>
#include <ctrlkit/models/lagrangian.hpp>

namespace ctrlkit::models {

/// Order of the entries of a mechanical state vector with n coordinates.
enum class StateLayout {
  block,        ///< x = [q; q'] = (q1, …, qn, q1', …, qn'), the usual choice (and ctrlkit's default)
  interleaved,  ///< x = (q1, q1', q2, q2', …, qn, qn'), the biped paper's x_se (Section 2)
};

/// Index of q_i in a state of layout `L` (n coordinates).
[[nodiscard]] constexpr int position_index(StateLayout L, [[maybe_unused]] int n, int i) {
  return L == StateLayout::block ? i : 2 * i;
}
/// Index of q_i' in a state of layout `L` (n coordinates).
[[nodiscard]] constexpr int velocity_index(StateLayout L, int n, int i) {
  return L == StateLayout::block ? n + i : 2 * i + 1;
}

/// The state of layout `L` from positions `q` and velocities `qd`.
template <StateLayout L, class S, int N>
[[nodiscard]] Vector<S, 2 * N> make_state(const Vector<S, N>& q, const Vector<S, N>& qd) {
  Vector<S, 2 * N> x;
  for (int i = 0; i < N; ++i) {
    x(position_index(L, N, i)) = q(i);
    x(velocity_index(L, N, i)) = qd(i);
  }
  return x;
}

/// Reorders a block state [q; q'] into the interleaved layout (q1, q1', q2, q2', …).
template <class S, int M>
[[nodiscard]] Vector<S, M> interleave(const Vector<S, M>& x_block) {
  static_assert(M % 2 == 0, "ctrlkit::models::interleave: a mechanical state has an even size");
  constexpr int n = M / 2;
  Vector<S, M> x;
  for (int i = 0; i < n; ++i) {
    x(2 * i) = x_block(i);
    x(2 * i + 1) = x_block(n + i);
  }
  return x;
}

/// Reorders an interleaved state (q1, q1', q2, q2', …) into the block layout [q; q'].
template <class S, int M>
[[nodiscard]] Vector<S, M> deinterleave(const Vector<S, M>& x_interleaved) {
  static_assert(M % 2 == 0, "ctrlkit::models::deinterleave: a mechanical state has an even size");
  constexpr int n = M / 2;
  Vector<S, M> x;
  for (int i = 0; i < n; ++i) {
    x(i) = x_interleaved(2 * i);
    x(n + i) = x_interleaved(2 * i + 1);
  }
  return x;
}

/// A `LagrangianModel` as an input-affine system with output y = q:
///
///     x' = f(x) + g(x) u,   f(x) = (q', −M(q)⁻¹ bias(q, q')),   g(x) = (0, M(q)⁻¹ B),   y = h(x) = q,
///
/// with the rows placed according to `Layout`. Satisfies `ControlAffineSystem` (every member is
/// a template on the scalar, so Lie derivatives of f, g, h run through the model).
/// The relative degree of each output q_i is 2 and the decoupling matrix L_g L_f h is M⁻¹ B.
/// \tparam Model the mechanical model, \tparam Layout the state ordering (default block).
template <LagrangianModel Model, StateLayout Layout = StateLayout::block>
class FirstOrder {
 public:
  /// Number of generalized coordinates of the model.
  static constexpr int dof = Model::dof;
  /// Size of the state, 2 `dof`.
  static constexpr int state_dim = 2 * dof;
  /// Number of inputs.
  static constexpr int input_dim = Model::input_dim;
  /// Number of outputs (the positions).
  static constexpr int output_dim = dof;
  /// The state ordering.
  static constexpr StateLayout layout = Layout;

  /// The first-order form of `model`.
  explicit FirstOrder(Model model = Model()) : model_(std::move(model)) {}

  /// The underlying mechanical model.
  [[nodiscard]] const Model& model() const { return model_; }

  /// Positions q of a state x.
  template <Scalar S>
  [[nodiscard]] static Vector<S, dof> positions(const Vector<S, state_dim>& x) {
    Vector<S, dof> q;
    for (int i = 0; i < dof; ++i) q(i) = x(position_index(Layout, dof, i));
    return q;
  }
  /// Velocities q' of a state x.
  template <Scalar S>
  [[nodiscard]] static Vector<S, dof> velocities(const Vector<S, state_dim>& x) {
    Vector<S, dof> qd;
    for (int i = 0; i < dof; ++i) qd(i) = x(velocity_index(Layout, dof, i));
    return qd;
  }
  /// The state of this layout with positions q and velocities q'.
  template <Scalar S>
  [[nodiscard]] static Vector<S, state_dim> state(const Vector<S, dof>& q, const Vector<S, dof>& qd) {
    return make_state<Layout>(q, qd);
  }

  /// Drift f(x): (q', −M⁻¹ bias) in this layout.
  /// \throws ctrlkit::invalid_argument if x is not finite or M(q) is not positive definite.
  template <Scalar S>
  [[nodiscard]] Vector<S, state_dim> drift(const Vector<S, state_dim>& x) const {
    const Vector<S, dof> q = positions(x), qd = velocities(x);
    const Vector<S, input_dim> u = Vector<S, input_dim>::Constant(S(0));
    const Vector<S, dof> qdd = forward_dynamics(model_, q, qd, u);
    return state(qd, qdd);
  }

  /// Input matrix g(x): zero rows for q, M(q)⁻¹ B for q' (a Cholesky solve), `state_dim` x `input_dim`.
  /// \throws ctrlkit::invalid_argument if M(q) is not positive definite.
  template <Scalar S>
  [[nodiscard]] Matrix<S, state_dim, input_dim> input_matrix(const Vector<S, state_dim>& x) const {
    const Vector<S, dof> q = positions(x);
    Matrix<S, dof, dof> L = model_.mass_matrix(q);
    CTRLKIT_REQUIRE(ctrlkit::detail::cholesky_factor_in_place(L), "ctrlkit::models::FirstOrder::input_matrix",
                    "the mass matrix is not positive definite");
    Matrix<S, dof, input_dim> mib = model_.input_map().template cast<S>();
    ctrlkit::detail::cholesky_solve_in_place(L, mib);
    Matrix<S, state_dim, input_dim> g = Matrix<S, state_dim, input_dim>::Constant(S(0));
    for (int i = 0; i < dof; ++i) g.row(velocity_index(Layout, dof, i)) = mib.row(i);
    return g;
  }

  /// Output h(x) = q.
  template <Scalar S>
  [[nodiscard]] Vector<S, output_dim> output(const Vector<S, state_dim>& x) const {
    return positions(x);
  }

 private:
  Model model_;
};

}  // namespace ctrlkit::models
