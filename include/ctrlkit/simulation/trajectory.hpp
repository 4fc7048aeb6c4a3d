// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// The result of a simulation: samples, integrator status and statistics.

#include <string>
#include <vector>

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/status.hpp>
#include <ctrlkit/core/types.hpp>
#include <ctrlkit/simulation/options.hpp>

namespace ctrlkit::simulation {

/// Samples `(t_k, x_k)` of an integration plus its outcome.
///
/// Failure policy: an integrator failure is an expected numerical outcome, so the functions that
/// return a Trajectory do not throw for it. They return `status = Status::integration_failure`,
/// CVODE's raw `cvode_flag` (< 0), the time reached `t_reached`, and a `message` that names the
/// flag, the time and a hint; the samples up to the failure are kept and the last sample is the
/// state at `t_reached`. Callers who prefer an exception call `throw_if_failed()` (or `value()`),
/// which throws `ctrlkit::numerical_error` with that same message. An exception thrown by the
/// user's model or controller is a different matter: it propagates out of the simulation call.
/// \tparam N state dimension (may be `dynamic`).
template <int N>
struct Trajectory {
  std::vector<double> t;             ///< Output times, increasing; `t.front()` is the initial time.
  std::vector<Vector<double, N>> x;  ///< States at the output times.
  Status status = Status::success;   ///< `success`, `integration_failure`, or see `simulate_closed_loop`.
  int cvode_flag = 0;           ///< CVODE's last return flag (>= 0 on success, e.g. `CV_TOO_MUCH_WORK` = -1).
  double t_reached = 0.0;       ///< Time the integrator reached (the final time on success).
  std::string message;          ///< On failure: "CVODE failed with <FLAG> (<flag>) at t = ...: <hint>".
  Statistics stats;             ///< Integrator statistics.
  bool jacobian_by_ad = false;  ///< True when the Newton Jacobian came from automatic differentiation.

  /// True when the integration reached the final time.
  [[nodiscard]] bool ok() const noexcept { return status == Status::success; }

  /// Returns `*this` on success.
  /// \throws ctrlkit::numerical_error carrying `message` when the integration failed.
  const Trajectory& throw_if_failed() const {
    if (!ok()) throw numerical_error(message);
    return *this;
  }

  /// The final state on success.
  /// \throws ctrlkit::numerical_error carrying `message` when the integration failed.
  [[nodiscard]] const Vector<double, N>& value() const { return throw_if_failed().x.back(); }

  /// The states as an n x K matrix, one column per output time.
  [[nodiscard]] Eigen::MatrixXd states() const {
    const Eigen::Index n = x.empty() ? 0 : x.front().size();
    Eigen::MatrixXd X(n, static_cast<Eigen::Index>(x.size()));
    for (std::size_t k = 0; k < x.size(); ++k) X.col(static_cast<Eigen::Index>(k)) = x[k];
    return X;
  }
};

/// A closed-loop trajectory: the plant samples plus the applied input `u_k = u(t_k, x_k)`.
/// \tparam N state dimension (plant, plus controller states when they were integrated too).
/// \tparam M input dimension.
template <int N, int M>
struct ClosedLoopTrajectory : Trajectory<N> {
  std::vector<Vector<double, M>> u;  ///< Input at each output time (in a sampled-data loop: the held value).
};

}  // namespace ctrlkit::simulation
