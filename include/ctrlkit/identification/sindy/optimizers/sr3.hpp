// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// `Sr3`: sparse relaxed regularised regression (Champion et al. 2019; PySINDy's `SR3`) with an L0
/// or L1 penalty, on the Gram matrices.

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/on_use.hpp>
#include <ctrlkit/core/status.hpp>
#include <ctrlkit/identification/sindy/detail/subset_solve.hpp>
#include <ctrlkit/identification/sindy/optimizers/normal_equations.hpp>
#include <ctrlkit/identification/sindy/optimizers/optimizer_result.hpp>
#include <ctrlkit/identification/sindy/optimizers/stlsq.hpp>

namespace ctrlkit::identification::sindy {

/// SR3: min over (Xi, W) of 1/2 ||dX - Theta Xi||^2 + lambda R(W) + 1/(2 nu) ||Xi - W||^2,
/// alternating Xi = (G + I/nu)^(-1) (B + W/nu) (one Cholesky factorisation for all iterations) and
/// W = prox(Xi). As in PySINDy, `threshold` is the prox's cut-off: L0 keeps |xi| > threshold
/// (lambda = threshold^2 / (2 nu)); L1 soft-thresholds by `threshold` (lambda = threshold / nu).
/// Starts from the least-squares solution; stops when ||W_k - W_{k-1}||^2 / nu < tol. The result is
/// W, refit by least squares on its support when `unbias` (PySINDy's default).
struct Sr3 {
  /// The sparsity penalty R.
  enum class Penalty {
    l0,  ///< number of nonzeros (hard thresholding)
    l1,  ///< sum of |w| (soft thresholding)
  };
  double threshold = 0.1;         ///< prox cut-off (>= 0)
  double nu = 1.0;                ///< relaxation (> 0)
  Penalty penalty = Penalty::l0;  ///< R
  int max_iter = 30;              ///< iteration limit
  double tol = 1e-5;              ///< convergence tolerance on ||W_k - W_{k-1}||^2 / nu
  bool unbias = true;             ///< least-squares refit on the final support

  /// Runs SR3 on `ne`. \throws ctrlkit::invalid_argument on a bad option.
  template <class CompiledOnUse = void>
  [[nodiscard]] OptimizerResult operator()(const NormalEquations& ne) const {
    constexpr const char* fn = "ctrlkit::identification::sindy::Sr3";
    // Finite options only: nu = +inf would pass `nu > 0` and turn the relaxation off (1/nu = 0).
    CTRLKIT_REQUIRE(threshold >= 0.0 && std::isfinite(threshold), fn,
                    "threshold: expected finite and >= 0, got ", threshold);
    CTRLKIT_REQUIRE(nu > 0.0 && std::isfinite(nu), fn, "nu: expected finite and > 0, got ", nu);
    CTRLKIT_REQUIRE(max_iter >= 1 && tol > 0.0 && std::isfinite(tol), fn,
                    "max_iter, tol: expected max_iter >= 1 and a finite tol > 0, got ", max_iter, ", ", tol);
    const on_use_t<Eigen::MatrixXd, CompiledOnUse> g = ne.gram();
    const on_use_t<Eigen::MatrixXd, CompiledOnUse>& b = ne.moment();
    const int p = int(g.rows()), m = int(b.cols());
    std::vector<int> all(static_cast<std::size_t>(p));
    for (int j = 0; j < p; ++j) all[std::size_t(j)] = j;
    on_use_t<OptimizerResult, CompiledOnUse> r;
    on_use_t<Eigen::MatrixXd, CompiledOnUse> w(p, m);
    for (int t = 0; t < m; ++t) {
      const ctrlkit::detail::SubsetSolve s = ctrlkit::detail::solve_subset(g, b.col(t), all, 0.0);
      w.col(t) = s.w;
      // A minimum-norm start is one of many least-squares solutions: the L0 iteration may settle on a
      // different support from another of them.
      r.rcond = std::min(r.rcond, s.rcond);
      if (s.rank_deficient) r.status = Status::rank_deficient;
    }
    on_use_t<Eigen::MatrixXd, CompiledOnUse> a = g;
    a.diagonal().array() += 1.0 / nu;
    // G + I/nu is positive definite in exact arithmetic; rounding (G far larger than 1/nu) can still
    // break the factorisation, and then no iteration can run.
    const Eigen::LLT<on_use_t<Eigen::MatrixXd, CompiledOnUse>> llt(a);
    if (llt.info() != Eigen::Success) {
      r.coefficients = on_use_t<Eigen::MatrixXd, CompiledOnUse>::Zero(p, m);
      r.support = r.coefficients.array() != 0.0;
      r.rcond = 0.0;
      r.status = Status::no_convergence;
      return r;
    }
    bool converged = false;
    for (int k = 0; k < max_iter; ++k) {
      const on_use_t<Eigen::MatrixXd, CompiledOnUse> xi = llt.solve(b + w / nu);
      on_use_t<Eigen::MatrixXd, CompiledOnUse> w_new = xi;
      if (penalty == Penalty::l0) {
        w_new = (xi.array().abs() > threshold).select(xi, 0.0);
      } else {
        w_new = xi.array().sign() * (xi.array().abs() - threshold).max(0.0);
      }
      const double change = (w_new - w).squaredNorm() / nu;
      w = w_new;
      ++r.iterations;
      if (change < tol) {
        converged = true;
        break;
      }
    }
    r.coefficients = w;
    r.support = w.array() != 0.0;
    if (unbias) detail::unbias(g, b, r);
    r.support = r.coefficients.array() != 0.0;
    if (!converged && r.status == Status::success) r.status = Status::no_convergence;
    detail::reject_non_finite(r);
    return r;
  }
};

}  // namespace ctrlkit::identification::sindy
