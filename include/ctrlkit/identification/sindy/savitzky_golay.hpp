// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Savitzky-Golay smoothing and PySINDy's `SmoothedFiniteDifference` (smooth, then differentiate).

#include <cmath>

#include <Eigen/Core>
#include <Eigen/QR>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/identification/sindy/detail/check.hpp>
#include <ctrlkit/identification/sindy/finite_difference.hpp>

namespace ctrlkit::identification::sindy {

/// Savitzky-Golay smoothing of each column of `x` (rows = uniformly spaced samples): the value at
/// each sample of the least-squares polynomial of degree `polyorder` through the `window`
/// surrounding samples. The first and last window/2 samples take the polynomial fitted to the
/// first (last) full window, as SciPy's `savgol_filter(mode="interp")`.
/// \throws ctrlkit::invalid_argument unless `window` is odd, polyorder < window <= rows.
template <class CompiledOnUse = void>
[[nodiscard]] Eigen::MatrixXd savitzky_golay_smooth(const Eigen::Ref<const Eigen::MatrixXd>& x,
                                                    int window = 11, int polyorder = 3) {
  constexpr const char* fn = "ctrlkit::sindy::savitzky_golay_smooth";
  CTRLKIT_REQUIRE(window >= 1 && window % 2 == 1, fn, "window must be odd and positive, got ", window);
  CTRLKIT_REQUIRE(polyorder >= 0 && polyorder < window, fn, "polyorder must be in [0, window), got ",
                  polyorder);
  CTRLKIT_REQUIRE(x.rows() >= window, fn, "need at least window = ", window, " samples, got ", x.rows());
  ctrlkit::detail::require_finite(x, fn, "x");
  const int h = window / 2;
  Eigen::MatrixXd a(window, polyorder + 1);  // Vandermonde on offsets -h..h
  for (int i = 0; i < window; ++i)
    for (int k = 0; k <= polyorder; ++k) a(i, k) = std::pow(double(i - h), k);
  // pinv(A): polynomial coefficients from window values; A pinv(A): fitted values at the offsets.
  const Eigen::MatrixXd pinv = a.colPivHouseholderQr().solve(Eigen::MatrixXd::Identity(window, window));
  const Eigen::MatrixXd fitted = a * pinv;  // window x window
  const Eigen::RowVectorXd centre = fitted.row(h);
  const Eigen::Index n = x.rows();
  Eigen::MatrixXd y(n, x.cols());
  for (Eigen::Index i = h; i < n - h; ++i) y.row(i) = centre * x.middleRows(i - h, window);
  y.topRows(h) = fitted.topRows(h) * x.topRows(window);
  y.bottomRows(h) = fitted.bottomRows(h) * x.bottomRows(window);
  return y;
}

/// PySINDy's `SmoothedFiniteDifference()`: `savitzky_golay_smooth(x, window, polyorder)` (PySINDy's
/// defaults 11 and 3), then `finite_difference(., dt, order)`. For noisy data.
/// \throws ctrlkit::invalid_argument as the two steps do.
template <class CompiledOnUse = void>
[[nodiscard]] Eigen::MatrixXd smoothed_finite_difference(const Eigen::Ref<const Eigen::MatrixXd>& x,
                                                         double dt, int window = 11, int polyorder = 3,
                                                         int order = 2) {
  return finite_difference(savitzky_golay_smooth(x, window, polyorder), dt, order);
}

}  // namespace ctrlkit::identification::sindy
