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

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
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

#include "common/example_support.hpp"
#include "control/biped_setup.hpp"

namespace {

using namespace ctrlkit;
using namespace example::biped;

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

void write_csv(const std::string& path, const Run& r) {
  std::ofstream f(path);
  f << "t,th1,th2,th3,th4,th5,u1,u2,u3,u4,u5\n";
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    f << r.t[k];
    for (int i = 0; i < 5; ++i) f << "," << r.q[k](i);
    for (int i = 0; i < 5; ++i) f << "," << r.u[k](i);
    f << "\n";
  }
}

example::Json run_json(const Run& r) {
  auto o = example::Json::object();
  std::vector<double> peak, settling, rise, overshoot;
  for (const auto& m : r.metrics) {
    peak.push_back(m.peak_time);
    settling.push_back(m.settling_time);
    rise.push_back(m.rise_time);
    overshoot.push_back(m.overshoot);
  }
  o.set("controller", r.name).set("status", std::string(to_string(r.status)));
  o.set("peak_time_s", peak).set("settling_time_s", settling).set("rise_time_s", rise);
  o.set("overshoot_percent", overshoot).set("final_error_rad", r.final_error);
  o.set("peak_torque_Nm", r.peak_torque).set("saturated_samples", r.saturated_samples);
  o.set("steps", r.stats.steps).set("rhs_evaluations", r.stats.rhs_evals);
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  double kp = 1500, ki = 300, kd = 250, tf_filter = 0.01, eps = 0.1, torque_limit = 300, theta0 = 0.2;
  double tf = 10, rtol = simulation::default_rtol, atol = simulation::default_atol;
  std::string out_dir = ".";
  bool json = false, no_plot = false;
  example::Cli cli(
      "biped_pid",
      "A hand-tuned PID against the paper's feedback-linearizing controller on the five-link biped "
      "(Table 2, Figure 9), and the FL controller under a torque limit.");
  cli.number("--kp", "PID proportional gain K_P [N m/rad]", kp);
  cli.number("--ki", "PID integral gain K_I [N m/(rad s)]", ki);
  cli.number("--kd", "PID derivative gain K_D [N m s/rad]", kd);
  cli.number("--tf-filter", "PID derivative filter time constant [s]", tf_filter);
  cli.number("--eps", "FL eps", eps);
  cli.number("--torque-limit", "actuator limit |u_j| of the limited FL run [N m]", torque_limit);
  cli.number("--theta0", "initial angle of every joint [rad]", theta0);
  cli.number("--tf", "final time [s]", tf);
  cli.number("--rtol", "CVODE relative tolerance", rtol);
  cli.number("--atol", "CVODE absolute tolerance", atol);
  cli.text("--out", "DIR", "folder for CSV and PNG files", out_dir);
  cli.flag("--json", "print the figures as one JSON object", json);
  cli.flag("--no-plot", "do not render PNG files", no_plot);
  if (const auto code = cli.parse(argc, argv)) return *code;
  if (kp < 0 || ki < 0 || kd < 0 || tf_filter <= 0 || eps <= 0 || torque_limit <= 0 || tf <= 0 || rtol <= 0 ||
      atol <= 0 || theta0 == 0) {
    std::cerr
        << "biped_pid: expected gains >= 0, positive --tf-filter/--eps/--torque-limit/--tf/--rtol/--atol "
           "and --theta0 != 0\n";
    return 2;
  }
  std::filesystem::create_directories(out_dir);
  std::ostream& log = json ? std::cerr : std::cout;

  Matrix<double, 10, 1> Q = Matrix<double, 10, 1>::Zero();
  Q(1) = disturbance_gain;
  const Plant plant(Nominal{}, Q);
  const auto disturbance = [](double t) { return Vector<double, 1>(std::sin(t)); };
  const Vector<double, 10> x0 = Nominal::state(Vector<double, 5>(Vector<double, 5>::Constant(theta0)),
                                               Vector<double, 5>(Vector<double, 5>::Zero()));
  std::vector<double> grid;
  for (int k = 0; k <= 2000; ++k) grid.push_back(tf * k / 2000.0);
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

  const std::string files[3] = {"biped_pid_pid.csv", "biped_pid_fl.csv", "biped_pid_fl_limited.csv"};
  for (int k = 0; k < 3; ++k) {
    write_csv(out_dir + "/" + files[k], runs[static_cast<std::size_t>(k)]);
    log << "wrote " << out_dir << "/" << files[k] << "\n";
  }
  if (!no_plot)
    ok &= example::render(std::filesystem::path(CTRLKIT_SOURCE_DIR) / "examples/control/biped_pid.gp",
                          {{"pidfile", out_dir + "/" + files[0]}, {"flfile", out_dir + "/" + files[1]}},
                          out_dir + "/biped_pid.png", log);

  if (json) {
    auto root = example::Json::object();
    root.set("program", "biped_pid").set("kp", kp).set("ki", ki).set("kd", kd).set("tf_filter", tf_filter);
    root.set("eps", eps).set("torque_limit", torque_limit).set("theta0", theta0).set("tf", tf);
    root.set("rtol", rtol).set("atol", atol);
    std::vector<example::Json> items;
    for (const auto& r : runs) items.push_back(run_json(r));
    root.set("runs", example::Json::array(items)).set("fl_analytic_deviation", analytic_deviation);
    root.set("limited_last_saturated_time_s", last_saturated)
        .set("fl_settles_faster", fl_faster)
        .set("ok", ok);
    std::cout << root.str() << "\n";
    return ok ? 0 : 1;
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
  std::cout << (ok ? "check passed: FL matches the analytic solution and settles faster than the PID\n"
                   : "CHECK FAILED\n");
  return ok ? 0 : 1;
}
