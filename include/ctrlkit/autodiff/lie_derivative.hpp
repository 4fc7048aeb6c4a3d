// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Automatic Lie derivatives of an input-affine model `x' = f(x) + g(x) u (+ q(x) w)`, `y = h(x)`:
/// `L_f^k h`, mixed `L_v L_f^k h` along the columns of g or q, gradients, and the decoupling matrix
/// `A(x)`, `b(x)` in one sweep (the controller's hot path). Lie brackets and the involutivity test are
/// in `ctrlkit/autodiff/lie_bracket.hpp`.
///
/// Algorithm (Taylor mode, as in Röbenack's Lie drivers): the Taylor coefficients of the solution
/// `x(t)` of `x' = f(x)` through `x(0) = x` are propagated sweep by sweep, `x_{d+1} = [f(x(t))]_d / (d+1)`,
/// and then `L_f^k h(x) = k! [h(x(t))]_k`. Mixed derivatives carry first-order duals on top: seeding
/// `x(0) = x + sum_j eps_j v_j(x)` gives `L_{v_j} L_f^k h` as the eps_j-derivative of `L_f^k h`.
/// The decoupling matrix seeds `x(0) = x + sum_j eps_j g_j(x)` with `Dual<S, m>` (one dual direction
/// per input) and needs the eps-parts only up to order `max r_i - 1`, so the last sweep runs on plain
/// values: for relative degree 2 the cost is one `Dual<S, m>` and one `Taylor<S, 1>` evaluation of f
/// plus one evaluation of g. (Treating u as a dual along `x' = f + g u` gives the same A and b where
/// r is the relative degree near x, but also needs g's derivative along f; it measured about 1.5x slower.)
///
/// Every function is templated on the scalar `S` of the state: `S = double`, or an AD type such as
/// `ad::Dual<double, n>` to differentiate the results once more (closed-loop Jacobians).
/// Models are value types exposing the member templates `drift(x)`, `input_matrix(x)`, `output(x)` and
/// optionally `disturbance_matrix(x)`, with `static constexpr int state_dim, input_dim, output_dim`
/// (and `disturbance_dim`). A dimension may be `Eigen::Dynamic`; the model then provides
/// `state_size()`, `input_size()`, `output_size()` (or `disturbance_size()`).

#include <array>
#include <cmath>
#include <cstddef>
#include <utility>

#include <Eigen/Core>

#include <ctrlkit/autodiff/detail/lie_detail.hpp>
#include <ctrlkit/autodiff/dual.hpp>
#include <ctrlkit/autodiff/taylor.hpp>
#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/concepts.hpp>
#include <ctrlkit/core/types.hpp>

