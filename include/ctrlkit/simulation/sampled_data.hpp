// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// The sampled-data loop: a controller running at a fixed rate with zero-order hold, the plant
/// integrated by CVODE between samples (CVODE restarted at each sample, where u jumps).

#include <cmath>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/types.hpp>
#include <ctrlkit/models/concepts.hpp>
#include <ctrlkit/simulation/closed_loop.hpp>
#include <ctrlkit/simulation/cvode.hpp>
#include <ctrlkit/simulation/options.hpp>
#include <ctrlkit/simulation/trajectory.hpp>

namespace ctrlkit::simulation {

namespace detail {
/// The plant with the input held at *u: f(x) + g(x) u + q(x) w(t).
template <class Model, class D>
struct HeldInputRhs {
  static constexpr int n = Model::state_dim, m = Model::input_dim;
  const Model* model;
  const D* disturbance;
  const Vector<double, m>* u;

  template <class S>
  Vector<S, n> operator()(double t, const Vector<S, n>& x) const {
    const Vector<S, m> us = u->template cast<S>();
    return plant_rhs(*model, *disturbance, t, x, us);
  }
};
}  // namespace detail

/// Simulates a sampled-data loop: at t_k = t0 + k h the controller computes `u_k = c(t_k, x_k)`,
/// which is held constant (zero-order hold) while CVODE integrates
/// `dx/dt = f(x) + g(x) u_k + q(x) w(t)` to t_{k+1}; CVODE is restarted at every sample since u jumps
/// there. The controller is called exactly once per sample, in order, so it may keep state (a
/// `control::DiscretePid` captured by reference, an observer, a counter).
/// \param model a `ControlAffineModel` (a `DisturbedModel` when `disturbance` is given).
/// \param controller `u = c(t_k, x_k)`, returning `Vector<double, input_dim>`; may be mutable.
/// \param x0 initial state.
/// \param t0 initial time.
/// \param tf final time (> t0).
/// \param sample_time h > 0 (the last interval is shortened when (tf - t0) / h is not an integer).
/// \param options integrator options.
/// \param disturbance `w(t)`, or `NoDisturbance{}`.
/// \return the samples at every t_k and at tf, with `u[k]` the input held on [t_k, t_{k+1})
/// (at tf: the last held input); statistics summed over the restarts.
/// \throws ctrlkit::invalid_argument for bad arguments; rethrows exceptions from model, controller or
/// disturbance.
template <ControlAffineModel Model, class C, class D = NoDisturbance>
[[nodiscard]] ClosedLoopTrajectory<Model::state_dim, Model::input_dim> simulate_sampled(
    const Model& model, C&& controller, const Vector<double, Model::state_dim>& x0, double t0, double tf,
    double sample_time, const Options& options = {}, const D& disturbance = {}) {
  constexpr int n = Model::state_dim, m = Model::input_dim;
  constexpr const char* func = "ctrlkit::simulation::simulate_sampled";
  static_assert(std::is_invocable_r_v<Vector<double, m>, C&, double, const Vector<double, n>&>,
                "ctrlkit::simulation::simulate_sampled: the controller must be callable as "
                "u = c(t, x) with Vector<double, state_dim> x, returning Vector<double, input_dim>");
  detail::check_disturbance<Model, D>();
  CTRLKIT_REQUIRE(std::isfinite(t0) && std::isfinite(tf) && tf > t0, func,
                  "need finite t0 < tf, got t0 = ", t0, ", tf = ", tf);
  CTRLKIT_REQUIRE(sample_time > 0.0 && std::isfinite(sample_time), func,
                  "sample_time must be positive and finite, got ", sample_time);

  Vector<double, m> u_held = controller(t0, x0);
  CvodeIntegrator<n, detail::HeldInputRhs<Model, D>> cv({&model, &disturbance, &u_held}, t0, x0, options);
  ClosedLoopTrajectory<n, m> r;
  r.jacobian_by_ad = cv.jacobian_by_ad();
  r.t.push_back(t0);
  r.x.push_back(x0);
  r.u.push_back(u_held);
  for (long k = 1;; ++k) {
    double t_next = t0 + static_cast<double>(k) * sample_time;
    if (t_next > tf - 1e-9 * sample_time) t_next = tf;  // no sliver of an interval at the end
    const int flag = cv.advance(t_next, t_next);
    r.cvode_flag = flag;
    if (flag < 0) {
      // As run_output_loop: the state where CVODE stopped only if it is later and finite.
      if (cv.time() > r.t.back() && cv.state().allFinite()) {
        r.t.push_back(cv.time());
        r.x.push_back(cv.state());
        r.u.push_back(u_held);
      }
      detail::record_failure(r, cv, flag, func);
      r.t_reached = r.t.back();
      break;
    }
    r.t.push_back(cv.time());
    r.x.push_back(cv.state());
    if (t_next >= tf) {
      r.u.push_back(u_held);
      r.t_reached = tf;
      break;
    }
    const Vector<double, n> x = cv.state();
    u_held = controller(t_next, x);
    r.u.push_back(u_held);
    cv.reinit(t_next, x);
  }
  r.stats = cv.statistics();
  return r;
}

}  // namespace ctrlkit::simulation
