// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The model half of design_report (see design_report.hpp): structure at x0, disturbance gains and
// decoupling matrices over the sampled box, and the simulated closed loop, for one model.

#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

#include <Eigen/Core>

#include <ctrlkit/analysis/disturbance_gains.hpp>
#include <ctrlkit/autodiff/lie_bracket.hpp>
#include <ctrlkit/control/feedback_linearization.hpp>
#include <ctrlkit/control/reference.hpp>
#include <ctrlkit/control/relative_degree.hpp>
#include <ctrlkit/models/additive_disturbance.hpp>
#include <ctrlkit/simulation/closed_loop.hpp>

#include "analysis/design_report.hpp"

namespace design_report {

/// The controller seen by the simulator through its double overload only: CVODE then takes the
/// Newton Jacobian by difference quotients instead of instantiating the whole loop (the model inside
/// the controller's nested Lie-derivative duals) once more in ad::Dual<double, n>.
template <class C, int N, int M>
struct DoubleOnly {
  const C& c;
  [[nodiscard]] ctrlkit::Vector<double, M> operator()(double t, const ctrlkit::Vector<double, N>& x) const {
    return c(t, x);
  }
};

/// Runs model `Nominal` under the feedback-linearizing design of `s`, disturbance `a sin(omega t) q`,
/// reference `yd`, from `x0`. `AdJacobian`: the CVODE Jacobian by AD through model and controller
/// (else by difference quotients, see DoubleOnly).
template <int K, bool AdJacobian, class Nominal, class Reference>
ModelRun run_model(const Settings& s, const Nominal& nominal,
                   const ctrlkit::Matrix<double, Nominal::state_dim, 1>& q,
                   const ctrlkit::Vector<double, Nominal::state_dim>& x0, const Reference& yd) {
  using namespace ctrlkit;
  constexpr int n = Nominal::state_dim, p = Nominal::output_dim;
  using Plant = models::AdditiveDisturbance<Nominal, 1>;
  const Plant plant(nominal, q);
  ModelRun run;
  run.outputs = p;
  run.states = n;

  // Structure at x0.
  const auto rd = control::relative_degree<K>(nominal, x0);
  if (rd.status != Status::success) {
    run.error = "relative degree undefined at x0: " + rd.message;
    return run;
  }
  for (int i = 0; i < p; ++i) run.degrees.push_back(rd.degrees(i));
  if (rd.degrees.maxCoeff() > K || static_cast<int>(s.alpha.size()) != rd.degrees.maxCoeff()) {
    run.error = "--alpha needs " + std::to_string(rd.degrees.maxCoeff()) +
                " coefficients (the relative degree), got " + std::to_string(s.alpha.size());
    return run;
  }
  const auto inv = ad::input_involutivity(nominal, x0);
  run.involutive = inv.involutive;
  run.involutivity_residual = inv.residual;

  // Operating region: the box x0 +- box (every coordinate).
  const Vector<double, n> lo = x0.array() - s.box, hi = x0.array() + s.box;
  const auto samples = analysis::box_samples(lo, hi, 200, 20261213, 10);
  for (const auto& x : samples) run.decoupling.push_back(ad::decoupling<K>(nominal, x, rd.degrees).A);
  const analysis::DisturbanceGains phi = analysis::disturbance_gains<K>(plant, rd.degrees, samples);
  run.Phi = phi.Phi;
  run.phi_state_dependent = phi.state_dependent;

  // Closed loop (CVODE).
  const Eigen::VectorXd alpha =
      Eigen::Map<const Eigen::VectorXd>(s.alpha.data(), Eigen::Index(s.alpha.size()));
  control::TrackingGains gains(std::vector<Eigen::VectorXd>(static_cast<std::size_t>(p), alpha), s.eps);
  const control::FeedbackLinearization<K, Nominal, Reference> controller(nominal, rd.degrees, gains, yd);
  const double amp = s.amplitude, om = s.omega;
  const auto w = [amp, om](double t) { return Vector<double, 1>(amp * std::sin(om * t)); };
  std::vector<double> grid;
  for (int j = 0; j <= 2000; ++j) grid.push_back(s.tf * j / 2000.0);
  simulation::Options opt;
  opt.rtol = 1e-9;
  opt.atol = 1e-11;
  using C = control::FeedbackLinearization<K, Nominal, Reference>;
  const auto tr = [&] {
    if constexpr (AdJacobian)
      return simulation::simulate_closed_loop(plant, controller, w, x0, std::span<const double>(grid), opt);
    else
      return simulation::simulate_closed_loop(plant, DoubleOnly<C, n, Nominal::input_dim>{controller}, w, x0,
                                              std::span<const double>(grid), opt);
  }();
  run.integration_ok = tr.ok();
  run.cvode_flag = tr.cvode_flag;
  run.t_reached = tr.t_reached;
  run.status = std::string(to_string(tr.status));
  run.message = tr.message;

  // e_bar_i = (e_i, eps e_i', ..., eps^{r-1} e_i^{(r-1)}), e_i^{(j)} = L_f^j h_i - y_d^{(j)}.
  auto scaled = [&](double t, const Vector<double, n>& x) {
    const auto d = ad::decoupling<K>(nominal, x, rd.degrees);
    const auto ref = yd.derivatives(t, K);
    std::vector<Eigen::VectorXd> e(static_cast<std::size_t>(p));
    for (int i = 0; i < p; ++i) {
      e[static_cast<std::size_t>(i)].resize(rd.degrees(i));
      double sc = 1;
      for (int j = 0; j < rd.degrees(i); ++j, sc *= s.eps)
        e[static_cast<std::size_t>(i)](j) = sc * (d.lie(i, j) - ref(i, j));
    }
    return e;
  };
  run.e0 = scaled(0.0, x0);
  for (std::size_t j = 0; j < tr.t.size(); ++j) {
    run.t.push_back(tr.t[j]);
    run.e.push_back(scaled(tr.t[j], tr.x[j]));
    run.max_abs_u.push_back(tr.u[j].cwiseAbs().maxCoeff());
  }
  return run;
}

}  // namespace design_report
