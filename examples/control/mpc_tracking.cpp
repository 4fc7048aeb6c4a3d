// SPDX-License-Identifier: BSD-3-Clause
//
// mpc_tracking: constrained, offset-free MPC of a DC-motor position servo (ctrlkit::control::LinearMpc)
// against the continuous motor integrated by CVODE (simulation::run_receding_horizon, zero-order hold).
//
// Plant: θ' = ω, ω' = (−ω + K (u + w))/τ with K = 2 rad/(V s), τ = 0.1 s; u the armature voltage [V],
// w a load expressed as an input-equivalent voltage: 0, then --load V from t = --t-load (unknown to
// the controller). Output y = θ [rad], reference r = 1 rad from t = 0.
// MPC: the ZOH model with h = 0.02 s, horizon --horizon, Q = 100 on y − r, R = 0.01 on u − u_s,
// S = 0.1 on Δu, DARE terminal cost; |u| ≤ --umax, |Δu| ≤ --du-max per sample, |ω| ≤ 6 rad/s, and
// the output constraint θ ≤ 1.02 rad (soft, exact ℓ1 penalty, so no overshoot past 2 %);
// offset-free by the state-disturbance estimate (docs/predictive-control.md). The same loop without
// the estimate is run for comparison: it keeps a steady-state error under the load.
//
// Sanity check (non-zero exit if it fails): every sampled input within |u| ≤ umax and |Δu| ≤ du_max,
// θ ≤ 1.02 + 1e-3 at the samples, and the final error |θ − r| below 1e-6 with the estimate (and above
// 1e-3 without it, so the estimate is what removes the offset).
//
// Options, output and exit statuses follow docs/examples.md: --help, --json, --out DIR, --no-plot.
// Writes mpc_tracking.csv (t, r, theta, omega, u, theta_no_estimate, u_no_estimate, active, slack,
// solve_us, iterations) and mpc_tracking.png (output, input and constraints).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <ctrlkit/control/linear_mpc.hpp>
#include <ctrlkit/core/types.hpp>
#include <ctrlkit/simulation/receding_horizon.hpp>

#include "common/cli.hpp"
#include "common/output.hpp"
#include "common/plot.hpp"

namespace {

using namespace ctrlkit;

constexpr double gain_K = 2.0, tau = 0.1, sample = 0.02, y_max = 1.02, omega_max = 6.0;

/// The DC motor θ' = ω, ω' = (−ω + K (u + w))/τ (a DisturbedModel: w enters like the input).
struct DcMotor {
  static constexpr int state_dim = 2, input_dim = 1, disturbance_dim = 1;
  template <class S>
  Vector<S, 2> drift(const Vector<S, 2>& x) const {
    return Vector<S, 2>(x(1), -x(1) / tau);
  }
  template <class S>
  Matrix<S, 2, 1> input_matrix(const Vector<S, 2>& /*x*/) const {
    return Matrix<S, 2, 1>(S(0.0), S(gain_K / tau));
  }
  template <class S>
  Matrix<S, 2, 1> disturbance_matrix(const Vector<S, 2>& /*x*/) const {
    return Matrix<S, 2, 1>(S(0.0), S(gain_K / tau));
  }
};

// Output with the soft bound and the reference; input with its bounds. Variables: datafile, umax.
constexpr std::string_view plot_script = R"gp(
set terminal pngcairo size 900,720 font ",11" noenhanced
set output outfile
set datafile separator ","
set multiplot layout 2,1 title "Offset-free constrained MPC of a DC motor (load step at t = 2 s)"
set grid
set key bottom right
set ylabel "theta [rad]"
plot datafile using 1:2 skip 1 with lines lw 1 dt 2 lc rgb "black" title "r", \
     datafile using 1:(1.02) skip 1 with lines lw 1 lc rgb "red" title "theta <= 1.02 (soft)", \
     datafile using 1:3 skip 1 with lines lw 2 lc 1 title "MPC, offset-free", \
     datafile using 1:6 skip 1 with lines lw 1 lc 3 title "MPC, no disturbance estimate"
set ylabel "u [V]"
set xlabel "t [s]"
set key top right
plot datafile using 1:5 skip 1 with steps lw 2 lc 1 title "u, offset-free", \
     datafile using 1:7 skip 1 with steps lw 1 lc 3 title "u, no estimate", \
     datafile using 1:(umax) skip 1 with lines lw 1 lc rgb "red" title "+-umax", \
     datafile using 1:(-umax) skip 1 with lines lw 1 lc rgb "red" notitle
unset multiplot
)gp";

