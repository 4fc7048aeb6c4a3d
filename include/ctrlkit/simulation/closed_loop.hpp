// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// The continuous closed loop `dx/dt = f(x) + g(x) u(t, x) + q(x) w(t)` integrated by CVODE, with
/// static controllers `u(t, x)` and dynamic ones whose states join the ODE state.

#include <concepts>
#include <span>
#include <type_traits>

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/status.hpp>
#include <ctrlkit/core/types.hpp>
#include <ctrlkit/models/concepts.hpp>
#include <ctrlkit/simulation/cvode.hpp>
#include <ctrlkit/simulation/options.hpp>
#include <ctrlkit/simulation/trajectory.hpp>

namespace ctrlkit::simulation {

/// The absence of a disturbance input (`w = 0`); the default of the closed-loop simulators.
struct NoDisturbance {};

/// A static state feedback `u = c(t, x)` for `N` states and `M` inputs, evaluated in scalar `S`:
/// the result has scalar `S` and converts to `Vector<S, M>`.
template <class C, int N, int M, class S>
concept ControllerFor = requires(const C& c, double t, const Vector<S, N>& x) {
  { c(t, x) } -> std::convertible_to<Vector<S, M>>;
  requires std::same_as<typename std::remove_cvref_t<decltype(c(t, x))>::Scalar, S>;
};

/// A controller usable in the continuous closed loop: at least callable with `double` states. When
/// it is also a `ControllerFor<C, N, M, JacobianDual<N, C>>` (a template on the scalar), the
/// Newton Jacobian is taken by AD through model and controller; otherwise by difference quotients.
/// A controller that differentiates the model itself may declare `static constexpr int
/// jacobian_directions` (as `control::FeedbackLinearization` does) to have the Jacobian taken in
/// narrower duals, a few columns per evaluation.
template <class C, int N, int M>
concept Controller = ControllerFor<C, N, M, double>;

/// A disturbance signal `w(t)` with `W` entries.
template <class D, int W>
concept DisturbanceSignal = requires(const D& d, double t) {
  { d(t) } -> std::convertible_to<Vector<double, W>>;
};

/// A dynamic controller with `state_dim` internal states z, evaluated in scalar `S`:
/// `u = output(t, x, z)` and `dz/dt = state_derivative(t, x, z)` (for instance `control::PidLoop`).
template <class C, int N, int M, class S>
concept DynamicControllerFor = requires(const C& c, double t, const Vector<S, N>& x,
                                        const Vector<S, C::state_dim>& z) {
  { c.output(t, x, z) } -> std::convertible_to<Vector<S, M>>;
  { c.state_derivative(t, x, z) } -> std::convertible_to<Vector<S, C::state_dim>>;
  requires std::same_as<typename std::remove_cvref_t<decltype(c.output(t, x, z))>::Scalar, S>;
};

/// A dynamic controller usable in the closed loop (see `DynamicControllerFor`).
template <class C, int N, int M>
concept DynamicController = requires {
  { C::state_dim } -> std::convertible_to<int>;
}
&&DynamicControllerFor<C, N, M, double>;

namespace detail {

template <class Model, class D>
inline constexpr bool has_disturbance = !std::is_same_v<std::remove_cvref_t<D>, NoDisturbance>;

/// f(x) + g(x) u + q(x) w(t), in scalar S.
template <class Model, class D, class S>
Vector<S, Model::state_dim> plant_rhs(const Model& model, const D& w, double t,
                                      const Vector<S, Model::state_dim>& x,
                                      const Vector<S, Model::input_dim>& u) {
  Vector<S, Model::state_dim> dx = model.drift(x) + model.input_matrix(x) * u;
  if constexpr (has_disturbance<Model, D>) {
    const Vector<double, Model::disturbance_dim> wt = w(t);
    dx += model.disturbance_matrix(x) * wt.template cast<S>();
  }
  return dx;
}

/// The closed-loop right-hand side of a static controller.
template <class Model, class C, class D>
struct StaticLoopRhs {
  static constexpr int n = Model::state_dim, m = Model::input_dim;
  /// The controller's preference for the width of the Jacobian's dual (see `JacobianDual`).
  static constexpr int jacobian_directions = declared_jacobian_directions<C>();
  const Model& model;
  const C& controller;
  const D& disturbance;

