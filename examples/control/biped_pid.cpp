// SPDX-License-Identifier: BSD-3-Clause
//
// biped_pid: a hand-tuned PID against the paper's feedback-linearizing controller on the five-link
// biped (the paper's Sec. 5, Table 2 and Figure 9), plus the FL controller under a real torque limit.
//
// Plant, disturbance and initial state as biped_fl: D(q) q'' + H + G = u, 0.1 sin t entering th1'',
// th_i(0) = 0.2 rad, th_i'(0) = 0, interleaved state (th1, th1', ..., th5, th5').
// PID (181) with the sign that stabilises: u = -K_P e - K_I int e - K_D de/dt, e = y - y_d = q (y_d = 0),
// one independent channel per joint (all five; (181) prints four rows), derivative on measurement
// through a first-order filter (time constant --tf-filter), states integrated with the plant by CVODE.
// Gains tuned by hand as the paper describes (K_I = K_D = 0, raise K_P until the loop holds the biped
// upright and responds; then K_I to remove the slow drift under the disturbance; then K_D for damping):
// K_P = 1500 N m/rad (the upright biped's gravity stiffness is a few hundred N m/rad per joint),
// K_I = 300 N m/(rad s), K_D = 250 N m s/rad. The initial PID torque is K_P * 0.2 = 300 N m.
// FL: eps = 0.1, alpha1 = alpha2 = 1000 (the paper's design), unlimited and with |u_j| <= --torque-limit.
//
// Metrics: analysis::regulation_info per joint (z = 1 - y/y0, 2 % band, 10-90 % rise, overshoot past 0
// in % of |y0|). Sanity check (non-zero exit if it fails): the unlimited FL loop matches the analytic
// solution, and it settles faster than the PID on every joint.
//
// Options, output and exit statuses follow docs/examples.md: --help, --json, --out DIR, --no-plot.
// Writes biped_pid_pid.csv, biped_pid_fl.csv, biped_pid_fl_limited.csv (t, th1..th5, u1..u5) and
// biped_pid.png (Figure 9).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <span>
#include <string>
#include <vector>

#include <ctrlkit/analysis/transient_metrics.hpp>
#include <ctrlkit/control/feedback_linearization.hpp>
#include <ctrlkit/control/pid.hpp>
#include <ctrlkit/control/reference.hpp>
#include <ctrlkit/models/additive_disturbance.hpp>
#include <ctrlkit/models/biped5.hpp>
#include <ctrlkit/models/first_order.hpp>
#include <ctrlkit/simulation/closed_loop.hpp>

#include "common/cli.hpp"
#include "common/output.hpp"
#include "common/plot.hpp"
#include "control/biped_setup.hpp"

namespace {

using namespace ctrlkit;
using namespace example::biped;

// Joint angles under the PID (the paper's Figure 9), with the FL loop (eps = 0.1) dashed for comparison.
// Variables: pidfile, flfile (CSV written by this program), outfile (PNG).
constexpr std::string_view plot_script = R"gp(
set terminal pngcairo size 900,560 font ",11" noenhanced
set output outfile
set datafile separator ","
set title "Output trajectories: PID (solid) and feedback linearization, eps = 0.1 (dashed)"
set xlabel "t [s]"
set ylabel "joint angle [rad]"
set grid
set key top right
plot for [i=2:6] pidfile using 1:i skip 1 with lines lw 2 lc i-1 title sprintf("th%d PID", i-1), \
     for [i=2:6] flfile using 1:i skip 1 with lines lw 1 dt 2 lc i-1 title sprintf("th%d FL", i-1)
)gp";

/// The paper's Table 2 (read off its plots): peak, settling, rise time [s], maximum overshoot [%].
constexpr double paper_pid[5][4] = {{0.4, 3.5, 0.2, 3.8},
                                    {0.05, 4.5, 0.02, 2.1},
                                    {0.1, 5.8, 0.05, 3.7},
                                    {0, 3.4, 0, 0},
                                    {0.4, 3.8, 0.3, 3.8}};
constexpr double paper_fl[5][4] = {
    {0, 0.75, 0, 0}, {0, 0.75, 0, 0}, {0, 0.8, 0, 0}, {0, 0.8, 0, 0}, {0, 0.9, 0, 0}};

