// SPDX-License-Identifier: BSD-3-Clause
//
// biped_fl: the paper's feedback-linearizing controller on the five-link biped, closed loop by CVODE.
//
// Plant: D(q) q'' + H(q, q') + G(q) = u, state x = (th1, th1', ..., th5, th5') as in the paper, plus
// the disturbance q_noise_1 Omega_n1 = (0, 0.1, 0, ..., 0) sin t entering th1'' ((3), (50)-(51)).
// Controller (82)-(100): u = A(x)^-1 (-b(x) + v), v_i = -alpha1 eps^-2 th_i - alpha2 eps^-1 th_i',
// alpha1 = alpha2 = 1000, y_d = 0; A, b by automatic differentiation of the model. The paper gives no
// initial state; we start from th_i = 0.2 rad, th_i' = 0 (as ../shared/reference/biped_closed_loop.json).
// With model = plant every joint error obeys e'' + (alpha2/eps) e' + (alpha1/eps^2) e = d_i(t), so the
// final state has an analytic value, which this program checks (non-zero exit if CVODE misses it).
//
// Expected output: per-joint settling times ~0.4 s (eps = 0.1) and ~0.8 s (eps = 0.2), no overshoot,
// final errors ~1e-6 rad (the disturbance's 0.1/(alpha1/eps^2)), peak torques of order 1e5 N m at
// eps = 0.1 — far beyond any actuator; see --torque-limit.

#include <cmath>
#include <filesystem>
#include <iostream>
#include <span>
#include <string>
#include <vector>

#include <ctrlkit/analysis/transient_metrics.hpp>
#include <ctrlkit/control/feedback_linearization.hpp>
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

struct Run {
  double eps = 0;
  simulation::ClosedLoopTrajectory<10, 5> trajectory;
  std::vector<analysis::TransientMetrics> metrics;
  double peak_torque = 0, final_error = 0, analytic_deviation = 0, seconds = 0;
  long saturated_samples = 0;
};

}  // namespace

