// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// `finite_difference`: time derivatives of sampled trajectories by 2nd- or 4th-order finite
/// differences, central inside and one-sided at the ends, for uniform or non-uniform time.

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/on_use.hpp>
#include <ctrlkit/identification/sindy/detail/check.hpp>

namespace ctrlkit::identification::sindy {

namespace detail {

/// Weights w of the first derivative at `z` from values at `nodes` (Fornberg's recursion):
/// f'(z) ~ sum_j w_j f(nodes_j), exact for polynomials of degree < nodes.size().
template <int M>
std::array<double, M> derivative_weights(const std::array<double, M>& nodes, double z) {
  std::array<std::array<double, 2>, M> c{};
  double c1 = 1.0, c4 = nodes[0] - z;
  c[0][0] = 1.0;
  for (int i = 1; i < M; ++i) {
    const int mn = std::min(i, 1);
    double c2 = 1.0;
    const double c5 = c4;
    c4 = nodes[std::size_t(i)] - z;
    for (int j = 0; j < i; ++j) {
      const double c3 = nodes[std::size_t(i)] - nodes[std::size_t(j)];
      c2 *= c3;
      if (j == i - 1) {
        for (int k = mn; k >= 1; --k)
          c[std::size_t(i)][std::size_t(k)] =
              c1 *
              (k * c[std::size_t(i - 1)][std::size_t(k - 1)] - c5 * c[std::size_t(i - 1)][std::size_t(k)]) /
              c2;
        c[std::size_t(i)][0] = -c1 * c5 * c[std::size_t(i - 1)][0] / c2;
      }
      for (int k = mn; k >= 1; --k)
        c[std::size_t(j)][std::size_t(k)] =
            (c4 * c[std::size_t(j)][std::size_t(k)] - k * c[std::size_t(j)][std::size_t(k - 1)]) / c3;
      c[std::size_t(j)][0] = c4 * c[std::size_t(j)][0] / c3;
    }
    c1 = c2;
  }
  std::array<double, M> w{};
  for (int j = 0; j < M; ++j) w[std::size_t(j)] = c[std::size_t(j)][1];
  return w;
}

template <int M, class CompiledOnUse = void>
void stencil_derivative(const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& x,
                        const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& t, Eigen::Index i,
                        Eigen::Index first, on_use_t<Eigen::MatrixXd, CompiledOnUse>& dx) {
  std::array<double, M> nodes{};
  for (int j = 0; j < M; ++j) nodes[std::size_t(j)] = t(first + j) - t(i);  // relative: better rounding
  const std::array<double, M> w = derivative_weights<M>(nodes, 0.0);
  dx.row(i).setZero();
  for (int j = 0; j < M; ++j) dx.row(i) += w[std::size_t(j)] * x.row(first + j);
}

}  // namespace detail

/// dx/dt of samples `x` (rows = samples, columns = variables) at uniform spacing `dt`, with
/// `order` 2 or 4: PySINDy's `FiniteDifference(order=2)` formulas for order 2 (central
/// (x[i+1] - x[i-1]) / (2 dt) inside, 3-point one-sided (-3 x0 + 4 x1 - x2) / (2 dt) at the ends),
/// and the 5-point central / one-sided formulas for order 4.
/// \throws ctrlkit::invalid_argument if `dt <= 0`, `order` is not 2 or 4, there are fewer than
/// order + 1 samples, or `x` is not finite.
template <class CompiledOnUse = void>
[[nodiscard]] on_use_t<Eigen::MatrixXd, CompiledOnUse> finite_difference(
    const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& x, double dt, int order = 2) {
  constexpr const char* fn = "ctrlkit::sindy::finite_difference";
  CTRLKIT_REQUIRE(dt > 0.0 && std::isfinite(dt), fn, "dt must be positive, got ", dt);
  CTRLKIT_REQUIRE(order == 2 || order == 4, fn, "order must be 2 or 4, got ", order);
  const Eigen::Index n = x.rows();
  CTRLKIT_REQUIRE(n >= order + 1, fn, "need at least ", order + 1, " samples, got ", n);
  ctrlkit::detail::require_finite(x, fn, "x");
  on_use_t<Eigen::MatrixXd, CompiledOnUse> dx(n, x.cols());
  if (order == 2) {
    dx.middleRows(1, n - 2) = (x.bottomRows(n - 2) - x.topRows(n - 2)) / (2.0 * dt);
    dx.row(0) = (-1.5 * x.row(0) + 2.0 * x.row(1) - 0.5 * x.row(2)) / dt;
    dx.row(n - 1) = (1.5 * x.row(n - 1) - 2.0 * x.row(n - 2) + 0.5 * x.row(n - 3)) / dt;
  } else {
    const double h = 12.0 * dt;
    dx.middleRows(2, n - 4) = (x.topRows(n - 4) - 8.0 * x.middleRows(1, n - 4) +
                               8.0 * x.middleRows(3, n - 4) - x.bottomRows(n - 4)) /
                              h;
    dx.row(0) = (-25.0 * x.row(0) + 48.0 * x.row(1) - 36.0 * x.row(2) + 16.0 * x.row(3) - 3.0 * x.row(4)) / h;
    dx.row(1) = (-3.0 * x.row(0) - 10.0 * x.row(1) + 18.0 * x.row(2) - 6.0 * x.row(3) + x.row(4)) / h;
    dx.row(n - 2) =
        (3.0 * x.row(n - 1) + 10.0 * x.row(n - 2) - 18.0 * x.row(n - 3) + 6.0 * x.row(n - 4) - x.row(n - 5)) /
        h;
    dx.row(n - 1) = (25.0 * x.row(n - 1) - 48.0 * x.row(n - 2) + 36.0 * x.row(n - 3) - 16.0 * x.row(n - 4) +
                     3.0 * x.row(n - 5)) /
                    h;
  }
  return dx;
}

/// dx/dt of samples `x` at strictly increasing, possibly non-uniform times `t`: Lagrange stencils
/// of 3 (order 2) or 5 (order 4) neighbouring points, centred inside and one-sided at the ends.
/// \throws ctrlkit::invalid_argument if `t` has not one entry per row of `x`, is not strictly
/// increasing, `order` is not 2 or 4, or there are too few samples.
template <class CompiledOnUse = void>
[[nodiscard]] on_use_t<Eigen::MatrixXd, CompiledOnUse> finite_difference(
    const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& x,
    const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& t, int order = 2) {
  constexpr const char* fn = "ctrlkit::sindy::finite_difference";
  CTRLKIT_REQUIRE(order == 2 || order == 4, fn, "order must be 2 or 4, got ", order);
  const Eigen::Index n = x.rows();
  CTRLKIT_REQUIRE(n >= order + 1, fn, "need at least ", order + 1, " samples, got ", n);
  ctrlkit::detail::require_time(t, n, fn);
  ctrlkit::detail::require_finite(x, fn, "x");
  on_use_t<Eigen::MatrixXd, CompiledOnUse> dx(n, x.cols());
  const Eigen::Index half = order / 2;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index first = std::clamp<Eigen::Index>(i - half, 0, n - 1 - order);
    if (order == 2)
      detail::stencil_derivative<3>(x, t, i, first, dx);
    else
      detail::stencil_derivative<5>(x, t, i, first, dx);
  }
  return dx;
}

}  // namespace ctrlkit::identification::sindy