  template <class S>
  requires ControllerFor<C, n, m, S> Vector<S, n>
  operator()(double t, const Vector<S, n>& x) const {
    const Vector<S, m> u = controller(t, x);
    return plant_rhs(model, disturbance, t, x, u);
  }
};

/// The closed-loop right-hand side of a dynamic controller: state [x; z].
template <class Model, class C, class D>
struct DynamicLoopRhs {
  static constexpr int n = Model::state_dim, m = Model::input_dim, c = C::state_dim, nz = n + c;
  /// The controller's preference for the width of the Jacobian's dual (see `JacobianDual`).
  static constexpr int jacobian_directions = declared_jacobian_directions<C>();
  const Model& model;
  const C& controller;
  const D& disturbance;

  template <class S>
  requires DynamicControllerFor<C, n, m, S> Vector<S, nz>
  operator()(double t, const Vector<S, nz>& xz) const {
    const Vector<S, n> x = xz.template head<n>();
    const Vector<S, c> z = xz.template tail<c>();
    const Vector<S, m> u = controller.output(t, x, z);
    Vector<S, nz> d;
    d.template head<n>() = plant_rhs(model, disturbance, t, x, u);
    d.template tail<c>() = controller.state_derivative(t, x, z);
    return d;
  }
};

template <class Model, class D>
constexpr void check_disturbance() {
  if constexpr (has_disturbance<Model, D>) {
    static_assert(DisturbedModel<Model>,
                  "ctrlkit::simulation: a disturbance signal needs a DisturbedModel (disturbance_dim and "
                  "disturbance_matrix(x))");
    static_assert(
        DisturbanceSignal<D, Model::disturbance_dim>,
        "ctrlkit::simulation: the disturbance must be callable as w(t) -> Vector<double, disturbance_dim>");
  }
}

/// A controller that reports a status with its command, through `evaluate(t, x)` returning `.u` and
/// `.status` (as `control::FeedbackLinearization` does).
template <class C, int N>
concept ReportingController = requires(const C& c, double t, const Vector<double, N>& x) {
  c.evaluate(t, x).u;
  { c.evaluate(t, x).status } -> std::convertible_to<Status>;
};

template <int N, int M>
ClosedLoopTrajectory<N, M> with_inputs(Trajectory<N>&& base) {
  ClosedLoopTrajectory<N, M> r;
  static_cast<Trajectory<N>&>(r) = std::move(base);
  r.u.reserve(r.t.size());
  return r;
}

}  // namespace detail

/// Simulates the closed loop `dx/dt = f(x) + g(x) u(t, x) + q(x) w(t)` (paper (3) with a state
/// feedback) with CVODE on an output grid, and records `u` at every output time.
/// \param model a `ControlAffineModel`; with a disturbance, a `DisturbedModel`.
/// \param controller `u = c(t, x)`; a template on the scalar for AD Jacobians (else difference quotients).
/// \param disturbance `w(t)` with `Model::disturbance_dim` entries, or `NoDisturbance{}`.
/// \param x0 initial state.
/// \param grid output times (`grid[0]` is t0).
/// \param options integrator options.
/// \return states, inputs, status and statistics (failure policy: see `Trajectory`). A controller with
/// `evaluate(t, x)` returning `.u` and `.status` (`control::FeedbackLinearization`) is re-evaluated
/// that way at the output times: when the integration succeeded but the controller reported a status
/// other than `success` at some output time (e.g. `singular_decoupling`), the first such status becomes
/// `status` (`ok()` is then false), with `message` naming it and the time; all samples are kept.
/// \throws ctrlkit::invalid_argument for bad arguments; rethrows exceptions from model, controller or
/// disturbance.
template <ControlAffineModel Model, class C, class D = NoDisturbance>
requires Controller<C, Model::state_dim, Model::input_dim>
[[nodiscard]] ClosedLoopTrajectory<Model::state_dim, Model::input_dim> simulate_closed_loop(
    const Model& model, const C& controller, const D& disturbance, const Vector<double, Model::state_dim>& x0,
    std::span<const double> grid, const Options& options = {}) {
  detail::check_disturbance<Model, D>();
  const detail::StaticLoopRhs<Model, C, D> rhs{model, controller, disturbance};
  auto r = detail::with_inputs<Model::state_dim, Model::input_dim>(integrate(rhs, x0, grid, options));
  if constexpr (detail::ReportingController<C, Model::state_dim>) {
    for (std::size_t k = 0; k < r.t.size(); ++k) {
      const auto step = controller.evaluate(r.t[k], r.x[k]);
      r.u.push_back(step.u);
      // A command the controller itself flagged (e.g. u = 0 at a singular decoupling matrix) is not a
      // successful closed loop: the first such output time becomes the trajectory's status.
      if (step.status != Status::success && r.status == Status::success) {
        r.status = step.status;
        r.message = ::ctrlkit::detail::concat(
            "ctrlkit::simulation::simulate_closed_loop: the controller reported ", to_string(step.status),
            " at t = ", r.t[k], " (the samples are kept; its command there is its policy's)");
      }
    }
  } else {
    for (std::size_t k = 0; k < r.t.size(); ++k) r.u.push_back(controller(r.t[k], r.x[k]));
  }
  return r;
}

/// `simulate_closed_loop` without disturbance (`w = 0`).
template <ControlAffineModel Model, class C>
requires Controller<C, Model::state_dim, Model::input_dim>
[[nodiscard]] ClosedLoopTrajectory<Model::state_dim, Model::input_dim> simulate_closed_loop(
    const Model& model, const C& controller, const Vector<double, Model::state_dim>& x0,
    std::span<const double> grid, const Options& options = {}) {
  return simulate_closed_loop(model, controller, NoDisturbance{}, x0, grid, options);
}

/// Simulates the plant together with a dynamic controller (integrator and filter states of a
/// continuous PID, an observer, ...): the ODE state is `[x; z]`, integrated by CVODE as one system
/// (so the Newton Jacobian covers the plant-controller coupling), and `u` is recorded.
/// \param model a `ControlAffineModel`; with a disturbance, a `DisturbedModel`.
/// \param controller a dynamic controller (`DynamicController`).
/// \param disturbance `w(t)`, or `NoDisturbance{}`.
/// \param x0 initial plant state.
/// \param z0 initial controller state (`C::state_dim` entries).
/// \param grid output times (`grid[0]` is t0).
/// \param options integrator options.
/// \return a trajectory of `[x; z]` (`state_dim + C::state_dim` entries) and `u`.
template <ControlAffineModel Model, class C, class D = NoDisturbance>
requires DynamicController<C, Model::state_dim, Model::input_dim>
[[nodiscard]] ClosedLoopTrajectory<Model::state_dim + C::state_dim, Model::input_dim>
simulate_closed_loop_dynamic(const Model& model, const C& controller, const D& disturbance,
                             const Vector<double, Model::state_dim>& x0,
                             const Vector<double, C::state_dim>& z0, std::span<const double> grid,
                             const Options& options = {}) {
  constexpr int n = Model::state_dim, c = C::state_dim;
  detail::check_disturbance<Model, D>();
  const detail::DynamicLoopRhs<Model, C, D> rhs{model, controller, disturbance};
  Vector<double, n + c> xz0;
  xz0 << x0, z0;
  auto r = detail::with_inputs<n + c, Model::input_dim>(integrate(rhs, xz0, grid, options));
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    const Vector<double, n> x = r.x[k].template head<n>();
    const Vector<double, c> z = r.x[k].template tail<c>();
    r.u.push_back(controller.output(r.t[k], x, z));
  }
  return r;
}

/// `simulate_closed_loop_dynamic` without disturbance (`w = 0`).
template <ControlAffineModel Model, class C>
requires DynamicController<C, Model::state_dim, Model::input_dim>
[[nodiscard]] ClosedLoopTrajectory<Model::state_dim + C::state_dim, Model::input_dim>
simulate_closed_loop_dynamic(const Model& model, const C& controller,
                             const Vector<double, Model::state_dim>& x0,
                             const Vector<double, C::state_dim>& z0, std::span<const double> grid,
                             const Options& options = {}) {
  return simulate_closed_loop_dynamic(model, controller, NoDisturbance{}, x0, z0, grid, options);
}

}  // namespace ctrlkit::simulation
