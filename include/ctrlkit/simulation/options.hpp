// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Integrator options and statistics of the CVODE-based simulator.

#include <cmath>
#include <string_view>

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>

namespace ctrlkit::simulation {

/// Default relative tolerance, the paper's choice for its closed-loop simulations.
inline constexpr double default_rtol = 1e-3;
/// Default absolute tolerance (every component), the paper's choice.
inline constexpr double default_atol = 1e-6;

/// CVODE's linear multistep family.
enum class Method {
  bdf,    ///< Backward differentiation formulas, orders 1-5: for stiff problems (the default).
  adams,  ///< Adams-Moulton, orders 1-12: for non-stiff problems.
};

/// How CVODE solves the implicit corrector equation of each step.
enum class Iteration {
  newton,      ///< Newton with a dense direct linear solver (needs the Jacobian; the default).
  functional,  ///< Fixed-point (functional) iteration: no Jacobian; only sensible with Adams on non-stiff
               ///< problems.
};

/// Where the Newton Jacobian df/dx comes from.
enum class Jacobian {
  /// Forward-mode AD (`ad::Dual`) when the right-hand side accepts an AD state vector; otherwise
  /// CVODE's internal difference quotients (the trajectory reports which one was used).
  automatic,
  /// Always CVODE's internal difference quotients, even when AD is possible.
  finite_difference,
};

/// Options of one integration. The defaults are BDF + Newton + dense direct solver with an AD
/// Jacobian and the paper's tolerances `rtol = 1e-3`, `atol = 1e-6`.
struct Options {
  Method method = Method::bdf;              ///< Multistep family.
  Iteration iteration = Iteration::newton;  ///< Corrector iteration.
  Jacobian jacobian = Jacobian::automatic;  ///< Source of the Newton Jacobian.
  double rtol = default_rtol;               ///< Relative tolerance, > 0.
  double atol = default_atol;   ///< Scalar absolute tolerance, >= 0 (used when `atol_vector` is empty).
  Eigen::VectorXd atol_vector;  ///< Per-component absolute tolerances (size = state size), or empty.
  /// Maximum internal steps between two output times (CVODE's mxstep): when that many steps have not
  /// reached the next output time, the integration stops with `CV_TOO_MUCH_WORK`. In a sampled-data
  /// loop the output times are the sample times; `integrate_steps` records every step, so it never
  /// applies there.
  long max_steps = 100000;
  double initial_step = 0.0;  ///< First step size; 0 lets CVODE estimate it.
  double max_step = 0.0;      ///< Upper bound on |h|; 0 means none.
  int max_order = 0;          ///< Maximum method order; 0 keeps CVODE's default (5 for BDF, 12 for Adams).
};

/// Integrator statistics, summed over every CVODE run of one simulation (a sampled-data loop
/// restarts CVODE at each sample).
struct Statistics {
  long steps = 0;                 ///< Internal steps taken.
  long rhs_evals = 0;             ///< Right-hand-side evaluations by the integrator (excluding those for
                                  ///< difference-quotient Jacobians).
  long rhs_evals_jacobian = 0;    ///< Right-hand-side evaluations spent on difference-quotient Jacobians.
  long jacobian_evals = 0;        ///< Jacobian evaluations (by AD or by difference quotients).
  long linear_setups = 0;         ///< Newton matrix factorizations.
  long error_test_failures = 0;   ///< Steps rejected by the local error test.
  long nonlinear_iterations = 0;  ///< Corrector iterations.
  long nonlinear_convergence_failures = 0;  ///< Corrector convergence failures.
  long restarts = 0;       ///< Re-initialisations (one per sample interval in a sampled-data loop).
  double last_step = 0.0;  ///< Last internal step size used.
};

namespace detail {
template <class CompiledOnUse = void>
void validate(const Options& o, Eigen::Index n, const char* func) {
  CTRLKIT_REQUIRE(o.rtol > 0.0 && std::isfinite(o.rtol), func, "rtol must be positive and finite, got ",
                  o.rtol);
  CTRLKIT_REQUIRE(o.atol >= 0.0 && std::isfinite(o.atol), func, "atol must be >= 0 and finite, got ", o.atol);
  if (o.atol_vector.size() != 0) {
    CTRLKIT_REQUIRE(o.atol_vector.size() == n, func, "atol_vector: expected ", n, " entries, got ",
                    o.atol_vector.size());
    CTRLKIT_REQUIRE(o.atol_vector.allFinite() && (o.atol_vector.array() >= 0.0).all(), func,
                    "atol_vector entries must be >= 0 and finite");
  }
  CTRLKIT_REQUIRE(o.max_steps > 0, func, "max_steps must be positive, got ", o.max_steps);
  CTRLKIT_REQUIRE(o.initial_step >= 0.0 && o.max_step >= 0.0, func, "initial_step and max_step must be >= 0");
  CTRLKIT_REQUIRE(o.max_order >= 0, func, "max_order must be >= 0, got ", o.max_order);
  CTRLKIT_REQUIRE(!(o.iteration == Iteration::functional && o.method == Method::bdf), func,
                  "functional iteration needs Method::adams (BDF is for stiff problems and needs Newton)");
}
}  // namespace detail

/// Name of a method, e.g. `"bdf"`.
[[nodiscard]] constexpr std::string_view to_string(Method m) noexcept {
  return m == Method::bdf ? "bdf" : "adams";
}

}  // namespace ctrlkit::simulation
