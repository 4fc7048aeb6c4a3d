// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Internals of the Lie calculus: model sizes, seeding, and the Taylor-mode propagation of the flow.

#include <array>
#include <cstddef>
#include <utility>

#include <Eigen/Core>

#include <ctrlkit/autodiff/dual.hpp>
#include <ctrlkit/autodiff/taylor.hpp>
#include <ctrlkit/core/types.hpp>

namespace ctrlkit::detail {

/// The state size of a model: `M::state_dim`, or `m.state_size()` when that is `Eigen::Dynamic`.
template <class M>
[[nodiscard]] constexpr int state_size(const M& m) {
  if constexpr (M::state_dim == Eigen::Dynamic)
    return static_cast<int>(m.state_size());
  else
    return (void)m, M::state_dim;
}
/// The input size: `M::input_dim`, or `m.input_size()` when dynamic.
template <class M>
[[nodiscard]] constexpr int input_size(const M& m) {
  if constexpr (M::input_dim == Eigen::Dynamic)
    return static_cast<int>(m.input_size());
  else
    return (void)m, M::input_dim;
}
/// The output size: `M::output_dim`, or `m.output_size()` when dynamic.
template <class M>
[[nodiscard]] constexpr int output_size(const M& m) {
  if constexpr (M::output_dim == Eigen::Dynamic)
    return static_cast<int>(m.output_size());
  else
    return (void)m, M::output_dim;
}
/// The disturbance size: `M::disturbance_dim`, or `m.disturbance_size()` when dynamic.
template <class M>
[[nodiscard]] constexpr int disturbance_size(const M& m) {
  if constexpr (M::disturbance_dim == Eigen::Dynamic)
    return static_cast<int>(m.disturbance_size());
  else
    return (void)m, M::disturbance_dim;
}

/// `k!` as a double.
[[nodiscard]] constexpr double factorial(int k) {
  double r = 1.0;
  for (int j = 2; j <= k; ++j) r *= double(j);
  return r;
}

/// x + sum_j eps_j V(:, j) as a vector of `Dual<T, D>` (D = number of columns of V).
template <int D, class T, int N, class DerivedV>
[[nodiscard]] Vector<ad::Dual<T, D>, N> seed_directions(const Vector<T, N>& x,
                                                        const Eigen::MatrixBase<DerivedV>& V) {
  Vector<ad::Dual<T, D>, N> r;
  r.resize(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    r(i) = ad::Dual<T, D>(x(i));
    for (int j = 0; j < D; ++j) r(i).derivative(j) = V(i, j);
  }
  return r;
}

/// The Taylor polynomial vector x_0 + x_1 t + ... + x_D t^D from the first D+1 coefficients.
template <int D, class T, int N, std::size_t L>
[[nodiscard]] Vector<ad::Taylor<T, D>, N> taylor_vector(const std::array<Vector<T, N>, L>& X) {
  static_assert(D < static_cast<int>(L), "ctrlkit: internal: not enough Taylor coefficients");
  Vector<ad::Taylor<T, D>, N> r;
  r.resize(X[0].size());
  for (Eigen::Index i = 0; i < X[0].size(); ++i)
    for (int k = 0; k <= D; ++k) r(i)[k] = X[static_cast<std::size_t>(k)](i);
  return r;
}

/// Taylor coefficients x_0..x_K of the solution of x' = F(x), x(0) = x0, by K sweeps: sweep D evaluates
/// F on degree-D polynomials, and x_{D+1} = [F(x(t))]_D / (D+1). `field` is a generic callable on
/// `Vector<U, N>` for any scalar U.
template <int K, class T, int N, class Field>
[[nodiscard]] std::array<Vector<T, N>, K + 1> flow_coefficients(const Field& field, const Vector<T, N>& x0) {
  std::array<Vector<T, N>, K + 1> X;
  X[0] = x0;
  if constexpr (K >= 1) X[1] = field(x0);
  [&]<int... D>(std::integer_sequence<int, D...>) {
    (
        [&] {
          constexpr int d = D + 1;  // sweeps 1..K-1
          const Vector<ad::Taylor<T, d>, N> F = field(taylor_vector<d>(X));
          X[static_cast<std::size_t>(d + 1)].resize(x0.size());
          for (Eigen::Index i = 0; i < x0.size(); ++i)
            X[static_cast<std::size_t>(d + 1)](i) = F(i)[d] / double(d + 1);
        }(),
        ...);
  }
  (std::make_integer_sequence<int, (K >= 2 ? K - 1 : 0)>{});
  return X;
}

}  // namespace ctrlkit::detail