/// One closed loop: joint angles and torques on the output grid, metrics, statistics.
struct Run {
  std::string name;
  Status status = Status::success;
  std::string message;
  std::vector<double> t;
  std::vector<Vector<double, 5>> q, u;
  std::vector<analysis::TransientMetrics> metrics;
  simulation::Statistics stats;
  double peak_torque = 0, final_error = 0;
  long saturated_samples = 0;
};

template <class Trajectory>
Run collect(const std::string& name, const Trajectory& tr) {
  Run run;
  run.name = name;
  run.status = tr.status;
  run.message = tr.message;
  run.stats = tr.stats;
  run.t = tr.t;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    Vector<double, 5> q;
    for (int i = 0; i < 5; ++i) q(i) = tr.x[k](2 * i);
    run.q.push_back(q);
    run.u.push_back(tr.u[k]);
    run.peak_torque = std::max(run.peak_torque, tr.u[k].cwiseAbs().maxCoeff());
  }
  if (!tr.ok()) return run;
  Eigen::VectorXd t = Eigen::Map<const Eigen::VectorXd>(tr.t.data(), static_cast<Eigen::Index>(tr.t.size()));
  for (int i = 0; i < 5; ++i) {
    Eigen::VectorXd y(t.size());
    for (Eigen::Index k = 0; k < t.size(); ++k) y(k) = run.q[static_cast<std::size_t>(k)](i);
    run.metrics.push_back(analysis::regulation_info(t, y));
  }
  run.final_error = run.q.back().cwiseAbs().maxCoeff();
  return run;
}

example::Csv to_csv(const Run& r) {
  example::Csv csv({"t", "th1", "th2", "th3", "th4", "th5", "u1", "u2", "u3", "u4", "u5"});
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    double row[11];
    row[0] = r.t[k];
    for (int i = 0; i < 5; ++i) {
      row[1 + i] = r.q[k](i);
      row[6 + i] = r.u[k](i);
    }
    csv.row(row);
  }
  return csv;
}

example::JsonValue run_json(const Run& r) {
  std::vector<double> peak, settling, rise, overshoot;
  for (const auto& m : r.metrics) {
    peak.push_back(m.peak_time);
    settling.push_back(m.settling_time);
    rise.push_back(m.rise_time);
    overshoot.push_back(m.overshoot);
  }
  return {{"controller", r.name},
          {"status", std::string(to_string(r.status))},
          {"t_reached", r.t.empty() ? 0.0 : r.t.back()},
          {"peak_time_s", peak},
          {"settling_time_s", settling},
          {"rise_time_s", rise},
          {"overshoot_percent", overshoot},
          {"final_error_rad", r.final_error},
          {"peak_torque_Nm", r.peak_torque},
          {"saturated_samples", r.saturated_samples},
          {"steps", r.stats.steps},
          {"rhs_evaluations", r.stats.rhs_evals}};
}

