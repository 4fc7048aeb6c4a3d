// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// The receding-horizon loop: a predictive controller (anything with `step(measurement, reference)`,
/// e.g. `control::LinearMpc`) run against a discrete LTI plant or a continuous plant (CVODE, zero-order
/// hold between samples, through `simulate_sampled`), recording per step the solve time, iterations and
/// constraint activity. See docs/predictive-control.md.

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/types.hpp>
#include <ctrlkit/models/concepts.hpp>
#include <ctrlkit/simulation/closed_loop.hpp>
#include <ctrlkit/simulation/options.hpp>
#include <ctrlkit/simulation/sampled_data.hpp>

namespace ctrlkit::simulation {

/// A controller for the receding-horizon loop: `c.step(m, r)` with the measurement m (state or output)
/// and the reference r returns a result with the input `u`, the wall time `solve_time` [s], the solver
/// `iterations` and the number of `active_constraints`. Optional members that are recorded when
/// present: `max_slack` (double) and `status` (an enum with an ADL `to_string`).
template <class C>
concept RecedingHorizonController = requires(C& c, const Eigen::VectorXd& m, const Eigen::VectorXd& r) {
  { c.step(m, r).u } -> std::convertible_to<Eigen::VectorXd>;
  { c.step(m, r).solve_time } -> std::convertible_to<double>;
  { c.step(m, r).iterations } -> std::convertible_to<int>;
  { c.step(m, r).active_constraints } -> std::convertible_to<int>;
};

/// One sample of a receding-horizon loop.
struct RecedingHorizonStep {
  double t = 0.0;               ///< Sample time (discrete plant: the step index).
  Eigen::VectorXd x;            ///< Plant state at the sample.
  Eigen::VectorXd measurement;  ///< What the controller saw.
  Eigen::VectorXd reference;    ///< r at the sample.
  Eigen::VectorXd u;            ///< Input applied until the next sample.
  double solve_time = 0.0;      ///< Controller wall time [s].
  int iterations = 0;           ///< Solver iterations.
  int active_constraints = 0;   ///< Active constraint rows of the plan.
  double max_slack = 0.0;       ///< Largest soft-constraint slack (0 if the controller has none).
  std::string_view status;      ///< The controller's status name (empty if it has none).
};

/// Summary of a loop: solve times and iterations over the steps.
struct RecedingHorizonSummary {
  double median_solve_time = 0.0;  ///< [s]
  double max_solve_time = 0.0;     ///< [s]
  double total_iterations = 0.0;   ///< Sum over the steps.
  int constrained_steps = 0;       ///< Steps with at least one active constraint.
  double max_slack = 0.0;          ///< Over the steps.
};

/// Median and maximum solve time, iterations and constraint activity of the recorded steps.
[[nodiscard]] inline RecedingHorizonSummary summarize(const std::vector<RecedingHorizonStep>& steps) {
  RecedingHorizonSummary s;
  if (steps.empty()) return s;
  std::vector<double> t;
  t.reserve(steps.size());
  for (const RecedingHorizonStep& k : steps) {
    t.push_back(k.solve_time);
    s.total_iterations += k.iterations;
    s.constrained_steps += k.active_constraints > 0;
    s.max_slack = std::max(s.max_slack, k.max_slack);
  }
  std::sort(t.begin(), t.end());
  s.median_solve_time = t.size() % 2 ? t[t.size() / 2] : 0.5 * (t[t.size() / 2 - 1] + t[t.size() / 2]);
  s.max_solve_time = t.back();
  return s;
}

/// A discrete LTI plant x⁺ = A x + B u + w, y = C x + D u (w: a state disturbance; an input
/// disturbance v is w = B v).
struct DiscretePlant {
  Eigen::MatrixXd A;  ///< nx x nx
  Eigen::MatrixXd B;  ///< nx x nu
  Eigen::MatrixXd C;  ///< ny x nx
  Eigen::MatrixXd D;  ///< ny x nu
};

/// What the controller measures.
enum class Measured {
  state,   ///< x
  output,  ///< y = C x + D u_{k−1} (the input held from the previous sample: no algebraic loop)
};

namespace detail {
template <class Result>
void record_result(RecedingHorizonStep& s, const Result& res) {
  s.u = res.u;
  s.solve_time = res.solve_time;
  s.iterations = res.iterations;
  s.active_constraints = res.active_constraints;
  if constexpr (requires { static_cast<double>(res.max_slack); }) s.max_slack = res.max_slack;
  if constexpr (requires {
                  { to_string(res.status) } -> std::convertible_to<std::string_view>;
                })
    s.status = to_string(res.status);
}

template <class R>
Eigen::VectorXd reference_at(R& reference, double t) {
  using T = std::remove_cvref_t<R>;
  if constexpr (std::is_base_of_v<Eigen::EigenBase<T>, T>)  // a fixed r (Eigen's operator() would index)
    return reference;
  else
    return reference(t);
}
}  // namespace detail

/// Runs `steps` samples of the loop on a discrete plant: at k the controller gets x_k (or y_k) and
/// r(k), the plant advances to x_{k+1} = A x_k + B u_k + w(k).
/// \param controller a RecedingHorizonController (called once per sample, in order).
/// \param plant the plant (may differ from the controller's model).
/// \param x0 nx initial state.
/// \param steps number of samples ≥ 1.
/// \param reference a fixed r (Eigen::VectorXd) or a callable r(double k).
/// \param measured state or output.
/// \param disturbance callable w(double k) returning an nx vector added to the next state, or
/// `NoDisturbance{}`.
/// \return one RecedingHorizonStep per sample (x, measurement, r, u, solve statistics).
/// \throws ctrlkit::invalid_argument on inconsistent sizes or steps < 1; rethrows the controller's.
template <RecedingHorizonController Ctrl, class R, class W = NoDisturbance>
[[nodiscard]] std::vector<RecedingHorizonStep> run_receding_horizon(
    Ctrl& controller, const DiscretePlant& plant, const Eigen::VectorXd& x0, int steps, R&& reference,
    Measured measured = Measured::state, W&& disturbance = {}) {
  constexpr const char* fn = "ctrlkit::simulation::run_receding_horizon";
  const Eigen::Index nx = plant.A.rows(), nu = plant.B.cols();
  CTRLKIT_REQUIRE(nx >= 1 && plant.A.cols() == nx, fn, "A: expected square, got ", plant.A.rows(), "x",
                  plant.A.cols());
  CTRLKIT_REQUIRE(plant.B.rows() == nx, fn, "B: expected ", nx, " rows, got ", plant.B.rows());
  if (measured == Measured::output) {
    CTRLKIT_REQUIRE(plant.C.cols() == nx, fn, "C: expected ", nx, " columns, got ", plant.C.cols());
    CTRLKIT_REQUIRE_SIZE(plant.D, plant.C.rows(), nu, fn, "D");
  }
  CTRLKIT_REQUIRE_SIZE(x0, nx, 1, fn, "x0");
  CTRLKIT_REQUIRE(steps >= 1, fn, "steps: expected >= 1, got ", steps);
  std::vector<RecedingHorizonStep> out(static_cast<std::size_t>(steps));
  Eigen::VectorXd x = x0, u_prev = Eigen::VectorXd::Zero(nu);
  for (int k = 0; k < steps; ++k) {
    RecedingHorizonStep& s = out[static_cast<std::size_t>(k)];
    s.t = k;
    s.x = x;
    s.measurement = measured == Measured::state ? x : Eigen::VectorXd(plant.C * x + plant.D * u_prev);
    s.reference = detail::reference_at(reference, s.t);
    detail::record_result(s, controller.step(s.measurement, s.reference));
    CTRLKIT_REQUIRE(s.u.size() == nu, fn, "the controller returned u of size ", s.u.size(), ", expected ",
                    nu);
    Eigen::VectorXd xn = plant.A * x + plant.B * s.u;
    if constexpr (!std::is_same_v<std::remove_cvref_t<W>, NoDisturbance>) xn += disturbance(s.t);
    x = xn;
    u_prev = s.u;
  }
  return out;
}

/// The measurement "the whole state" for the continuous loop.
struct StateMeasurement {
  /// The measurement of state x: x itself.
  template <class V>
  Eigen::VectorXd operator()(const V& x) const {
    return x;
  }
};

/// The result of a receding-horizon loop on a continuous plant.
template <int N, int M>
struct RecedingHorizonRun {
  ClosedLoopTrajectory<N, M> trajectory;   ///< The CVODE trajectory at the samples (`simulate_sampled`).
  std::vector<RecedingHorizonStep> steps;  ///< One record per controller call.
};

/// Runs the loop on a continuous plant: at t_k = t0 + k h the controller gets measure(x(t_k)) and
/// r(t_k); its u is held (zero-order hold) while CVODE integrates the model to t_{k+1}
/// (`simulate_sampled`).
/// \param model a ControlAffineModel (a DisturbedModel when `disturbance` is given).
/// \param controller a RecedingHorizonController.
/// \param x0 initial state.  \param t0, tf time span (tf > t0).  \param sample_time h > 0.
/// \param reference a fixed r or a callable r(t).
/// \param measure callable Eigen::VectorXd m(const Vector<double, state_dim>& x): what the controller
/// sees (`StateMeasurement{}` for x, or e.g. y = C x).
/// \param options integrator options.  \param disturbance w(t) of the model, or `NoDisturbance{}`.
/// \return the trajectory and the per-step records.
/// \throws ctrlkit::invalid_argument (prefix `ctrlkit::simulation::run_receding_horizon`) when t0 or tf
/// is not finite, tf <= t0, or h is not positive and finite; otherwise as simulate_sampled; rethrows
/// the controller's exceptions.
template <ControlAffineModel Model, RecedingHorizonController Ctrl, class R, class Meas,
          class D = NoDisturbance>
[[nodiscard]] RecedingHorizonRun<Model::state_dim, Model::input_dim> run_receding_horizon(
    const Model& model, Ctrl& controller, const Vector<double, Model::state_dim>& x0, double t0, double tf,
    double sample_time, R&& reference, Meas&& measure, const Options& options = {},
    const D& disturbance = {}) {
  constexpr int n = Model::state_dim, m = Model::input_dim;
  constexpr const char* fn = "ctrlkit::simulation::run_receding_horizon";
  // Checked here, before the reservation: a negative span or NaN made its size conversion undefined,
  // a tiny h asked for an impossible reservation (std::length_error).
  CTRLKIT_REQUIRE(std::isfinite(t0) && std::isfinite(tf) && tf > t0, fn, "need finite t0 < tf, got t0 = ", t0,
                  ", tf = ", tf);
  CTRLKIT_REQUIRE(sample_time > 0.0 && std::isfinite(sample_time), fn,
                  "sample_time must be positive and finite, got ", sample_time);
  RecedingHorizonRun<n, m> run;
  // At most 65536 records up front (the vector grows past that); tf - t0 may overflow to +inf.
  run.steps.reserve(static_cast<std::size_t>(std::min((tf - t0) / sample_time, 65536.0)) + 2);
  auto policy = [&](double t, const Vector<double, n>& x) -> Vector<double, m> {
    RecedingHorizonStep s;
    s.t = t;
    s.x = x;
    s.measurement = measure(x);
    s.reference = detail::reference_at(reference, t);
    detail::record_result(s, controller.step(s.measurement, s.reference));
    CTRLKIT_REQUIRE(s.u.size() == m, fn, "the controller returned u of size ", s.u.size(), ", expected ", m);
    Vector<double, m> u = s.u;
    run.steps.push_back(std::move(s));
    return u;
  };
  run.trajectory = simulate_sampled(model, policy, x0, t0, tf, sample_time, options, disturbance);
  return run;
}

}  // namespace ctrlkit::simulation
