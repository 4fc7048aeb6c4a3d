// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// `fit`: SINDy regression of derivatives (or next states) on a feature library, for one or several
/// trajectories, with any Gram-based optimizer; the data pass is chunked and accumulates
/// `NormalEquations`, and ill-conditioned final supports are refit by QR on the data.

#include <algorithm>
#include <concepts>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/on_use.hpp>
#include <ctrlkit/core/status.hpp>
#include <ctrlkit/identification/sindy/detail/subset_solve.hpp>
#include <ctrlkit/identification/sindy/differentiation/finite_difference.hpp>
#include <ctrlkit/identification/sindy/differentiation/savitzky_golay.hpp>
#include <ctrlkit/identification/sindy/feature_library/feature_library.hpp>
#include <ctrlkit/identification/sindy/model.hpp>
#include <ctrlkit/identification/sindy/optimizers/normal_equations.hpp>
#include <ctrlkit/identification/sindy/optimizers/optimizer_result.hpp>
#include <ctrlkit/identification/sindy/optimizers/stlsq.hpp>

namespace ctrlkit::identification::sindy {

/// An optimizer that turns accumulated normal equations into sparse coefficients
/// (`Stlsq`, `Sr3`, `ConstrainedLstsq`).
template <class O>
concept GramOptimizer = requires(const O& o, const NormalEquations& ne) {
  { o(ne) } -> std::convertible_to<OptimizerResult>;
};

/// Options of `fit` that do not belong to an optimizer.
struct FitOptions {
  Eigen::Index chunk_rows = 4096;  ///< samples per library evaluation block (memory O(chunk p))
  /// Refit a target's final support by column-pivoted QR on Theta_S when the scaled normal matrix's
  /// reciprocal condition estimate is below this (cond(Theta_S)^2 > 1e10: the normal equations would
  /// lose more than ~6 digits), or when its normal-equation solve is rank deficient (`solve_subset`); the
  /// QR ranks then decide `rank_deficient`. 0 disables the refit. Only batch fits can refit (streams keep
  /// no data).
  double qr_refit_rcond = 1e-10;
};

/// A fitted model with the optimizer's diagnostics and the statistics it was fitted from.
struct SindyFit {
  SindyModel model;           ///< the identified model
  OptimizerResult optimizer;  ///< coefficients, support, iterations, status, rcond
  bool qr_refit = false;      ///< whether some target was refit by QR
};

namespace detail {

/// Adds Theta(z) and y to `ne` in chunks. `theta` holds one chunk's Theta; it is resized only when too
/// small, so a caller that keeps it (a stream) allocates it once.
template <class CompiledOnUse = void>
void accumulate(NormalEquations& ne, const FeatureLibrary& lib,
                const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& z,
                const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& y, Eigen::Index chunk,
                on_use_t<Eigen::MatrixXd, CompiledOnUse>& theta) {
  chunk = std::max<Eigen::Index>(1, std::min(chunk, z.rows()));
  if (theta.rows() < chunk || theta.cols() != lib.size()) theta.resize(chunk, lib.size());
  for (Eigen::Index r = 0; r < z.rows(); r += chunk) {
    const Eigen::Index n = std::min(chunk, z.rows() - r);
    lib.evaluate(z.middleRows(r, n), theta.topRows(n));
    ne.add(theta.topRows(n), y.middleRows(r, n));
  }
}

/// Adds Theta(z) and the second-order differences of z's first `n` columns at spacing `dt` to `ne`,
/// chunk by chunk, without forming the N x n derivative matrix: the formulas of `finite_difference(.,
/// dt, 2)` (central inside, 3-point one-sided at the two ends), evaluated on the chunk while its
/// samples are in cache. Requires z.rows() >= 3.
template <class CompiledOnUse = void>
void accumulate_differences(NormalEquations& ne, const FeatureLibrary& lib,
                            const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& z, int n,
                            double dt, Eigen::Index chunk) {
  const Eigen::Index rows = z.rows();
  chunk = std::max<Eigen::Index>(1, std::min(chunk, rows));
  on_use_t<Eigen::MatrixXd, CompiledOnUse> theta(chunk, lib.size()), dx(chunk, n);
  for (Eigen::Index r = 0; r < rows; r += chunk) {
    const Eigen::Index k = std::min(chunk, rows - r);
    lib.evaluate(z.middleRows(r, k), theta.topRows(k));
    const Eigen::Index lo = std::max<Eigen::Index>(r, 1), hi = std::min(r + k, rows - 1);  // central rows
    for (int c = 0; c < n; ++c) {  // the arithmetic of finite_difference(., dt, 2), column by column
      // One vectorised column expression (a plain loop here does not vectorise: dx might alias z).
      if (hi > lo)
        dx.col(c).segment(lo - r, hi - lo) =
            (z.col(c).segment(lo + 1, hi - lo) - z.col(c).segment(lo - 1, hi - lo)) / (2.0 * dt);
      if (r == 0) dx(0, c) = (-1.5 * z(0, c) + 2.0 * z(1, c) - 0.5 * z(2, c)) / dt;
      if (r + k == rows)
        dx(k - 1, c) = (1.5 * z(rows - 1, c) - 2.0 * z(rows - 2, c) + 0.5 * z(rows - 3, c)) / dt;
    }
    CTRLKIT_REQUIRE_FINITE(dx.topRows(k), "ctrlkit::identification::sindy::fit", "derivatives");
    ne.add(theta.topRows(k), dx.topRows(k));
  }
}

/// Whether some target's final support is conditioned badly enough for `qr_refit`.
template <class CompiledOnUse = void>
bool refit_needed(const on_use_t<OptimizerResult, CompiledOnUse>& r, const NormalEquations& ne,
                  double rcond_limit) {
  if (rcond_limit <= 0.0) return false;
  const on_use_t<Eigen::MatrixXd, CompiledOnUse> g = ne.gram();
  for (int t = 0; t < int(r.coefficients.cols()); ++t) {
    const std::vector<int> idx = ctrlkit::detail::support_indices<CompiledOnUse>(r.support.col(t));
    if (idx.empty()) continue;
    const ctrlkit::detail::SubsetSolve s =
        ctrlkit::detail::solve_subset<CompiledOnUse>(g, ne.moment().col(t), idx, 0.0);
    if (s.rcond < rcond_limit || s.rank_deficient) return true;
  }
  return false;
}

/// Rejects data that cannot identify the library: fewer samples than features, non-finite features,
/// sums of products that overflow, and a constant feature next to another constant feature (e.g. the
/// bias) — an exact duplicate.
template <class CompiledOnUse = void>
void check_statistics(const NormalEquations& ne, const FeatureLibrary& lib, const char* fn) {
  CTRLKIT_REQUIRE(ne.rows() >= ne.features(), fn, "fewer samples (", ne.rows(), ") than library features (",
                  ne.features(), ")");
  int first_constant = -1;
  for (int j = 0; j < ne.features(); ++j) {
    CTRLKIT_REQUIRE(std::isfinite(ne.feature_min()(j)) && std::isfinite(ne.feature_max()(j)), fn, "feature '",
                    lib.name(j), "' is not finite on the data");
    if (ne.feature_min()(j) != ne.feature_max()(j)) continue;
    CTRLKIT_REQUIRE(first_constant < 0, fn, "feature '", lib.name(j),
                    "' is constant on the data and duplicates ", "the constant feature '",
                    lib.name(first_constant), "'; drop the bias or the variable");
    first_constant = j;
  }
  // Finite data whose products or their sums pass 1.8e308: the fit would be Inf, NaN or silently zero.
  CTRLKIT_REQUIRE(ne.gram().allFinite() && ne.moment().allFinite() && ne.target_energy().allFinite(), fn,
                  "data: too large in magnitude, the sums of products of the features and derivatives "
                  "overflow the double range (beyond 1.8e308); scale the data or the time");
}

/// QR refit on the data (batch only) of the supports whose normal equations are ill-conditioned (rcond
/// below `rcond_limit`) or rank deficient (`solve_subset`); the QR ranks then decide `rank_deficient`.
template <class CompiledOnUse = void>
bool qr_refit(on_use_t<OptimizerResult, CompiledOnUse>& r, const NormalEquations& ne,
              const FeatureLibrary& lib,
              const std::vector<const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>*>& zs,
              const std::vector<const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>*>& ys,
              double rcond_limit) {
  if (rcond_limit <= 0.0) return false;
  const on_use_t<Eigen::MatrixXd, CompiledOnUse> g = ne.gram();
  bool any = false, all_full_rank = true;
  for (int t = 0; t < int(r.coefficients.cols()); ++t) {
    const std::vector<int> idx = ctrlkit::detail::support_indices<CompiledOnUse>(r.support.col(t));
    if (idx.empty()) continue;
    const ctrlkit::detail::SubsetSolve s =
        ctrlkit::detail::solve_subset<CompiledOnUse>(g, ne.moment().col(t), idx, 0.0);
    if (s.rcond >= rcond_limit && !s.rank_deficient) continue;
    on_use_t<Eigen::MatrixXd, CompiledOnUse> a(ne.rows(), Eigen::Index(idx.size())), y(ne.rows(), 1);
    Eigen::Index row = 0;
    for (std::size_t k = 0; k < zs.size(); ++k) {
      const on_use_t<Eigen::MatrixXd, CompiledOnUse> theta = lib.evaluate(*zs[k]);
      for (std::size_t i = 0; i < idx.size(); ++i)
        a.block(row, Eigen::Index(i), theta.rows(), 1) = theta.col(idx[i]);
      y.block(row, 0, theta.rows(), 1) = ys[k]->col(t);
      row += theta.rows();
    }
    const ctrlkit::detail::MinNormSolve w = ctrlkit::detail::min_norm_solve<CompiledOnUse>(a, y);
    r.coefficients.col(t).setZero();
    for (std::size_t i = 0; i < idx.size(); ++i) r.coefficients(idx[i], t) = w.x(Eigen::Index(i), 0);
    if (w.rank < Eigen::Index(idx.size())) {
      r.status = Status::rank_deficient;
      all_full_rank = false;
    }
    any = true;
  }
  // Every support whose normal equations were too close to singular now has a full-rank QR solution on
  // the data: the optimizer's `rank_deficient` no longer describes the returned coefficients.
  if (any && all_full_rank && r.status == Status::rank_deficient) r.status = Status::success;
  return any;
}

}  // namespace detail

namespace detail {

/// The batch fit over trajectories given by reference (no copies of the data).
template <class Optimizer>
SindyFit fit_refs(const FeatureLibrary& lib,
                  const std::vector<const Eigen::Ref<const on_use_t<Eigen::MatrixXd, Optimizer>>*>& zs,
                  const std::vector<const Eigen::Ref<const on_use_t<Eigen::MatrixXd, Optimizer>>*>& ys,
                  const Optimizer& opt, const FitOptions& options) {
  constexpr const char* fn = "ctrlkit::identification::sindy::fit";
  CTRLKIT_REQUIRE(!zs.empty() && zs.size() == ys.size(), fn,
                  "expected as many derivative blocks as trajectories (", zs.size(), "), got ", ys.size());
  const int n = int(ys.front()->cols());
  CTRLKIT_REQUIRE(n >= 1 && n <= lib.inputs(), fn, "derivatives: expected 1..", lib.inputs(),
                  " columns, got ", n);
  NormalEquations ne(lib.size(), n);
  for (std::size_t k = 0; k < zs.size(); ++k) {
    const Eigen::Ref<const on_use_t<Eigen::MatrixXd, Optimizer>>& z = *zs[k];
    const Eigen::Ref<const on_use_t<Eigen::MatrixXd, Optimizer>>& dx = *ys[k];
    CTRLKIT_REQUIRE(z.cols() == lib.inputs(), fn, "trajectory ", k, ": expected ", lib.inputs(),
                    " columns (states and inputs), got ", z.cols());
    CTRLKIT_REQUIRE_SIZE(dx, z.rows(), n, fn, "derivatives");
    CTRLKIT_REQUIRE_FINITE(z, fn, "data");
    CTRLKIT_REQUIRE_FINITE(dx, fn, "derivatives");
    on_use_t<Eigen::MatrixXd, Optimizer> theta;
    accumulate<on_use_t<void, Optimizer>>(ne, lib, z, dx, options.chunk_rows, theta);
  }
  check_statistics<on_use_t<void, Optimizer>>(ne, lib, fn);
  on_use_t<OptimizerResult, Optimizer> r = opt(ne);
  const bool refit = qr_refit<on_use_t<void, Optimizer>>(r, ne, lib, zs, ys, options.qr_refit_rcond);
  r.support = r.coefficients.array() != 0.0;
  SindyModel model(lib, r.coefficients, n);
  return {std::move(model), std::move(r), refit};
}

}  // namespace detail

/// Fits x' = Xi^T Theta(z) to several trajectories: `z[k]` holds trajectory k's samples of the
/// library inputs (states, then inputs u for SINDYc; rows = samples) and `dx[k]` its derivatives
/// (rows = samples, columns = states). The statistics are summed over trajectories, so the fit
/// never differentiates across a trajectory boundary.
/// \throws ctrlkit::invalid_argument on shape mismatch, non-finite data, fewer samples than features
/// or a constant feature duplicating the bias.
template <GramOptimizer Optimizer = Stlsq>
[[nodiscard]] SindyFit fit_trajectories(const FeatureLibrary& lib,
                                        const std::vector<on_use_t<Eigen::MatrixXd, Optimizer>>& z,
                                        const std::vector<on_use_t<Eigen::MatrixXd, Optimizer>>& dx,
                                        const Optimizer& opt = {}, const FitOptions& options = {}) {
  std::vector<Eigen::Ref<const on_use_t<Eigen::MatrixXd, Optimizer>>> zr(z.begin(), z.end()),
      yr(dx.begin(), dx.end());
  std::vector<const Eigen::Ref<const on_use_t<Eigen::MatrixXd, Optimizer>>*> zs, ys;
  for (const auto& r : zr) zs.push_back(&r);
  for (const auto& r : yr) ys.push_back(&r);
  return detail::fit_refs(lib, zs, ys, opt, options);
}

/// Fits x' = Xi^T Theta(z) to one trajectory with given derivatives `dx` (user-supplied, or from
/// `finite_difference`, `smoothed_finite_difference`, `spectral_derivative`). See `fit_trajectories`.
template <GramOptimizer Optimizer = Stlsq>
[[nodiscard]] SindyFit fit(const FeatureLibrary& lib,
                           const Eigen::Ref<const on_use_t<Eigen::MatrixXd, Optimizer>>& z,
                           const Eigen::Ref<const on_use_t<Eigen::MatrixXd, Optimizer>>& dx,
                           const Optimizer& opt = {}, const FitOptions& options = {}) {
  return detail::fit_refs(lib, {&z}, {&dx}, opt, options);
}

/// PySINDy's `SINDy().fit(x, t=dt)`: derivatives of the first `state_dim` columns of `z` by
/// second-order finite differences at spacing `dt` (`finite_difference(., dt, 2)`), then `fit`. The
/// differences are fused into the Gram pass (no N x state_dim derivative matrix is formed).
/// \throws ctrlkit::invalid_argument as `finite_difference` and `fit` do.
template <GramOptimizer Optimizer = Stlsq>
[[nodiscard]] SindyFit fit(const FeatureLibrary& lib,
                           const Eigen::Ref<const on_use_t<Eigen::MatrixXd, Optimizer>>& z, int state_dim,
                           double dt, const Optimizer& opt = {}, const FitOptions& options = {}) {
  constexpr const char* fn = "ctrlkit::identification::sindy::fit";
  CTRLKIT_REQUIRE(state_dim >= 1 && state_dim <= z.cols(), fn, "state_dim must be in [1, ", z.cols(),
                  "], got ", state_dim);
  // The checks of finite_difference<on_use_t<void, Optimizer>>(z.leftCols(state_dim), dt) and of fit(lib, z,
  // dx), in that order; the differences themselves are formed chunk by chunk inside the Gram pass.
  constexpr const char* fd = "ctrlkit::identification::sindy::finite_difference";
  CTRLKIT_REQUIRE(dt > 0.0 && std::isfinite(dt), fd, "dt must be positive, got ", dt);
  CTRLKIT_REQUIRE(z.rows() >= 3, fd, "need at least 3 samples, got ", z.rows());
  CTRLKIT_REQUIRE_FINITE(z.leftCols(state_dim), fd, "x");
  CTRLKIT_REQUIRE(z.cols() == lib.inputs(), fn, "trajectory 0: expected ", lib.inputs(),
                  " columns (states and inputs), got ", z.cols());
  CTRLKIT_REQUIRE_FINITE(z, fn, "data");
  NormalEquations ne(lib.size(), state_dim);
  detail::accumulate_differences<on_use_t<void, Optimizer>>(ne, lib, z, state_dim, dt, options.chunk_rows);
  detail::check_statistics<on_use_t<void, Optimizer>>(ne, lib, fn);
  on_use_t<OptimizerResult, Optimizer> r = opt(ne);
  bool refit = false;
  if (detail::refit_needed<on_use_t<void, Optimizer>>(
          r, ne, options.qr_refit_rcond)) {  // rare: only then form the derivatives
    const on_use_t<Eigen::MatrixXd, Optimizer> dx =
        finite_difference<on_use_t<void, Optimizer>>(z.leftCols(state_dim), dt);
    const Eigen::Ref<const on_use_t<Eigen::MatrixXd, Optimizer>> dxr(dx);
    refit = detail::qr_refit<on_use_t<void, Optimizer>>(r, ne, lib, {&z}, {&dxr}, options.qr_refit_rcond);
  }
  r.support = r.coefficients.array() != 0.0;
  SindyModel model(lib, r.coefficients, state_dim);
  return {std::move(model), std::move(r), refit};
}

/// Savitzky-Golay settings of `fit_smoothed` (PySINDy's `SmoothedFiniteDifference` defaults).
struct Smoothing {
  int window = 11;    ///< odd number of samples of each local polynomial fit
  int polyorder = 3;  ///< degree of the local polynomial (< window)
};

/// PySINDy's `SINDy(differentiation_method=SmoothedFiniteDifference()).fit(x, t=dt)`, for noisy data:
/// the first `state_dim` columns of `z` are smoothed by `savitzky_golay_smooth(., s.window,
/// s.polyorder)`, differentiated by second-order finite differences at spacing `dt`, and the library is
/// evaluated on the *smoothed* states (PySINDy's `save_smooth=True`), so the noise enters neither the
/// derivatives nor the regressors unfiltered. Further columns (inputs u) are used as given. See
/// docs/sindy.md, "Noisy data", for choosing the window and the threshold.
/// \throws ctrlkit::invalid_argument as `savitzky_golay_smooth` and `fit` do.
template <GramOptimizer Optimizer = Stlsq>
[[nodiscard]] SindyFit fit_smoothed(const FeatureLibrary& lib,
                                    const Eigen::Ref<const on_use_t<Eigen::MatrixXd, Optimizer>>& z,
                                    int state_dim, double dt, const Optimizer& opt = {},
                                    const Smoothing& s = {}, const FitOptions& options = {}) {
  CTRLKIT_REQUIRE(state_dim >= 1 && state_dim <= z.cols(), "ctrlkit::identification::sindy::fit_smoothed",
                  "state_dim must be in [1, ", z.cols(), "], got ", state_dim);
  on_use_t<Eigen::MatrixXd, Optimizer> zs = z;
  zs.leftCols(state_dim) =
      savitzky_golay_smooth<on_use_t<void, Optimizer>>(z.leftCols(state_dim), s.window, s.polyorder);
  const on_use_t<Eigen::MatrixXd, Optimizer> dx =
      finite_difference<on_use_t<void, Optimizer>>(zs.leftCols(state_dim), dt);
  return fit(lib, zs, dx, opt, options);
}

/// Discrete-time SINDy, x_{k+1} = Xi^T Theta(x_k, u_k): regresses rows 1..N-1 of the first
/// `state_dim` columns of `z` on Theta of rows 0..N-2.
template <GramOptimizer Optimizer = Stlsq>
[[nodiscard]] SindyFit fit_discrete(const FeatureLibrary& lib,
                                    const Eigen::Ref<const on_use_t<Eigen::MatrixXd, Optimizer>>& z,
                                    int state_dim, const Optimizer& opt = {},
                                    const FitOptions& options = {}) {
  CTRLKIT_REQUIRE(state_dim >= 1 && state_dim <= z.cols() && z.rows() >= 2,
                  "ctrlkit::identification::sindy::fit_discrete", "need state_dim in [1, ", z.cols(),
                  "] and >= 2 samples, got state_dim ", state_dim, " and ", z.rows(), " samples");
  const Eigen::Index n = z.rows() - 1;
  SindyFit f = fit(lib, z.topRows(n), z.bottomRows(n).leftCols(state_dim), opt, options);
  return {SindyModel(lib, f.model.coefficients(), state_dim, true), std::move(f.optimizer), f.qr_refit};
}

}  // namespace ctrlkit::identification::sindy
