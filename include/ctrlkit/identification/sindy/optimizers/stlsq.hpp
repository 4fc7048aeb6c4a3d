// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// `Stlsq`: sequentially thresholded (ridge) least squares, PySINDy's default optimizer, on the
/// Gram matrices (each iteration costs O(p^3), independent of the sample count).

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/on_use.hpp>
#include <ctrlkit/core/status.hpp>
#include <ctrlkit/identification/sindy/detail/subset_solve.hpp>
#include <ctrlkit/identification/sindy/optimizers/normal_equations.hpp>
#include <ctrlkit/identification/sindy/optimizers/optimizer_result.hpp>

namespace ctrlkit::identification::sindy {

namespace detail {

/// Least-squares refit (alpha = 0) of every target on its support (`unbias`); updates `r`.
template <class CompiledOnUse = void>
void unbias(const on_use_t<Eigen::MatrixXd, CompiledOnUse>& g,
            const on_use_t<Eigen::MatrixXd, CompiledOnUse>& b, on_use_t<OptimizerResult, CompiledOnUse>& r) {
  for (int t = 0; t < int(b.cols()); ++t) {
    const std::vector<int> idx = ctrlkit::detail::support_indices(r.support.col(t));
    r.coefficients.col(t).setZero();
    if (idx.empty()) continue;
    const ctrlkit::detail::SubsetSolve s = ctrlkit::detail::solve_subset(g, b.col(t), idx, 0.0);
    for (std::size_t i = 0; i < idx.size(); ++i) r.coefficients(idx[i], t) = s.w(Eigen::Index(i));
    r.rcond = std::min(r.rcond, s.rcond);
    if (s.rank_deficient) r.status = Status::rank_deficient;
  }
}

/// Column norms ||Theta_j|| from the Gram diagonal; throws on a zero column (normalize_columns).
template <class CompiledOnUse = void>
on_use_t<Eigen::VectorXd, CompiledOnUse> column_norms(const on_use_t<Eigen::MatrixXd, CompiledOnUse>& g,
                                                      const char* fn) {
  on_use_t<Eigen::VectorXd, CompiledOnUse> n = g.diagonal().cwiseMax(0.0).cwiseSqrt();
  for (Eigen::Index j = 0; j < n.size(); ++j)
    CTRLKIT_REQUIRE(n(j) > 0.0, fn, "normalize_columns: feature ", j, " is identically zero");
  return n;
}

}  // namespace detail

/// Sequentially thresholded least squares with PySINDy's semantics (`pysindy.STLSQ`):
/// 1. start from the full support; 2. for each target, ridge-regress on its support,
///    min ||y - Theta_S w||^2 + alpha ||w||^2 (no 1/N scaling, as scikit-learn's `ridge_regression`),
///    and keep the coefficients with |w| >= threshold; 3. stop when no coefficient was removed
///    (support unchanged) or after `max_iter` iterations; 4. if `unbias`, refit each target by
///    ordinary least squares on its final support. With `normalize_columns`, the regression runs on
///    Theta's columns divided by their 2-norms (so the threshold applies to the scaled
///    coefficients) and the result is scaled back, as in PySINDy.
/// Differences from PySINDy: the least-squares refit solves the (diagonally scaled) normal equations
/// instead of an SVD of Theta_S, equal to ~cond(Theta_S)^2 eps (see `NormalEquations`); PySINDy
/// doubles alpha when SciPy warns of an ill-conditioned solve, ctrlkit keeps alpha and reports
/// `rcond`/`Status::rank_deficient`; PySINDy's first support-change test compares with an initial
/// least-squares guess, assumed here to have no exactly-zero entry.
struct Stlsq {
  double threshold = 0.1;          ///< minimum |coefficient| kept (>= 0)
  double alpha = 0.05;             ///< ridge weight (>= 0)
  int max_iter = 20;               ///< maximum thresholding iterations (>= 1)
  bool normalize_columns = false;  ///< threshold the coefficients of 2-norm-scaled features
  bool unbias = true;              ///< final unregularised refit on the support