int run(int argc, char** argv) {
  double kp = 1500, ki = 300, kd = 250, tf_filter = 0.01, eps = 0.1, torque_limit = 300, theta0 = 0.2;
  double tf = 10, rtol = simulation::default_rtol, atol = simulation::default_atol;
  example::App app(
      "biped_pid",
      "A hand-tuned PID against the paper's feedback-linearizing controller on the five-link biped "
      "(Table 2, Figure 9), and the FL controller under a torque limit.");
  const auto gain = example::Range::between(0, 1e9);
  app.number("--kp", kp, "PID proportional gain K_P [N m/rad]", gain)
      .number("--ki", ki, "PID integral gain K_I [N m/(rad s)]", gain)
      .number("--kd", kd, "PID derivative gain K_D [N m s/rad]", gain)
      .number("--tf-filter", tf_filter, "PID derivative filter time constant [s]", example::Range::positive())
      .number("--eps", eps, "FL eps", example::Range::positive())
      .number("--torque-limit", torque_limit, "actuator limit |u_j| of the limited FL run [N m]",
              example::Range::positive())
      .number("--theta0", theta0, "initial angle of every joint [rad], not 0", example::Range::between(-1, 1))
      .number("--tf", tf, "final time [s]", example::Range::between(1e-6, 1e6))
      .number("--rtol", rtol, "CVODE relative tolerance", example::Range::between(1e-14, 1))
      .number("--atol", atol, "CVODE absolute tolerance", example::Range::between(1e-300, 1));
  if (const auto code = app.parse(argc, argv)) return *code;
  if (theta0 == 0) {  // regulation_info measures the response relative to y(0)
    std::cerr << "biped_pid: bad value '0' for --theta0: expected a non-zero angle (see --help)\n";
    return example::exit_usage;
  }
  const example::OutputDir out(app.out_dir());
  const bool json = app.json();
  std::ostream& log = app.log();

  Matrix<double, 10, 1> Q = Matrix<double, 10, 1>::Zero();
  Q(1) = disturbance_gain;
  const Plant plant(Nominal{}, Q);
  const auto disturbance = [](double t) { return Vector<double, 1>(std::sin(t)); };
  const Vector<double, 10> x0 = Nominal::state(Vector<double, 5>(Vector<double, 5>::Constant(theta0)),
                                               Vector<double, 5>(Vector<double, 5>::Zero()));
  const std::vector<double> grid = simulation::time_grid(0.0, tf, 2001);
  simulation::Options options;
  options.rtol = rtol;
  options.atol = atol;

  // PID: y = q (the even entries of the interleaved state), y_d = 0.
  const auto measure = [](const auto& x) {
    using S = typename std::decay_t<decltype(x)>::Scalar;
    Vector<S, 5> y;
    for (int i = 0; i < 5; ++i) y(i) = x(2 * i);
    return y;
  };
  const auto zero = [](double) { return Vector<double, 5>::Zero().eval(); };
  const control::ContinuousPid<5> pid(control::PidParameters<5>::uniform(kp, ki, kd, tf_filter));
  const auto loop = control::make_pid_loop<10>(pid, measure, zero);
  const auto pid_tr = simulation::simulate_closed_loop_dynamic(plant, loop, disturbance, x0,
                                                               loop.initial_state(x0), grid, options);
  std::vector<Run> runs;
  runs.push_back(collect("PID", pid_tr));

  const auto make_fl = [&](control::FeedbackLinearizationOptions o) {
    return Controller(Nominal{}, Eigen::Matrix<int, 5, 1>::Constant(2),
                      control::TrackingGains::uniform(5, Eigen::Vector2d(alpha1, alpha2), eps),
                      Reference(Vector<double, 5>::Zero()), std::move(o));
  };
  const Controller fl = make_fl({});
  runs.push_back(collect("FL", simulation::simulate_closed_loop(plant, fl, disturbance, x0, grid, options)));
  runs.back().peak_torque = std::max(runs.back().peak_torque, fl.evaluate(0.0, x0).u.cwiseAbs().maxCoeff());

  control::FeedbackLinearizationOptions limited;
  limited.u_max = Eigen::VectorXd::Constant(5, torque_limit);
  const Controller fl_limited = make_fl(limited);
  const auto lim_tr = simulation::simulate_closed_loop(plant, fl_limited, disturbance, x0, grid, options);
  runs.push_back(collect("FL limited", lim_tr));
  double last_saturated = 0;
  for (std::size_t k = 0; k < lim_tr.t.size(); ++k)
    if (fl_limited.evaluate(lim_tr.t[k], lim_tr.x[k]).saturated) {
      ++runs.back().saturated_samples;
      last_saturated = lim_tr.t[k];
    }

  bool ok = true;
  for (const auto& r : runs) {
    if (r.status != Status::success) {
      log << r.name << ": " << r.message << "\n";
      ok = false;
    }
  }
  // Sanity check 1: the unlimited FL loop against the analytic solution (see biped_fl).
  double analytic_deviation = 0;
  const Run& flr = runs[1];
  if (flr.status == Status::success) {
    for (int i = 0; i < 5; ++i) {
      const double exact = exact_error(flr.t.back(), theta0, alpha2 / eps, alpha1 / (eps * eps),
                                       i == 0 ? disturbance_gain : 0.0);
      analytic_deviation = std::max(analytic_deviation, std::abs(flr.q.back()(i) - exact));
    }
    if (analytic_deviation > 100 * atol) ok = false;
  }
  // Sanity check 2: FL settles faster than the PID on every joint.
  bool fl_faster = ok;
  if (ok)
    for (int i = 0; i < 5; ++i)
      fl_faster &= runs[1].metrics[i].settling_time < runs[0].metrics[i].settling_time;
  ok &= fl_faster;

  // CSV first (flushed, closed, renamed), then gnuplot reads them.
  const char* files[3] = {"biped_pid_pid.csv", "biped_pid_fl.csv", "biped_pid_fl_limited.csv"};
  std::filesystem::path written[3];
  for (std::size_t k = 0; k < 3; ++k) written[k] = to_csv(runs[k]).save(out, files[k], log);
  if (app.plot() &&
      example::plot(out, plot_script, {{"pidfile", written[0].string()}, {"flfile", written[1].string()}},
                    "biped_pid.png", log) == example::PlotOutcome::failed)
    ok = false;

  if (json) {
    example::JsonValue items = example::JsonValue::array();
    for (const auto& r : runs) items.push_back(run_json(r));
    example::print_json({{"program", "biped_pid"},
                         {"kp", kp},
                         {"ki", ki},
                         {"kd", kd},
                         {"tf_filter", tf_filter},
                         {"eps", eps},
                         {"torque_limit", torque_limit},
                         {"theta0", theta0},
                         {"tf", tf},
                         {"rtol", rtol},
                         {"atol", atol},
                         {"runs", items},
                         {"fl_analytic_deviation", analytic_deviation},
                         {"limited_last_saturated_time_s", last_saturated},
                         {"fl_settles_faster", fl_faster},
                         {"ok", ok}});
    return ok ? example::exit_ok : example::exit_check_failed;
  }
  std::printf(
      "\nFive-link biped: PID (K_P %g, K_I %g, K_D %g, filter %g s) vs FL (eps %g, alpha 1000, 1000)\n", kp,
      ki, kd, tf_filter, eps);
  std::printf("x0: th_i = %g rad, th_i' = 0; 0.1 sin t on th1''; CVODE BDF rtol %g, atol %g\n\n", theta0,
              rtol, atol);
  if (runs[0].metrics.size() == 5 && runs[1].metrics.size() == 5) {
    const char* names[4] = {"peak time [s]", "settling time [s]", "rise time [s]", "max overshoot [%]"};
    std::printf("Table 2           joint   paper PID  ctrlkit PID   paper FL  ctrlkit FL\n");
    for (int c = 0; c < 4; ++c)
      for (int i = 0; i < 5; ++i) {
        const auto pick = [c](const analysis::TransientMetrics& m) {
          return c == 0 ? m.peak_time : c == 1 ? m.settling_time : c == 2 ? m.rise_time : m.overshoot;
        };
        std::printf("%-18s x%d   %9.3f  %11.3f  %9.3f  %10.3f\n", i == 0 ? names[c] : "", i + 1,
                    paper_pid[i][c], pick(runs[0].metrics[static_cast<std::size_t>(i)]), paper_fl[i][c],
                    pick(runs[1].metrics[static_cast<std::size_t>(i)]));
      }
  }
  std::printf("\n(paper values were read off its plots; regulation_info semantics: z = 1 - y/y0)\n\n");
  for (const auto& r : runs) {
    std::printf("%-11s status %-20s peak |u| %.3e N m, final max|th_i| %.2e rad, %ld steps, %ld RHS\n",
                r.name.c_str(), std::string(to_string(r.status)).c_str(), r.peak_torque, r.final_error,
                r.stats.steps, r.stats.rhs_evals);
  }
  const Run& lr = runs[2];
  if (lr.metrics.size() == 5) {
    std::printf(
        "\nFL with |u_j| <= %g N m: saturated at %ld of %zu output samples (last at t = %.3f s);"
        " settling times",
        torque_limit, lr.saturated_samples, lr.t.size(), last_saturated);
    for (const auto& m : lr.metrics) std::printf(" %.3f", m.settling_time);
    std::printf(" s\n  (the unlimited design asks for %.2e N m at t = 0)\n", runs[1].peak_torque);
  }
  std::printf("\nFL final state vs analytic solution: %.2e (bound %.1e)\n", analytic_deviation, 100 * atol);
  std::printf("%s\n", ok ? "check passed: FL matches the analytic solution and settles faster than the PID"
                         : "CHECK FAILED");
  return ok ? example::exit_ok : example::exit_check_failed;
}

}  // namespace

int main(int argc, char** argv) {
  return example::guarded_main("biped_pid", [&] { return run(argc, argv); });
}