int main(int argc, char** argv) {
  std::string eps_list = "0.1,0.2", out_dir = ".";
  double tf = 10, rtol = simulation::default_rtol, atol = simulation::default_atol, theta0 = 0.2;
  double torque_limit = 0, repeats = 5;
  bool json = false, no_plot = false;
  example::Cli cli("biped_fl",
                   "The paper's feedback-linearizing controller on the five-link biped (CVODE BDF).");
  cli.text("--eps", "LIST", "comma-separated eps values", eps_list);
  cli.number("--tf", "final time [s]", tf);
  cli.number("--rtol", "CVODE relative tolerance", rtol);
  cli.number("--atol", "CVODE absolute tolerance", atol);
  cli.number("--theta0", "initial angle of every joint [rad]", theta0);
  cli.number("--torque-limit", "actuator limit |u_j| [N m]; 0 = none", torque_limit);
  cli.number("--repeats", "timing repetitions (median reported)", repeats);
  cli.text("--out", "DIR", "folder for CSV and PNG files", out_dir);
  cli.flag("--json", "print the figures as one JSON object", json);
  cli.flag("--no-plot", "do not render PNG files", no_plot);
  if (const auto code = cli.parse(argc, argv)) return *code;
  const auto eps_values = example::parse_list(eps_list);
  if (!eps_values || tf <= 0 || rtol <= 0 || atol <= 0 || torque_limit < 0 || repeats < 1) {
    std::cerr
        << "biped_fl: expected positive --tf/--rtol/--atol/--repeats, --torque-limit >= 0 and a list --eps\n";
    return 2;
  }
  std::filesystem::create_directories(out_dir);
  std::ostream& log = json ? std::cerr : std::cout;

  Matrix<double, 10, 1> Q = Matrix<double, 10, 1>::Zero();
  Q(1) = disturbance_gain;  // q_noise_1 (50)
  const Plant plant(Nominal{}, Q);
  const auto disturbance = [](double t) { return Vector<double, 1>(std::sin(t)); };  // Omega_n1 (51)
  const Vector<double, 5> q0 = Vector<double, 5>::Constant(theta0), qd0 = Vector<double, 5>::Zero();
  const Vector<double, 10> x0 = Nominal::state(q0, qd0);
  std::vector<double> grid;
  for (int k = 0; k <= 2000; ++k) grid.push_back(tf * k / 2000.0);
  simulation::Options options;
  options.rtol = rtol;
  options.atol = atol;

  std::vector<Run> runs;
  bool ok = true;
  for (double eps : *eps_values) {
    if (!(eps > 0)) {
      std::cerr << "biped_fl: eps must be positive, got " << eps << "\n";
      return 2;
    }
    control::FeedbackLinearizationOptions fl_options;
    if (torque_limit > 0) fl_options.u_max = Eigen::VectorXd::Constant(5, torque_limit);
    const Controller controller(Nominal{}, Eigen::Matrix<int, 5, 1>::Constant(2),
                                control::TrackingGains::uniform(5, Eigen::Vector2d(alpha1, alpha2), eps),
                                Reference(Vector<double, 5>::Zero()), fl_options);
    Run run;
    run.eps = eps;
    const std::vector<double> ends = {0.0, tf};
    run.seconds = example::median_seconds(static_cast<int>(repeats), [&] {
      (void)simulation::simulate_closed_loop(plant, controller, disturbance, x0,
                                             std::span<const double>(ends), options);
    });
    run.trajectory = simulation::simulate_closed_loop(plant, controller, disturbance, x0, grid, options);
    const auto& tr = run.trajectory;
    if (tr.status != Status::success) {
      log << "eps = " << eps << ": integration failed at t = " << tr.t.back() << "\n";
      ok = false;
      runs.push_back(std::move(run));
      continue;
    }
    Eigen::VectorXd t(static_cast<Eigen::Index>(tr.t.size()));
    for (std::size_t k = 0; k < tr.t.size(); ++k) t(static_cast<Eigen::Index>(k)) = tr.t[k];
    for (int i = 0; i < 5; ++i) {
      Eigen::VectorXd y(t.size());
      for (Eigen::Index k = 0; k < t.size(); ++k) y(k) = tr.x[static_cast<std::size_t>(k)](2 * i);
      run.metrics.push_back(analysis::regulation_info(t, y));
    }
    for (const auto& u : tr.u) {
      run.peak_torque = std::max(run.peak_torque, u.cwiseAbs().maxCoeff());
      if (torque_limit > 0 && u.cwiseAbs().maxCoeff() >= torque_limit) ++run.saturated_samples;
    }
    run.peak_torque =
        std::max(run.peak_torque, controller.evaluate(0.0, x0).u_unsaturated.cwiseAbs().maxCoeff());
    const Vector<double, 10>& xf = tr.x.back();
    for (int i = 0; i < 5; ++i) run.final_error = std::max(run.final_error, std::abs(xf(2 * i)));
    if (torque_limit == 0) {
      // Analytic final angles: joint 1 carries the disturbance, the others decay freely.
      for (int i = 0; i < 5; ++i) {
        const double exact = exact_error(tr.t.back(), theta0, alpha2 / eps, alpha1 / (eps * eps),
                                         i == 0 ? disturbance_gain : 0.0);
        run.analytic_deviation = std::max(run.analytic_deviation, std::abs(xf(2 * i) - exact));
      }
      // CVODE's local error control with atol on every component bounds the global error by a small
      // multiple of atol here (the error dynamics are contracting).
      if (run.analytic_deviation > 100 * atol) ok = false;
    }
    const std::string csv = out_dir + "/biped_fl_eps" + std::to_string(eps).substr(0, 4) + ".csv";
    std::ofstream f(csv);
    f << "t,th1,th2,th3,th4,th5,th1d,th2d,th3d,th4d,th5d,u1,u2,u3,u4,u5\n";
    for (std::size_t k = 0; k < tr.t.size(); ++k) {
      f << tr.t[k];
      for (int i = 0; i < 5; ++i) f << "," << tr.x[k](2 * i);
      for (int i = 0; i < 5; ++i) f << "," << tr.x[k](2 * i + 1);
      for (int i = 0; i < 5; ++i) f << "," << tr.u[k](i);
      f << "\n";
    }
    log << "wrote " << csv << "\n";
    if (!no_plot)
      ok &= example::render(
          std::filesystem::path(CTRLKIT_SOURCE_DIR) / "examples/control/biped_fl.gp",
          {{"datafile", csv},
           {"plottitle", "Output state trajectories, eps = " + std::to_string(eps).substr(0, 4)}},
          out_dir + "/biped_fl_eps" + std::to_string(eps).substr(0, 4) + ".png", log);
    runs.push_back(std::move(run));
  }

  if (json) {
    std::vector<example::Json> items;
    for (const auto& r : runs) {
      auto o = example::Json::object();
      o.set("eps", r.eps).set("status", std::string(to_string(r.trajectory.status)));
      std::vector<double> settling, overshoot;
      for (const auto& m : r.metrics) {
        settling.push_back(m.settling_time);
        overshoot.push_back(m.overshoot);
      }
      const auto& st = r.trajectory.stats;
      o.set("settling_time_s", settling)
          .set("overshoot_percent", overshoot)
          .set("final_error_rad", r.final_error);
      o.set("analytic_deviation", r.analytic_deviation).set("peak_torque_Nm", r.peak_torque);
      o.set("saturated_samples", r.saturated_samples).set("simulation_seconds", r.seconds);
      o.set("steps", st.steps)
          .set("rhs_evaluations", st.rhs_evals)
          .set("jacobian_evaluations", st.jacobian_evals);
      o.set("error_test_failures", st.error_test_failures)
          .set("convergence_failures", st.nonlinear_convergence_failures);
      items.push_back(o);
    }
    auto root = example::Json::object();
    root.set("program", "biped_fl").set("tf", tf).set("rtol", rtol).set("atol", atol).set("theta0", theta0);
    root.set("torque_limit", torque_limit).set("runs", example::Json::array(items)).set("ok", ok);
    std::cout << root.str() << "\n";
  } else {
    std::cout << "\nFive-link biped, feedback linearization (alpha1 = alpha2 = 1000, y_d = 0, 0.1 sin t on "
                 "th1'')\n";
    std::cout << "x0: th_i = " << theta0 << " rad, th_i' = 0; CVODE BDF, rtol " << rtol << ", atol " << atol
              << "\n\n";
    for (const auto& r : runs) {
      const auto& st = r.trajectory.stats;
      std::cout << "eps = " << r.eps << "   status " << to_string(r.trajectory.status) << "\n";
      std::cout << "  joint   settling [s]   overshoot [%]\n";
      for (std::size_t i = 0; i < r.metrics.size(); ++i)
        std::printf("  th%zu     %10.4f   %13.4f\n", i + 1, r.metrics[i].settling_time,
                    r.metrics[i].overshoot);
      std::printf("  final |th_i|: %.3e rad (deviation from the analytic solution %.2e)\n", r.final_error,
                  r.analytic_deviation);
      std::printf(
          "  peak torque: %.3e N m%s\n", r.peak_torque,
          torque_limit > 0 ? " (limited)" : "  -- no real actuator delivers this; try --torque-limit 300");
      std::printf("  CVODE: %ld steps, %ld RHS, %ld Jacobians, %ld error-test / %ld convergence failures\n",
                  st.steps, st.rhs_evals, st.jacobian_evals, st.error_test_failures,
                  st.nonlinear_convergence_failures);
      std::printf("  10 s closed loop in %.3f ms (median of %d)\n\n", 1e3 * r.seconds,
                  static_cast<int>(repeats));
    }
    std::cout << (ok ? "check passed: final states match the analytic solution\n" : "CHECK FAILED\n");
  }
  return ok ? 0 : 1;
}