namespace ctrlkit::ad {

/// A model the Lie calculus can differentiate: static `state_dim`, `input_dim`, `output_dim`, and
/// `drift`, `input_matrix`, `output` that evaluate in `double` (and, being templates, in every AD
/// scalar ctrlkit uses internally).
template <class M>
concept LieSystem = requires {
  { M::state_dim } -> std::convertible_to<int>;
  { M::input_dim } -> std::convertible_to<int>;
  { M::output_dim } -> std::convertible_to<int>;
}
&&ControlAffineModelFor<M, double>&& OutputModelFor<M, double>;

/// `L_f^k h_i(x)` for k = 0..K: entry (i, k), an `output_dim x (K+1)` matrix.
template <class S, int P, int K>
using LieTable = Matrix<S, P, K + 1>;

/// Mixed Lie derivatives along the columns `v_j` of a matrix field V: `along[k](i, j) = L_{v_j} L_f^k
/// h_i(x)`, plus the plain `lie(i, k) = L_f^k h_i(x)` that come with them at no extra cost.
template <class S, int P, int D, int K>
struct MixedLieDerivatives {
  LieTable<S, P, K> lie;                     ///< lie(i, k) = L_f^k h_i(x), k = 0..K
  std::array<Matrix<S, P, D>, K + 1> along;  ///< along[k](i, j) = L_{v_j} L_f^k h_i(x)
};

/// The controller's quantities for a relative-degree vector r (see `decoupling`).
template <class S, int P, int Mi, int K>
struct Decoupling {
  Matrix<S, P, Mi> A;          ///< decoupling matrix, A(i, j) = L_{g_j} L_f^{r_i - 1} h_i(x)
  Vector<S, P> b;              ///< b(i) = L_f^{r_i} h_i(x)
  Matrix<S, P, K> lie;         ///< lie(i, k) = L_f^k h_i(x) for k < r_i; zero for k >= r_i
  Eigen::Matrix<int, P, 1> r;  ///< the relative degrees used
  /// max over i, j and k < r_i - 1 of |L_{g_j} L_f^k h_i(x)|: zero (to rounding) when r is the
  /// relative degree at x. A large value means r is wrong there.
  double input_leakage = 0.0;
};

namespace detail {

template <class M>
struct DriftField {
  const M* model;
  template <class U, int N>
  [[nodiscard]] Vector<U, N> operator()(const Vector<U, N>& x) const {
    return model->drift(x);
  }
};

template <class M, class S>
void require_state(const M& model, const Vector<S, M::state_dim>& x, const char* func) {
  using std::isfinite;
  const int n = ctrlkit::detail::state_size(model);
  CTRLKIT_REQUIRE(x.size() == n, func, "x: expected ", n, " entries, got ", x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i)
    CTRLKIT_REQUIRE(isfinite(ad::scalar_value(x(i))), func, "x(", i, ") is not finite");
}

/// Mixed derivatives along D = V.cols() fixed directions in one dual sweep.
template <int K, class M, class S, int D>
[[nodiscard]] MixedLieDerivatives<S, M::output_dim, D, K> mixed_fixed(const M& model,
                                                                      const Vector<S, M::state_dim>& x,
                                                                      const Matrix<S, M::state_dim, D>& V) {
  using T = Dual<S, D>;
  const int p = ctrlkit::detail::output_size(model);
  const auto X =
      ctrlkit::detail::flow_coefficients<K>(DriftField<M>{&model}, ctrlkit::detail::seed_directions<D>(x, V));
  const Vector<Taylor<T, K>, M::output_dim> Y = model.output(ctrlkit::detail::taylor_vector<K>(X));
  MixedLieDerivatives<S, M::output_dim, D, K> r;
  r.lie.resize(p, K + 1);
  for (int k = 0; k <= K; ++k) {
    const double fk = ctrlkit::detail::factorial(k);
    auto& Ak = r.along[static_cast<std::size_t>(k)];
    Ak.resize(p, D);
    for (int i = 0; i < p; ++i) {
      r.lie(i, k) = fk * Y(i)[k].value();
      for (int j = 0; j < D; ++j) Ak(i, j) = fk * Y(i)[k].derivative(j);
    }
  }
  return r;
}

}  // namespace detail

/// `L_f^k h_i(x)` for every output i and k = 0..K, by K Taylor sweeps along the drift.
/// \tparam K highest order (any K >= 0; cost grows like K^3 model evaluations' worth of products).
/// \param model a `LieSystem`; \param x state (size `state_dim`), finite.
/// \return `output_dim x (K+1)` table, entry (i, k) = `L_f^k h_i(x)`; column 0 is h(x).
/// \throws ctrlkit::invalid_argument if x has the wrong size or a non-finite entry.
template <int K, LieSystem M, class S>
[[nodiscard]] LieTable<S, M::output_dim, K> lie_derivatives(const M& model,
                                                            const Vector<S, M::state_dim>& x) {
  static_assert(K >= 0, "ctrlkit::ad::lie_derivatives: the order K must be non-negative");
  detail::require_state(model, x, "ctrlkit::ad::lie_derivatives");
  const int p = ctrlkit::detail::output_size(model);
  const auto X = ctrlkit::detail::flow_coefficients<K>(detail::DriftField<M>{&model}, x);
  const Vector<Taylor<S, K>, M::output_dim> Y = model.output(ctrlkit::detail::taylor_vector<K>(X));
  LieTable<S, M::output_dim, K> L;
  L.resize(p, K + 1);
  for (int k = 0; k <= K; ++k)
    for (int i = 0; i < p; ++i) L(i, k) = ctrlkit::detail::factorial(k) * Y(i)[k];
  return L;
}

/// Mixed Lie derivatives `L_{v_j} L_f^k h_i(x)`, k = 0..K, along the columns v_j of a matrix V
/// evaluated at x (e.g. `model.input_matrix(x)`): `along[k](i, j) = grad(L_f^k h_i)(x) . v_j`.
/// \param model a `LieSystem`.
/// \param x state (size `state_dim`), finite.
/// \param V `state_dim x D` matrix of directions (D fixed or dynamic).
/// \throws ctrlkit::invalid_argument on a size mismatch or non-finite x.
template <int K, LieSystem M, class S, int D>
[[nodiscard]] MixedLieDerivatives<S, M::output_dim, D, K> directional_lie_derivatives(
    const M& model, const Vector<S, M::state_dim>& x, const Matrix<S, M::state_dim, D>& V) {
  constexpr const char* func = "ctrlkit::ad::directional_lie_derivatives";
  detail::require_state(model, x, func);
  CTRLKIT_REQUIRE(V.rows() == x.size(), func, "V: expected ", x.size(), " rows, got ", V.rows());
  if constexpr (D != Eigen::Dynamic) {
    return detail::mixed_fixed<K>(model, x, V);
  } else {
    // Directions known only at run time: one single-direction dual sweep per column.
    MixedLieDerivatives<S, M::output_dim, D, K> r;
    const int p = ctrlkit::detail::output_size(model);
    for (auto& Ak : r.along) Ak.resize(p, V.cols());
    r.lie = lie_derivatives<K>(model, x);
    for (Eigen::Index j = 0; j < V.cols(); ++j) {
      const Matrix<S, M::state_dim, 1> vj = V.col(j);
      const auto one = detail::mixed_fixed<K>(model, x, vj);
      for (int k = 0; k <= K; ++k)
        r.along[static_cast<std::size_t>(k)].col(j) = one.along[static_cast<std::size_t>(k)].col(0);
    }
    return r;
  }
}

/// `L_{g_j} L_f^k h_i(x)` for the columns g_j of `input_matrix(x)`, k = 0..K.
/// \throws ctrlkit::invalid_argument on a size mismatch or non-finite x.
template <int K, LieSystem M, class S>
[[nodiscard]] MixedLieDerivatives<S, M::output_dim, M::input_dim, K> input_lie_derivatives(
    const M& model, const Vector<S, M::state_dim>& x) {
  detail::require_state(model, x, "ctrlkit::ad::input_lie_derivatives");
  const Matrix<S, M::state_dim, M::input_dim> G = model.input_matrix(x);
  return directional_lie_derivatives<K>(model, x, G);
}

/// `L_{q_j} L_f^k h_i(x)` for the columns q_j of `disturbance_matrix(x)`, k = 0..K (the certificate's
/// disturbance gains). The model must provide `disturbance_matrix` and `disturbance_dim`.
/// \throws ctrlkit::invalid_argument on a size mismatch or non-finite x.
template <int K, LieSystem M, class S>
requires DisturbedModelFor<M, double>
[[nodiscard]] MixedLieDerivatives<S, M::output_dim, M::disturbance_dim, K> disturbance_lie_derivatives(
    const M& model, const Vector<S, M::state_dim>& x) {
  detail::require_state(model, x, "ctrlkit::ad::disturbance_lie_derivatives");
  const Matrix<S, M::state_dim, M::disturbance_dim> Q = model.disturbance_matrix(x);
  return directional_lie_derivatives<K>(model, x, Q);
}

/// Gradients of `L_f^k h_i` at x: `along[k].row(i) = d(L_f^k h_i)/dx (x)`, k = 0..K (directions e_1..e_n).
/// \throws ctrlkit::invalid_argument on a size mismatch or non-finite x.
template <int K, LieSystem M, class S>
[[nodiscard]] MixedLieDerivatives<S, M::output_dim, M::state_dim, K> lie_gradients(
    const M& model, const Vector<S, M::state_dim>& x) {
  detail::require_state(model, x, "ctrlkit::ad::lie_gradients");
  const Matrix<S, M::state_dim, M::state_dim> I =
      Matrix<S, M::state_dim, M::state_dim>::Identity(x.size(), x.size());
  return directional_lie_derivatives<K>(model, x, I);
}

/// The controller's hot path: for relative degrees r (1 <= r_i <= K), the decoupling matrix
/// `A(i, j) = L_{g_j} L_f^{r_i-1} h_i(x)`, `b(i) = L_f^{r_i} h_i(x)` and every `L_f^k h_i(x)`, k < r_i,
/// in one Taylor sweep along f from `x + sum_j eps_j g_j(x)` (see the file comment). The result is
/// exact for any r; it is the controller's `A`, `b` when r is the relative degree at x (find it with
/// `ctrlkit::control::relative_degree`; `input_leakage` is then zero).
/// \tparam K the largest relative degree (choose K = max r_i; sweeps run to K).
/// \param model a `LieSystem` with a fixed `input_dim`.
/// \param x state (size `state_dim`), finite.
/// \param r relative degrees, entries in [1, K].
/// \throws ctrlkit::invalid_argument on a size mismatch, non-finite x, or r_i outside [1, K].
template <int K, LieSystem M, class S>
[[nodiscard]] Decoupling<S, M::output_dim, M::input_dim, K> decoupling(
    const M& model, const Vector<S, M::state_dim>& x, const Eigen::Matrix<int, M::output_dim, 1>& r) {
  static_assert(K >= 1, "ctrlkit::ad::decoupling: the largest relative degree K must be at least 1");
  static_assert(M::input_dim != Eigen::Dynamic,
                "ctrlkit::ad::decoupling: the input dimension must be known at compile time (the input is a "
                "Dual<S, input_dim>); use input_lie_derivatives for models with a dynamic input_dim");
  constexpr const char* func = "ctrlkit::ad::decoupling";
  constexpr int N = M::state_dim, P = M::output_dim, Mi = M::input_dim;
  detail::require_state(model, x, func);
  const int n = static_cast<int>(x.size());
  const int p = ctrlkit::detail::output_size(model);
  CTRLKIT_REQUIRE(r.size() == p, func, "r: expected ", p, " entries, got ", r.size());
  for (int i = 0; i < p; ++i)
    CTRLKIT_REQUIRE(r(i) >= 1 && r(i) <= K, func, "r(", i, ") = ", r(i), " is outside [1, K = ", K, "]");

  // Flow of x(0) = x + sum_j eps_j g_j(x) along f: the eps_j-part of L_f^k h is L_{g_j} L_f^k h. The
  // eps-parts are needed up to order K - 1 only, so the last sweep runs on values.
  using E = Dual<S, Mi>;
  const Matrix<S, N, Mi> g0 = model.input_matrix(x);
  std::array<Vector<E, N>, K + 1> X;
  if constexpr (K == 2) {
    // Relative degree 2 (mechanical models with position outputs): one drift evaluation at
    // x + sum_j eps_j g_j + eps_f f(x) gives x_1 = f(x) with its g_j-derivatives and, from the eps_f
    // part, x_2 = (df/dx f) / 2: the coefficients of the sweeps below, with the drift instantiated
    // for one scalar type (Dual<S, m + 1>) instead of two (Dual<S, m> and Taylor<S, 1>), at the same
    // cost per call.
    const Vector<S, N> f0 = model.drift(x);
    Matrix<S, N, Mi + 1> directions(n, Mi + 1);
    directions << g0, f0;
    const Vector<Dual<S, Mi + 1>, N> F = model.drift(ctrlkit::detail::seed_directions<Mi + 1>(x, directions));
    X[0] = ctrlkit::detail::seed_directions<Mi>(x, g0);
    X[1].resize(n);
    X[2].resize(n);
    for (int i = 0; i < n; ++i) {
      X[1](i) = E(F(i).value());
      for (int j = 0; j < Mi; ++j) X[1](i).derivative(j) = F(i).derivative(j);
      X[2](i) = E(F(i).derivative(Mi) / 2.0);
    }
  } else {
    const auto low = ctrlkit::detail::flow_coefficients<K - 1>(detail::DriftField<M>{&model},
                                                               ctrlkit::detail::seed_directions<Mi>(x, g0));
    for (int k = 0; k < K; ++k) X[static_cast<std::size_t>(k)] = low[static_cast<std::size_t>(k)];
    if constexpr (K == 1) {
      const Vector<S, N> f0 = model.drift(x);
      X[1] = f0.template cast<E>();
    } else {
      std::array<Vector<S, N>, K> V;
      for (int k = 0; k < K; ++k) {
        V[static_cast<std::size_t>(k)].resize(n);
        for (int i = 0; i < n; ++i)
          V[static_cast<std::size_t>(k)](i) = X[static_cast<std::size_t>(k)](i).value();
      }
      const Vector<Taylor<S, K - 1>, N> F = model.drift(ctrlkit::detail::taylor_vector<K - 1>(V));
      X[K].resize(n);
      for (int i = 0; i < n; ++i) X[K](i) = E(F(i)[K - 1] / double(K));
    }
  }

  const Vector<Taylor<E, K>, P> Y = model.output(ctrlkit::detail::taylor_vector<K>(X));
  Decoupling<S, P, Mi, K> out;
  out.A.resize(p, Mi);
  out.b.resize(p);
  out.lie = Matrix<S, P, K>::Zero(p, K);
  out.r = r;
  double leak = 0.0;
  for (int i = 0; i < p; ++i) {
    for (int k = 0; k < r(i); ++k) out.lie(i, k) = ctrlkit::detail::factorial(k) * Y(i)[k].value();
    for (int k = 0; k + 1 < r(i); ++k)
      for (int j = 0; j < Mi; ++j)
        leak =
            std::max(leak, std::abs(ctrlkit::detail::factorial(k) * ad::scalar_value(Y(i)[k].derivative(j))));
    const double fa = ctrlkit::detail::factorial(r(i) - 1);
    out.b(i) = fa * double(r(i)) * Y(i)[r(i)].value();
    for (int j = 0; j < Mi; ++j) out.A(i, j) = fa * Y(i)[r(i) - 1].derivative(j);
  }
  out.input_leakage = leak;
  return out;
}

/// `decoupling` with every relative degree equal to K (e.g. K = 2 for a mechanical model with
/// position outputs).
/// \throws ctrlkit::invalid_argument on a size mismatch or non-finite x.
template <int K, LieSystem M, class S>
[[nodiscard]] Decoupling<S, M::output_dim, M::input_dim, K> decoupling(const M& model,
                                                                       const Vector<S, M::state_dim>& x) {
  const Eigen::Matrix<int, M::output_dim, 1> r =
      Eigen::Matrix<int, M::output_dim, 1>::Constant(ctrlkit::detail::output_size(model), K);
  return decoupling<K>(model, x, r);
}

}  // namespace ctrlkit::ad
