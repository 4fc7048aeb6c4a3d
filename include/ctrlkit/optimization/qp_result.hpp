// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Settings, status and result of the convex QP solver (`QpSolver`).

#include <string_view>

#include <Eigen/Core>

namespace ctrlkit::optimization {

/// Outcome of a QP solve. The QP is  minimise ½ xᵀPx + qᵀx  subject to  l ≤ Ax ≤ u.
enum class QpStatus {
  solved,             ///< KKT conditions hold to the requested tolerance.
  primal_infeasible,  ///< No x satisfies l ≤ Ax ≤ u; `QpResult::y` is a certificate.
  dual_infeasible,    ///< The objective is unbounded below; `QpResult::x` is a certificate.
  no_convergence,     ///< The iteration limit was reached; `QpResult::x` is the last iterate.
  non_convex,         ///< P + σI + Aᵀdiag(ρ)A is not positive definite: P is not positive semidefinite.
};

/// Human-readable name of a status, e.g. `"primal_infeasible"`.
[[nodiscard]] constexpr std::string_view to_string(QpStatus s) noexcept {
  switch (s) {
    case QpStatus::solved:
      return "solved";
    case QpStatus::primal_infeasible:
      return "primal_infeasible";
    case QpStatus::dual_infeasible:
      return "dual_infeasible";
    case QpStatus::no_convergence:
      return "no_convergence";
    case QpStatus::non_convex:
      return "non_convex";
  }
  return "unknown";
}

/// Algorithm of `QpSolver`.
enum class QpMethod {
  automatic,   ///< Dual active set when P is positive definite, ADMM otherwise or if it fails.
  active_set,  ///< Goldfarb–Idnani dual active set (P must be positive definite).
  admm,        ///< OSQP-type ADMM with a cached factorisation, ρ adaptation and polishing.
};

/// Human-readable name of a method.
[[nodiscard]] constexpr std::string_view to_string(QpMethod m) noexcept {
  switch (m) {
    case QpMethod::automatic:
      return "automatic";
    case QpMethod::active_set:
      return "active_set";
    case QpMethod::admm:
      return "admm";
  }
  return "unknown";
}

/// Options of `QpSolver`. Defaults suit dense MPC and DeePC problems of up to a few hundred variables.
struct QpSettings {
  QpMethod method = QpMethod::automatic;  ///< Algorithm.
  bool warm_start =
      true;  ///< Start each solve from the previous solution (or the one given to `warm_start`).

  // Dual active set.
  double active_set_tolerance = 1e-10;   ///< Constraint violation accepted, relative to max(1, |bound|).
  int active_set_max_iterations = 1000;  ///< Limit on added plus dropped constraints per solve.
  /// Cold starts begin from the rows that the equality-constrained minimiser violates (then drop those
  /// with negative multipliers) instead of an empty working set.
  bool active_set_initial_guess = true;

  // ADMM (Stellato et al., "OSQP", Math. Prog. Comp. 2020).
  double eps_abs = 1e-6;                ///< Absolute tolerance on the primal and dual residuals (∞-norm).
  double eps_rel = 1e-6;                ///< Relative tolerance on the residuals.
  double eps_primal_infeasible = 1e-7;  ///< Tolerance of the primal infeasibility test.
  double eps_dual_infeasible = 1e-7;    ///< Tolerance of the dual infeasibility test.
  int max_iterations = 10000;           ///< ADMM iteration limit.
  int check_interval = 5;       ///< Residuals and infeasibility are tested every this many iterations.
  double rho = 0.1;             ///< Initial ADMM penalty (inequality rows; equality rows use 1e3 ρ).
  double sigma = 1e-6;          ///< Regularisation of the x-update (makes PSD P workable).
  double alpha = 1.6;           ///< Over-relaxation in (0, 2).
  bool adaptive_rho = true;     ///< Rebalance ρ from the residual ratio (refactorises).
  int scaling_iterations = 10;  ///< Ruiz equilibration sweeps (0: no scaling).
  bool polish = true;           ///< Finish ADMM with a KKT solve on the guessed active set (high accuracy).
  int polish_refinements = 3;   ///< Iterative-refinement steps of the polishing solve.
};

/// Result of `QpSolver::solve`. y follows the sign convention Px + q + Aᵀy = 0, y_i > 0 where the upper
/// bound is active and y_i < 0 where the lower one is. Never NaN.
struct QpResult {
  Eigen::VectorXd x;  ///< Primal solution (n); for `dual_infeasible` a direction d with Pd = 0, qᵀd < 0, Ad ∈
                      ///< recession cone.
  Eigen::VectorXd
      y;  ///< Multipliers (m); for `primal_infeasible` a certificate Aᵀy = 0, uᵀy₊ + lᵀy₋ < 0, ‖y‖∞ = 1.
  QpStatus status = QpStatus::no_convergence;  ///< Outcome.
  QpMethod method = QpMethod::automatic;       ///< Algorithm that produced x (`active_set` or `admm`).
  int iterations = 0;                          ///< Active-set changes, or ADMM iterations.
  bool polished = false;                       ///< ADMM: the polishing KKT solve was accepted.
  int active_constraints = 0;                  ///< Rows with y_i ≠ 0 (active set at the solution).
  double primal_residual = 0.0;                ///< ‖Ax − Π_[l,u](Ax)‖∞.
  double dual_residual = 0.0;                  ///< ‖Px + q + Aᵀy‖∞.
  double objective = 0.0;  ///< ½xᵀPx + qᵀx (+∞ if primal infeasible, −∞ if unbounded).
};

}  // namespace ctrlkit::optimization
