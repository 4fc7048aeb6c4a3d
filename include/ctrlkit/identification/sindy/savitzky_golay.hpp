// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Savitzky-Golay smoothing and PySINDy's `SmoothedFiniteDifference` (smooth, then differentiate).

#include <cmath>

#include <Eigen/Core>
#include <Eigen/QR>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/on_use.hpp>
#include <ctrlkit/identification/sindy/detail/check.hpp>
#include <ctrlkit/identification/sindy/finite_difference.hpp>

namespace ctrlkit::identification::sindy {

/// Savitzky-Golay smoothing of each column of `x` (rows = uniformly spaced samples): the value at
/// each sample of the least-squares polynomial of degree `polyorder` through the `window`
/// surrounding samples. The first and last window/2 samples take the polynomial fitted to the
/// first (last) full window, as SciPy's `savgol_filter(mode="interp")`.
/// \throws ctrlkit::invalid_argument unless `window` is odd, polyorder < window <= rows.
template <class CompiledOnUse = void>
[[nodiscard]] on_use_t<Eigen::MatrixXd, CompiledOnUse> savitzky_golay_smooth(
    const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& x, int window = 11, int polyorder = 3) {
  constexpr const char* fn = "ctrlkit::sindy::savitzky_golay_smooth";
  CTRLKIT_REQUIRE(window >= 1 && window % 2 == 1, fn, "window must be odd and positive, got ", window);
  CTRLKIT_REQUIRE(polyorder >= 0 && polyorder < window, fn, "polyorder must be in [0, window), got ",
                  polyorder);
  CTRLKIT_REQUIRE(x.rows() >= window, fn, "need at least window = ", window, " samples, got ", x.rows());
  ctrlkit::detail::require_finite<CompiledOnUse>(x, fn, "x");
  const int h = window / 2;
  on_use_t<Eigen::MatrixXd, CompiledOnUse> a(window, polyorder + 1);  // Vandermonde on offsets -h..h
  for (int i = 0; i < window; ++i)
    for (int k = 0; k <= polyorder; ++k) a(i, k) = std::pow(double(i - h), k);
  // pinv(A): polynomial coefficients from window values; A pinv(A): fitted values at the offsets.
  const on_use_t<Eigen::MatrixXd, CompiledOnUse> pinv =
      a.colPivHouseholderQr().solve(on_use_t<Eigen::MatrixXd, CompiledOnUse>::Identity(window, window));
  const on_use_t<Eigen::MatrixXd, CompiledOnUse> fitted = a * pinv;  // window x window
  const on_use_t<Eigen::RowVectorXd, CompiledOnUse> centre = fitted.row(h);
  const Eigen::Index n = x.rows();
  on_use_t<Eigen::MatrixXd, CompiledOnUse> y(n, x.cols());
  for (Eigen::Index i = h; i < n - h; ++i) y.row(i) = centre * x.middleRows(i - h, window);
  y.topRows(h) = fitted.topRows(h) * x.topRows(window);
  y.bottomRows(h) = fitted.bottomRows(h) * x.bottomRows(window);
  return y;
}

/// PySINDy's `SmoothedFiniteDifference()`: `savitzky_golay_smooth(x, window, polyorder)` (PySINDy's
/// defaults 11 and 3), then `finite_difference(., dt, order)`. For noisy data.
/// \throws ctrlkit::invalid_argument as the two steps do.
template <class CompiledOnUse = void>
[[nodiscard]] on_use_t<Eigen::MatrixXd, CompiledOnUse> smoothed_finite_difference(
    const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& x, double dt, int window = 11,
    int polyorder = 3, int order = 2) {
  return finite_difference<CompiledOnUse>(savitzky_golay_smooth<CompiledOnUse>(x, window, polyorder), dt,
                                          order);
}

}  // namespace ctrlkit::identification::sindy