int run(int argc, char** argv) {
  double tf = 4.0, t_load = 2.0, load = -1.0, umax = 3.0, du_max = 0.5;
  int horizon = 30;
  example::App app("mpc_tracking",
                   "Constrained offset-free MPC (LinearMpc) of a DC-motor position servo in CVODE: input, "
                   "rate, speed and output limits, and a load step.");
  app.number("--tf", tf, "final time [s]", example::Range::between(0.1, 100))
      .number("--t-load", t_load, "time of the load step [s]", example::Range::non_negative())
      .number("--load", load, "load as an input-equivalent voltage [V]", example::Range::between(-2, 2))
      .number("--umax", umax, "input limit |u| [V]", example::Range::between(1.5, 100))
      .number("--du-max", du_max, "rate limit |u_k - u_{k-1}| [V per sample]",
              example::Range::between(1e-3, 100))
      .integer("--horizon", horizon, "prediction horizon N [samples]", 1, 200);
  if (const auto code = app.parse(argc, argv)) return *code;
  const example::OutputDir out(app.out_dir());
  std::ostream& log = app.log();

  const Eigen::MatrixXd Ac = (Eigen::MatrixXd(2, 2) << 0.0, 1.0, 0.0, -1.0 / tau).finished();
  const Eigen::MatrixXd Bc = (Eigen::MatrixXd(2, 1) << 0.0, gain_K / tau).finished();
  const Eigen::MatrixXd C = (Eigen::MatrixXd(1, 2) << 1.0, 0.0).finished(), D = Eigen::MatrixXd::Zero(1, 1);
  control::MpcWeights w;
  w.Q = Eigen::MatrixXd::Constant(1, 1, 100.0);
  w.R = Eigen::MatrixXd::Constant(1, 1, 0.01);
  w.S = Eigen::MatrixXd::Constant(1, 1, 0.1);
  control::MpcConstraints c;
  c.u_min = Eigen::VectorXd::Constant(1, -umax);
  c.u_max = Eigen::VectorXd::Constant(1, umax);
  c.du_min = Eigen::VectorXd::Constant(1, -du_max);
  c.du_max = Eigen::VectorXd::Constant(1, du_max);
  c.x_min = Eigen::Vector2d(-1e9, -omega_max);
  c.x_max = Eigen::Vector2d(1e9, omega_max);
  c.y_max = Eigen::VectorXd::Constant(1, y_max);
  c.soft_output = true;
  control::MpcSettings s;
  s.horizon = horizon;
  s.offset_free = true;
  control::LinearMpc mpc = control::LinearMpc::from_continuous(Ac, Bc, C, D, sample, w, c, s);
  s.offset_free = false;
  control::LinearMpc plain = control::LinearMpc::from_continuous(Ac, Bc, C, D, sample, w, c, s);

  simulation::Options o;
  o.rtol = 1e-9;
  o.atol = 1e-11;
  const Eigen::VectorXd r = Eigen::VectorXd::Constant(1, 1.0);
  const auto disturbance = [&](double t) { return Vector<double, 1>(t >= t_load - 1e-12 ? load : 0.0); };
  const auto a = simulation::run_receding_horizon(DcMotor{}, mpc, Vector<double, 2>::Zero(), 0.0, tf, sample,
                                                  r, simulation::StateMeasurement{}, o, disturbance);
  const auto b = simulation::run_receding_horizon(DcMotor{}, plain, Vector<double, 2>::Zero(), 0.0, tf,
                                                  sample, r, simulation::StateMeasurement{}, o, disturbance);
  bool ok = a.trajectory.ok() && b.trajectory.ok() && a.steps.size() == b.steps.size();
  if (!ok) log << "mpc_tracking: " << a.trajectory.message << b.trajectory.message << "\n";

  double u_peak = 0, du_peak = 0, y_peak = -1e300, slack_peak = 0;
  int relaxed = 0;
  std::vector<double> solve_us;
  example::Csv csv({"t", "r", "theta", "omega", "u", "theta_no_estimate", "u_no_estimate", "active", "slack",
                    "solve_us", "iterations"});
  for (std::size_t k = 0; ok && k < a.steps.size(); ++k) {
    const auto& s1 = a.steps[k];
    const auto& s2 = b.steps[k];
    u_peak = std::max(u_peak, std::abs(s1.u(0)));
    if (k > 0) du_peak = std::max(du_peak, std::abs(s1.u(0) - a.steps[k - 1].u(0)));
    y_peak = std::max(y_peak, s1.x(0));
    slack_peak = std::max(slack_peak, s1.max_slack);
    relaxed += s1.status != "solved";
    solve_us.push_back(1e6 * s1.solve_time);
    csv.row({s1.t, s1.reference(0), s1.x(0), s1.x(1), s1.u(0), s2.x(0), s2.u(0),
             static_cast<double>(s1.active_constraints), s1.max_slack, 1e6 * s1.solve_time,
             static_cast<double>(s1.iterations)});
  }
  const double err = ok ? std::abs(a.trajectory.x.back()(0) - 1.0) : 1e300;
  const double err_plain = ok ? std::abs(b.trajectory.x.back()(0) - 1.0) : 0.0;
  const simulation::RecedingHorizonSummary sum = simulation::summarize(a.steps);
  ok = ok && u_peak <= umax + 1e-9 && du_peak <= du_max + 1e-9 && y_peak <= y_max + 1e-3 && err < 1e-6 &&
       err_plain > 1e-3;

  const auto written = csv.save(out, "mpc_tracking.csv", log);
  if (app.plot() &&
      example::plot(out, plot_script, {{"datafile", written.string()}, {"umax", std::to_string(umax)}},
                    "mpc_tracking.png", log) == example::PlotOutcome::failed)
    ok = false;

  if (app.json()) {
    example::print_json(
        {{"program", "mpc_tracking"},
         {"horizon", horizon},
         {"umax", umax},
         {"du_max", du_max},
         {"load", load},
         {"t_load", t_load},
         {"tf", tf},
         {"steps", static_cast<double>(a.steps.size())},
         {"peak_abs_u", u_peak},
         {"peak_abs_du", du_peak},
         {"peak_theta", y_peak},
         {"max_slack", slack_peak},
         {"relaxed_steps", relaxed},
         {"constrained_steps", sum.constrained_steps},
         {"median_solve_us", 1e6 * sum.median_solve_time},
         {"max_solve_us", 1e6 * sum.max_solve_time},
         {"iterations_per_step", sum.total_iterations / std::max<double>(1.0, double(a.steps.size()))},
         {"final_error", err},
         {"final_error_without_estimate", err_plain},
         {"ok", ok}});
    return ok ? example::exit_ok : example::exit_check_failed;
  }
  std::printf(
      "\nDC motor position servo, LinearMpc (N = %d, h = %g s), CVODE plant, load %g V from t = %g s\n",
      horizon, sample, load, t_load);
  std::printf(
      "limits: |u| <= %g V (peak %.4f), |du| <= %g V/sample (peak %.4f), theta <= %g soft (peak %.5f)\n",
      umax, u_peak, du_max, du_peak, y_max, y_peak);
  std::printf(
      "steps %zu, constrained %d, relaxed %d, max slack %.2e, solve median %.1f us, max %.1f us, %.2f "
      "iterations/step\n",
      a.steps.size(), sum.constrained_steps, relaxed, slack_peak, 1e6 * sum.median_solve_time,
      1e6 * sum.max_solve_time, sum.total_iterations / double(std::max<std::size_t>(1, a.steps.size())));
  std::printf("final |theta - r|: %.2e with the disturbance estimate, %.2e without\n", err, err_plain);
  std::printf("%s\n", ok ? "check passed: constraints held, zero offset under the load" : "CHECK FAILED");
  return ok ? example::exit_ok : example::exit_check_failed;
}

}  // namespace

int main(int argc, char** argv) {
  return example::guarded_main("mpc_tracking", [&] { return run(argc, argv); });
}
