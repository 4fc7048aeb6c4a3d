// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// The outcome of a numerical computation that can fail for expected reasons.

#include <string_view>

namespace ctrlkit {

/// Expected numerical outcomes. Results carry one of these plus diagnostics instead of throwing
/// or returning NaN (see the style guide, section 5).
enum class Status {
  success,              ///< The computation succeeded.
  not_hurwitz,          ///< A matrix or polynomial that must be Hurwitz (or Schur) is not.
  singular,             ///< A matrix that must be invertible is singular to working precision.
  singular_decoupling,  ///< The decoupling matrix A(x) is singular or too ill-conditioned at x.
  rank_deficient,       ///< A regressor or data matrix does not have full column rank.
  no_convergence,       ///< An iteration stopped before meeting its tolerance.
  undefined_relative_degree,  ///< The (vector) relative degree is not defined at the point.
  integration_failure,  ///< The ODE integrator stopped before the final time.
  not_stabilisable,     ///< A mode outside the stability region is not reached by the input.
  not_detectable,       ///< A mode on the stability boundary is not seen by the cost or output.
  no_stabilising_solution,  ///< A Riccati equation has no stabilising solution.
  ill_conditioned,      ///< A result was computed, but fewer than half its digits can be trusted.
};

/// Human-readable name of a status, e.g. `"singular_decoupling"`.
[[nodiscard]] constexpr std::string_view to_string(Status s) noexcept {
  switch (s) {
    case Status::success: return "success";
    case Status::not_hurwitz: return "not_hurwitz";
    case Status::singular: return "singular";
    case Status::singular_decoupling: return "singular_decoupling";
    case Status::rank_deficient: return "rank_deficient";
    case Status::no_convergence: return "no_convergence";
    case Status::undefined_relative_degree: return "undefined_relative_degree";
    case Status::integration_failure: return "integration_failure";
    case Status::not_stabilisable: return "not_stabilisable";
    case Status::not_detectable: return "not_detectable";
    case Status::no_stabilising_solution: return "no_stabilising_solution";
    case Status::ill_conditioned: return "ill_conditioned";
  }
  return "unknown";
}

}  // namespace ctrlkit