  /// Runs STLSQ on the statistics `ne`. \throws ctrlkit::invalid_argument on negative threshold or
  /// alpha, `max_iter < 1`, or (with `normalize_columns`) an identically zero feature.
  template <class CompiledOnUse = void>
  [[nodiscard]] OptimizerResult operator()(const NormalEquations& ne) const {
    constexpr const char* fn = "ctrlkit::identification::sindy::Stlsq";
    CTRLKIT_REQUIRE(threshold >= 0.0 && std::isfinite(threshold), fn, "threshold must be >= 0, got ",
                    threshold);
    CTRLKIT_REQUIRE(alpha >= 0.0 && std::isfinite(alpha), fn, "alpha must be >= 0, got ", alpha);
    CTRLKIT_REQUIRE(max_iter >= 1, fn, "max_iter must be >= 1, got ", max_iter);
    // Plain loops on MatrixXd and the mask (the same arithmetic as the diagonal products and selects
    // they replace): each Eigen expression type would be compiled into every program calling a fit.
    on_use_t<Eigen::MatrixXd, CompiledOnUse> g = ne.gram();
    on_use_t<Eigen::MatrixXd, CompiledOnUse> b = ne.moment();
    const int p = int(g.rows()), m = int(b.cols());
    on_use_t<Eigen::VectorXd, CompiledOnUse> scale = on_use_t<Eigen::VectorXd, CompiledOnUse>::Ones(p);
    if (normalize_columns) {
      const on_use_t<Eigen::VectorXd, CompiledOnUse> norms = detail::column_norms(g, fn);
      for (int j = 0; j < p; ++j) scale(j) = 1.0 / norms(j);
      for (int j = 0; j < p; ++j)
        for (int i = 0; i < p; ++i) g(i, j) = scale(i) * g(i, j) * scale(j);
      for (int t = 0; t < m; ++t)
        for (int i = 0; i < p; ++i) b(i, t) = scale(i) * b(i, t);
    }
    on_use_t<OptimizerResult, CompiledOnUse> r;
    r.coefficients = on_use_t<Eigen::MatrixXd, CompiledOnUse>::Zero(p, m);
    on_use_t<SupportMask, CompiledOnUse> ind = on_use_t<SupportMask, CompiledOnUse>::Constant(p, m, true);
    on_use_t<SupportMask, CompiledOnUse> previous =
        ind;  // PySINDy: pattern of the initial least-squares guess
    const auto active = [&ind] {
      Eigen::Index c = 0;
      for (Eigen::Index i = 0; i < ind.size(); ++i) c += ind.data()[i] ? 1 : 0;
      return c;
    };
    bool converged = false;
    bool loop_rank_deficient = false;  // a ridge solve of the last iteration (the one that chose the support)
    double loop_rcond = 1.0;
    for (int k = 0; k < max_iter; ++k) {
      r.coefficients.setZero();
      if (active() == 0) {
        converged = true;
        break;
      }
      loop_rank_deficient = false;
      loop_rcond = 1.0;
      for (int t = 0; t < m; ++t) {
        const std::vector<int> idx = ctrlkit::detail::support_indices(ind.col(t));
        if (idx.empty()) continue;
        const ctrlkit::detail::SubsetSolve s = ctrlkit::detail::solve_subset(g, b.col(t), idx, alpha);
        loop_rank_deficient = loop_rank_deficient || s.rank_deficient;
        loop_rcond = std::min(loop_rcond, s.rcond);
        for (std::size_t i = 0; i < idx.size(); ++i) r.coefficients(idx[i], t) = s.w(Eigen::Index(i));
        for (int j = 0; j < p; ++j) {
          ind(j, t) = std::abs(r.coefficients(j, t)) >= threshold;
          if (!ind(j, t)) r.coefficients(j, t) = 0.0;
        }
      }
      ++r.iterations;
      bool same = true;  // the pattern of nonzero coefficients equals the previous iteration's
      for (int t = 0; t < m; ++t)
        for (int j = 0; j < p; ++j) {
          const bool nonzero = r.coefficients(j, t) != 0.0;
          same = same && nonzero == previous(j, t);
          previous(j, t) = nonzero;
        }
      if (active() == Eigen::Index(p) * m || same) {
        converged = true;
        break;
      }
    }
    r.support.resize(p, m);
    for (int t = 0; t < m; ++t)
      for (int j = 0; j < p; ++j) r.support(j, t) = std::abs(r.coefficients(j, t)) > 1e-14;
    // The support was chosen from the last iteration's solves: a minimum-norm fallback there makes the
    // selection (and, without `unbias`, the returned values) one of many equally good answers.
    r.rcond = loop_rcond;
    if (loop_rank_deficient) r.status = Status::rank_deficient;
    if (unbias) detail::unbias(g, b, r);
    if (!converged && r.status == Status::success) r.status = Status::no_convergence;
    for (int t = 0; t < m; ++t)
      for (int j = 0; j < p; ++j) {
        r.coefficients(j, t) = scale(j) * r.coefficients(j, t);
        r.support(j, t) = r.coefficients(j, t) != 0.0;
      }
    detail::reject_non_finite(r);
    return r;
  }
};

}  // namespace ctrlkit::identification::sindy
