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
//
// Options, output and exit statuses follow docs/examples.md: --help, --json, --out DIR, --no-plot.
// Writes biped_fl_eps<eps>.csv (t, th1..th5, th1d..th5d, u1..u5) and biped_fl_eps<eps>.png per eps,
// eps written in its shortest form (biped_fl_eps0.1.csv, biped_fl_eps0.001.csv).

#include <algorithm>
#include <cmath>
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

#include "common/cli.hpp"
#include "common/example_support.hpp"
#include "common/output.hpp"
#include "common/plot.hpp"
#include "control/biped_setup.hpp"

namespace {

using namespace ctrlkit;
using namespace example::biped;

// Output state trajectories of the biped closed loop (the paper's Figures 3 and 4).
// Variables: datafile (CSV written by this program), outfile (PNG), plottitle.
constexpr std::string_view plot_script = R"gp(
set terminal pngcairo size 900,560 font ",11" noenhanced
set output outfile
set datafile separator ","
set title plottitle
set xlabel "t [s]"
set ylabel "joint angle [rad]"
set grid
set key top right
plot for [i=2:6] datafile using 1:i skip 1 with lines lw 2 title sprintf("th%d", i-1)
)gp";

struct Run {
  double eps = 0;
  simulation::ClosedLoopTrajectory<10, 5> trajectory;
  std::vector<analysis::TransientMetrics> metrics;
  double peak_torque = 0, final_error = 0, analytic_deviation = 0, seconds = 0;
  long saturated_samples = 0;
};

