// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// `ConstrainedLstsq`: SINDy least squares under linear equality constraints on the coefficients,
/// with optional sequential thresholding.

#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/QR>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/on_use.hpp>
#include <ctrlkit/core/status.hpp>
#include <ctrlkit/identification/sindy/optimizers/normal_equations.hpp>
#include <ctrlkit/identification/sindy/optimizers/optimizer_result.hpp>

namespace ctrlkit::identification::sindy {

/// min ||dX - Theta Xi||^2 subject to C vec(Xi) = d, with vec ordered target by target (entry
/// t p + j is Xi(j, t), the coefficient of feature j in equation t: PySINDy's `constraint_lhs`
/// column order for `coef_`). Solved exactly through the KKT system
/// [H C^T; C 0] [w; mu] = [B; d], H = blockdiag(G, ..., G), after scaling every feature to a unit Gram
/// diagonal. With `threshold > 0`, coefficients below it are removed and the problem re-solved until
/// the support settles (coefficients that appear in a constraint are never removed, so the
/// constraints stay satisfiable); the constraints hold exactly (to rounding) in the result.
struct ConstrainedLstsq {
  Eigen::MatrixXd lhs;     ///< C, r x (p m)
  Eigen::VectorXd rhs;     ///< d, r
  double threshold = 0.0;  ///< sequential-thresholding cut-off (0: plain constrained least squares)
  int max_iter = 20;       ///< thresholding iterations

  /// Solves on `ne`. \throws ctrlkit::invalid_argument if C or d have the wrong size or threshold < 0.
  template <class CompiledOnUse = void>
  [[nodiscard]] OptimizerResult operator()(const NormalEquations& ne) const {
    constexpr const char* fn = "ctrlkit::identification::sindy::ConstrainedLstsq";
    const int p = ne.features(), m = ne.targets(), nv = p * m;
    CTRLKIT_REQUIRE_SIZE(lhs, rhs.size(), nv, fn, "constraint lhs");
    CTRLKIT_REQUIRE_FINITE(lhs, fn, "constraint lhs");
    CTRLKIT_REQUIRE_FINITE(rhs, fn, "constraint rhs");
    CTRLKIT_REQUIRE(threshold >= 0.0 && std::isfinite(threshold) && max_iter >= 1, fn,
                    "need threshold >= 0 and max_iter >= 1, got ", threshold, ", ", max_iter);
    const on_use_t<Eigen::MatrixXd, CompiledOnUse> g = ne.gram();
    on_use_t<Eigen::VectorXd, CompiledOnUse> d(p);
    for (int j = 0; j < p; ++j) d(j) = g(j, j) > 0.0 ? 1.0 / std::sqrt(g(j, j)) : 1.0;
    std::vector<bool> active(std::size_t(nv), true), constrained(std::size_t(nv), false);
    for (int v = 0; v < nv; ++v) constrained[std::size_t(v)] = (lhs.col(v).array() != 0.0).any();
    on_use_t<OptimizerResult, CompiledOnUse> r;
    r.coefficients = on_use_t<Eigen::MatrixXd, CompiledOnUse>::Zero(p, m);
    bool settled = false;
    for (int k = 0; k < max_iter; ++k) {
      std::vector<int> vars;
      for (int v = 0; v < nv; ++v)
        if (active[std::size_t(v)]) vars.push_back(v);
      const int na = int(vars.size()), nc = int(rhs.size());
      on_use_t<Eigen::MatrixXd, CompiledOnUse> kkt =
          on_use_t<Eigen::MatrixXd, CompiledOnUse>::Zero(na + nc, na + nc);
      on_use_t<Eigen::VectorXd, CompiledOnUse> f(na + nc);
      for (int i = 0; i < na; ++i) {
        const int ti = vars[std::size_t(i)] / p, ji = vars[std::size_t(i)] % p;
        f(i) = d(ji) * ne.moment()(ji, ti);
        for (int l = 0; l < na; ++l) {
          const int tl = vars[std::size_t(l)] / p, jl = vars[std::size_t(l)] % p;
          if (ti == tl) kkt(i, l) = d(ji) * g(ji, jl) * d(jl);
        }
        for (int c = 0; c < nc; ++c) kkt(na + c, i) = kkt(i, na + c) = lhs(c, vars[std::size_t(i)]) * d(ji);
      }
      f.tail(nc) = rhs;
      const Eigen::FullPivLU<on_use_t<Eigen::MatrixXd, CompiledOnUse>> lu(kkt);
      on_use_t<Eigen::VectorXd, CompiledOnUse> sol;
      if (lu.isInvertible()) {
        sol = lu.solve(f);
        r.status = Status::success;
      } else {
        sol = kkt.completeOrthogonalDecomposition().solve(f);
        r.status = Status::rank_deficient;
      }
      r.rcond = lu.rcond();
      r.coefficients.setZero();
      for (int i = 0; i < na; ++i) {
        const int v = vars[std::size_t(i)];
        r.coefficients(v % p, v / p) = d(v % p) * sol(i);
      }
      ++r.iterations;
      bool changed = false;
      if (threshold > 0.0)
        for (int v : vars)
          if (!constrained[std::size_t(v)] && std::abs(r.coefficients(v % p, v / p)) < threshold) {
            active[std::size_t(v)] = false;
            changed = true;
          }
      if (!changed) {
        settled = true;
        break;
      }
    }
    r.support = r.coefficients.array() != 0.0;
    // The last solve ran on a support that thresholding then changed: not the fixed point promised.
    if (!settled && r.status == Status::success) r.status = Status::no_convergence;
    detail::reject_non_finite(r);
    return r;
  }
};

}  // namespace ctrlkit::identification::sindy
