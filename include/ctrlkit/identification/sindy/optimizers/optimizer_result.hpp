// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// `OptimizerResult`: what every SINDy optimizer returns.

#include <cmath>

#include <Eigen/Core>

#include <ctrlkit/core/on_use.hpp>
#include <ctrlkit/core/status.hpp>

namespace ctrlkit::identification::sindy {

/// Boolean p x m mask of the active coefficients.
using SupportMask = Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic>;

/// Sparse coefficients Xi (p features x m targets, so that Theta Xi ~ dX; PySINDy's `coef_` is
/// Xi^T) with their support and diagnostics.
struct OptimizerResult {
  Eigen::MatrixXd coefficients;  ///< Xi, p x m
  SupportMask support;           ///< Xi != 0, p x m
  int iterations = 0;            ///< thresholding / proximal iterations done
  /// `success`; `no_convergence` (iteration limit reached, result still usable; or the solves
  /// overflowed: coefficients and support zeroed, `rcond` = 0); `rank_deficient` (a least-squares
  /// problem that decided the result had a scaled normal matrix with rcond <= 1e-10, too close to
  /// singular for its solution to be trusted: minimum-norm solution).
  Status status = Status::success;
  double rcond =
      1.0;  ///< smallest reciprocal condition estimate of the (scaled) solves that decided the result
};

namespace detail {

/// The last guard of every optimizer: coefficients that came out non-finite (a solve that overflowed)
/// are not returned as an answer. They are zeroed with their support, `rcond` = 0 and the status becomes
/// `no_convergence`, so that "never NaN" holds whatever the solves did.
template <class CompiledOnUse = void>
void reject_non_finite(on_use_t<OptimizerResult, CompiledOnUse>& r) {
  bool finite = true;
  for (Eigen::Index i = 0; i < r.coefficients.size(); ++i)
    finite = finite && std::isfinite(r.coefficients.data()[i]);
  if (finite) return;
  r.coefficients.setZero();
  r.support.setConstant(false);
  r.rcond = 0.0;
  r.status = Status::no_convergence;
}

}  // namespace detail

}  // namespace ctrlkit::identification::sindy