int run(int argc, char** argv) {
  std::vector<double> eps_values = {0.1, 0.2};
  double tf = 10, rtol = simulation::default_rtol, atol = simulation::default_atol, theta0 = 0.2;
  double torque_limit = 0;
  int repeats = 5;
  example::App app("biped_fl",
                   "The paper's feedback-linearizing controller on the five-link biped (CVODE BDF).");
  app.numbers("--eps", eps_values, "comma-separated eps values", example::Range::positive())
      .number("--tf", tf, "final time [s]", example::Range::between(1e-6, 1e6))
      .number("--rtol", rtol, "CVODE relative tolerance", example::Range::between(1e-14, 1))
      .number("--atol", atol, "CVODE absolute tolerance", example::Range::between(1e-300, 1))
      .number("--theta0", theta0, "initial angle of every joint [rad]", example::Range::between(-1, 1))
      .number("--torque-limit", torque_limit, "actuator limit |u_j| [N m]; 0 = none",
              example::Range::non_negative())
      .integer("--repeats", repeats, "timing repetitions (median reported)", 1, 1000);
  if (const auto code = app.parse(argc, argv)) return *code;
  const example::OutputDir out(app.out_dir());
  std::ostream& log = app.log();

  Matrix<double, 10, 1> Q = Matrix<double, 10, 1>::Zero();
  Q(1) = disturbance_gain;  // q_noise_1 (50)
  const Plant plant(Nominal{}, Q);
  const auto disturbance = [](double t) { return Vector<double, 1>(std::sin(t)); };  // Omega_n1 (51)
  const Vector<double, 5> q0 = Vector<double, 5>::Constant(theta0), qd0 = Vector<double, 5>::Zero();
  const Vector<double, 10> x0 = Nominal::state(q0, qd0);
  const std::vector<double> grid = simulation::time_grid(0.0, tf, 2001);
  simulation::Options options;
  options.rtol = rtol;
  options.atol = atol;

  std::vector<Run> runs;
  bool ok = true;
  for (double eps : eps_values) {
    control::FeedbackLinearizationOptions fl_options;
    if (torque_limit > 0) fl_options.u_max = Eigen::VectorXd::Constant(5, torque_limit);
    const Controller controller(Nominal{}, Eigen::Matrix<int, 5, 1>::Constant(2),
                                control::TrackingGains::uniform(5, Eigen::Vector2d(alpha1, alpha2), eps),
                                Reference(Vector<double, 5>::Zero()), fl_options);
    Run r;
    r.eps = eps;
    const std::vector<double> ends = {0.0, tf};
    r.seconds = example::median_seconds(repeats, [&] {
      (void)simulation::simulate_closed_loop(plant, controller, disturbance, x0,
                                             std::span<const double>(ends), options);
    });
    r.trajectory = simulation::simulate_closed_loop(plant, controller, disturbance, x0, grid, options);
    const auto& tr = r.trajectory;
    if (tr.status != Status::success) {
      log << fmt::format("eps = {}: the closed loop stopped at t = {}: {}\n", eps,
                         tr.t.empty() ? 0.0 : tr.t.back(), tr.message);
      ok = false;
    } else {
      Eigen::VectorXd t(static_cast<Eigen::Index>(tr.t.size()));
      for (std::size_t k = 0; k < tr.t.size(); ++k) t(static_cast<Eigen::Index>(k)) = tr.t[k];
      for (int i = 0; i < 5; ++i) {
        Eigen::VectorXd y(t.size());
        for (Eigen::Index k = 0; k < t.size(); ++k) y(k) = tr.x[static_cast<std::size_t>(k)](2 * i);
        r.metrics.push_back(analysis::regulation_info(t, y));
      }
      const Vector<double, 10>& xf = tr.x.back();
      for (int i = 0; i < 5; ++i) r.final_error = std::max(r.final_error, std::abs(xf(2 * i)));
      if (torque_limit == 0) {
        // Analytic final angles: joint 1 carries the disturbance, the others decay freely.
        for (int i = 0; i < 5; ++i) {
          const double exact = exact_error(tr.t.back(), theta0, alpha2 / eps, alpha1 / (eps * eps),
                                           i == 0 ? disturbance_gain : 0.0);
          r.analytic_deviation = std::max(r.analytic_deviation, std::abs(xf(2 * i) - exact));
        }
        // CVODE's local error control with atol on every component bounds the global error by a small
        // multiple of atol here (the error dynamics are contracting).
        if (r.analytic_deviation > 100 * atol) ok = false;
      }
    }
    for (const auto& u : tr.u) {
      r.peak_torque = std::max(r.peak_torque, u.cwiseAbs().maxCoeff());
      if (torque_limit > 0 && u.cwiseAbs().maxCoeff() >= torque_limit) ++r.saturated_samples;
    }
    r.peak_torque = std::max(r.peak_torque, controller.evaluate(0.0, x0).u_unsaturated.cwiseAbs().maxCoeff());

    // What was computed is written even when the run stopped early: the CSV ends where it stopped.
    example::Csv csv({"t", "th1", "th2", "th3", "th4", "th5", "th1d", "th2d", "th3d", "th4d", "th5d", "u1",
                      "u2", "u3", "u4", "u5"});
    for (std::size_t k = 0; k < tr.t.size(); ++k) {
      double row[16];
      row[0] = tr.t[k];
      for (int i = 0; i < 5; ++i) {
        row[1 + i] = tr.x[k](2 * i);
        row[6 + i] = tr.x[k](2 * i + 1);
        row[11 + i] = tr.u[k](i);
      }
      csv.row(row);
    }
    const std::string stem = "biped_fl_eps" + example::name_part(eps);
    const auto data = csv.save(out, stem + ".csv", log);  // flushed, closed and renamed before gnuplot
    if (app.plot() && example::plot(out, plot_script,
                                    {{"datafile", data.string()},
                                     {"plottitle", fmt::format("Output state trajectories, eps = {}", eps)}},
                                    stem + ".png", log) == example::PlotOutcome::failed)
      ok = false;
    runs.push_back(std::move(r));
  }

  if (app.json()) {
    example::JsonValue items = example::JsonValue::array();
    for (const auto& r : runs) {
      std::vector<double> settling, overshoot;
      for (const auto& m : r.metrics) {
        settling.push_back(m.settling_time);
        overshoot.push_back(m.overshoot);
      }
      const auto& st = r.trajectory.stats;
      items.push_back({{"eps", r.eps},
                       {"status", std::string(to_string(r.trajectory.status))},
                       {"t_reached", r.trajectory.t.empty() ? 0.0 : r.trajectory.t.back()},
                       {"settling_time_s", settling},
                       {"overshoot_percent", overshoot},
                       {"final_error_rad", r.final_error},
                       {"analytic_deviation", r.analytic_deviation},
                       {"peak_torque_Nm", r.peak_torque},
                       {"saturated_samples", r.saturated_samples},
                       {"simulation_seconds", r.seconds},
                       {"steps", st.steps},
                       {"rhs_evaluations", st.rhs_evals},
                       {"jacobian_evaluations", st.jacobian_evals},
                       {"error_test_failures", st.error_test_failures},
                       {"convergence_failures", st.nonlinear_convergence_failures}});
    }
    example::print_json({{"program", "biped_fl"},
                         {"tf", tf},
                         {"rtol", rtol},
                         {"atol", atol},
                         {"theta0", theta0},
                         {"torque_limit", torque_limit},
                         {"runs", items},
                         {"ok", ok}});
  } else {
    fmt::print(
        "\nFive-link biped, feedback linearization (alpha1 = alpha2 = 1000, y_d = 0, 0.1 sin t on th1'')\n");
    fmt::print("x0: th_i = {} rad, th_i' = 0; CVODE BDF, rtol {}, atol {}\n\n", theta0, rtol, atol);
    for (const auto& r : runs) {
      const auto& st = r.trajectory.stats;
      fmt::print("eps = {}   status {}\n", r.eps, to_string(r.trajectory.status));
      if (!r.metrics.empty()) {
        fmt::print("  joint   settling [s]   overshoot [%]\n");
        for (std::size_t i = 0; i < r.metrics.size(); ++i)
          fmt::print("  th{}     {:10.4f}   {:13.4f}\n", i + 1, r.metrics[i].settling_time,
                     r.metrics[i].overshoot);
        fmt::print("  final |th_i|: {:.3e} rad (deviation from the analytic solution {:.2e})\n",
                   r.final_error, r.analytic_deviation);
      }
      fmt::print(
          "  peak torque: {:.3e} N m{}\n", r.peak_torque,
          torque_limit > 0 ? " (limited)" : "  -- no real actuator delivers this; try --torque-limit 300");
      fmt::print("  CVODE: {} steps, {} RHS, {} Jacobians, {} error-test / {} convergence failures\n",
                 st.steps, st.rhs_evals, st.jacobian_evals, st.error_test_failures,
                 st.nonlinear_convergence_failures);
      fmt::print("  {} s closed loop in {:.3f} ms (median of {})\n\n", tf, 1e3 * r.seconds, repeats);
    }
    fmt::print("{}\n", ok ? "check passed: final states match the analytic solution" : "CHECK FAILED");
  }
  return ok ? example::exit_ok : example::exit_check_failed;
}

}  // namespace

int main(int argc, char** argv) {
  return example::guarded_main("biped_fl", [&] { return run(argc, argv); });
}
