// SPDX-License-Identifier: BSD-3-Clause
//
// atan_tracking: the paper's system (177)-(180) (Sec. 5, Figure 8). x1' = atan(x2) + d(t), x2' = u,
// y = x1, disturbance d = 0.8 sin 2t, reference y_d = -cos t, x0 = (-1, 0), alpha = (256, 16), eps = 1.
// The generic feedback-linearizing controller (A, b by automatic differentiation) is checked against the
// paper's closed form (180) along the simulated trajectory.
//
// What the linear error dynamics predict: with e = x1 - y_d the loop obeys, while x stays finite,
//   e'' + 16 e' + 256 e = 16 d + d' = 12.8 sin 2t + 1.6 cos 2t
// (poles -8 +- 13.9j), a persistent error of amplitude 0.8 |16 + 2j| / |256 - 4 + 32j| = 0.0508.
// What happens: x1' = atan(x2) + d can only follow y_d' = sin t if atan(x2) = sin t - d + e', and
// max |sin t - 0.8 sin 2t| = 1.5710 > pi/2 (near t = 2.16 and 4.11 s): the exact linearization then
// demands x2 -> inf and u = (1 + x2^2)(...) -> inf, a finite escape. CVODE stops near t = 4.01 s.
// Up to there the error stays within the predicted 0.0508. This program reports both and checks
// (non-zero exit otherwise): the generic controller equals (180) along the trajectory (relative
// 1e-11), and either the run reaches tf with the predicted ultimate bound, or it fails and the escape
// is explained by the atan bound.

#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include <ctrlkit/control/feedback_linearization.hpp>
#include <ctrlkit/control/reference.hpp>
#include <ctrlkit/models/atan_system.hpp>
#include <ctrlkit/simulation/closed_loop.hpp>

#include "common/example_support.hpp"

namespace {

using namespace ctrlkit;
using Reference = control::SinusoidReference<1>;
using Controller = control::FeedbackLinearization<2, models::AtanSystem, Reference>;

/// The paper's closed form (180).
double u_paper(double t, const Vector<double, 2>& x) {
  return (x(1) * x(1) + 1) *
         (std::cos(t) - 256 * (x(0) - (-std::cos(t))) - 16 * (std::atan(x(1)) - std::sin(t)));
}

}  // namespace

int main(int argc, char** argv) {
  double tf = 10, eps = 1, amplitude = 0.8, omega = 2, rtol = 1e-8, atol = 1e-10;
  std::string out_dir = ".";
  bool json = false, no_plot = false;
  example::Cli cli(
      "atan_tracking",
      "The paper's system (177): feedback-linearizing tracking of -cos t under 0.8 sin 2t (Figure 8).");
  cli.number("--tf", "final time [s]", tf);
  cli.number("--eps", "eps (the paper: 1)", eps);
  cli.number("--amplitude", "disturbance amplitude", amplitude);
  cli.number("--omega", "disturbance frequency [rad/s]", omega);
  cli.number("--rtol", "CVODE relative tolerance", rtol);
  cli.number("--atol", "CVODE absolute tolerance", atol);
  cli.text("--out", "DIR", "folder for CSV and PNG files", out_dir);
  cli.flag("--json", "print the figures as one JSON object", json);
  cli.flag("--no-plot", "do not render the PNG file", no_plot);
  if (const auto code = cli.parse(argc, argv)) return *code;
  if (tf <= 0 || eps <= 0 || rtol <= 0 || atol <= 0 || omega <= 0) {
    std::cerr << "atan_tracking: expected positive --tf, --eps, --omega, --rtol and --atol\n";
    return 2;
  }
  std::filesystem::create_directories(out_dir);
  std::ostream& log = json ? std::cerr : std::cout;

  const models::AtanSystem model;
  // -cos t = sin(t - pi/2)
  const Reference yd(Vector<double, 1>(1.0), Vector<double, 1>(1.0), Vector<double, 1>(-std::numbers::pi / 2),
                     Vector<double, 1>(0.0));
  const Controller controller(model, Eigen::Matrix<int, 1, 1>(2),
                              control::TrackingGains::uniform(1, Eigen::Vector2d(256, 16), eps), yd);
  const auto disturbance = [&](double t) { return Vector<double, 1>(amplitude * std::sin(omega * t)); };
  simulation::Options options;
  options.rtol = rtol;
  options.atol = atol;
  const auto grid = simulation::time_grid(0.0, tf, 1001);
  const auto tr = simulation::simulate_closed_loop(model, controller, disturbance,
                                                   Vector<double, 2>(-1.0, 0.0), grid, options);
  bool ok = tr.ok();
  if (!ok) log << tr.message << "\n";

  // Predicted steady-state error amplitude: e'' + (a2/eps) e' + (a1/eps^2) e = (a2/eps) d + d'.
  const double a1 = 256 / (eps * eps), a2 = 16 / eps;
  const std::complex<double> jw(0.0, omega);
  const double predicted = amplitude * std::abs((a2 + jw) / (a1 + a2 * jw + jw * jw));

  // The largest atan(x2) that exact tracking with e' = 0 would need.
  double required = 0;
  for (int k = 0; k <= 100000; ++k) {
    const double t = tf * k / 100000.0;
    required = std::max(required, std::abs(std::sin(t) - amplitude * std::sin(omega * t)));
  }
  double max_u_diff = 0, max_u = 0, ultimate = 0, max_error = 0;
  double error_at[4] = {0, 0, 0, 0};  // max |e| over [0,1), [1,2), [2,5), [5,tf]
  std::ofstream f(out_dir + "/atan_tracking.csv");
  f << "t,y,y_d,e,x2,u\n";
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double t = tr.t[k];
    const Vector<double, 2>& x = tr.x[k];
    const double u_generic = controller(t, x)(0), u180 = u_paper(t, x);
    max_u = std::max(max_u, std::abs(u180));
    max_u_diff = std::max(max_u_diff, std::abs(u_generic - u180) / std::max(1.0, std::abs(u180)));
    const double e = x(0) + std::cos(t);
    max_error = std::max(max_error, std::abs(e));
    const int bin = t < 1 ? 0 : t < 2 ? 1 : t < 5 ? 2 : 3;
    error_at[bin] = std::max(error_at[bin], std::abs(e));
    if (t >= tf / 2) ultimate = std::max(ultimate, std::abs(e));
    f << t << "," << x(0) << "," << -std::cos(t) << "," << e << "," << x(1) << "," << tr.u[k](0) << "\n";
  }
  f.close();
  log << "wrote " << out_dir << "/atan_tracking.csv\n";
  // (180) and the generic controller are the same formula: agreement to rounding of |u| (1e-12 relative).
  // max_u_diff is relative to max(1, |u|) sample by sample (|u| grows without bound near the escape).
  // Same formula, other evaluation order: 3e-13 on a bounded run; near the escape (|x2| ~ 1e150) the
  // products with 1 + x2^2 lose a few thousand ulps (1.7e-12 observed), hence 1e-11.
  const bool controller_ok = max_u_diff <= 1e-11;
  // The ultimate bound over the second half of the run is the steady-state amplitude (transient decays
  // as exp(-8 t): < 1e-17 after 5 s); 1 % covers the sampling of the peak on a 0.01 s grid.
  const bool bound_ok = tf < 4 || std::abs(ultimate - predicted) <= 0.01 * predicted;
  const bool escaped = !tr.ok();
  // Before the escape the error obeys the linear ODE: |e| <= predicted amplitude plus the decaying
  // transient from e(0) = 0 (which peaks below the steady amplitude here); 2 % margin for sampling.
  const bool escape_explained = escaped && required > std::numbers::pi / 2 && max_error <= 1.02 * predicted;
  ok = controller_ok && (escaped ? escape_explained : bound_ok);
  if (!no_plot)
    ok &=
        example::render(std::filesystem::path(CTRLKIT_SOURCE_DIR) / "examples/control/atan_tracking.gp",
                        {{"datafile", out_dir + "/atan_tracking.csv"}}, out_dir + "/atan_tracking.png", log);

  if (json) {
    auto o = example::Json::object();
    o.set("program", "atan_tracking").set("tf", tf).set("eps", eps).set("amplitude", amplitude);
    o.set("omega", omega)
        .set("rtol", rtol)
        .set("atol", atol)
        .set("status", std::string(to_string(tr.status)));
    o.set("max_error", max_error)
        .set("max_error_by_interval", std::vector<double>(error_at, error_at + 4))
        .set("ultimate_error_bound", ultimate)
        .set("predicted_steady_amplitude", predicted);
    o.set("controller_vs_180_max_rel_diff", max_u_diff).set("max_abs_u", max_u);
    o.set("escaped", escaped).set("t_reached", tr.t_reached).set("required_max_atan_x2", required);
    o.set("steps", tr.stats.steps).set("rhs_evaluations", tr.stats.rhs_evals).set("ok", ok);
    std::cout << o.str() << "\n";
    return ok ? 0 : 1;
  }
  std::printf("\nSystem (177): x1' = atan(x2) + %g sin %gt, x2' = u; y_d = -cos t, x0 = (-1, 0)\n", amplitude,
              omega);
  std::printf("FL controller alpha = (256, 16), eps = %g; CVODE BDF rtol %g, atol %g\n\n", eps, rtol, atol);
  std::printf("max |y - y_d|:  [0,1) s %.4f   [1,2) s %.4f   [2,5) s %.4f   [5,%g] s %.4f\n", error_at[0],
              error_at[1], error_at[2], tf, error_at[3]);
  if (escaped) {
    std::printf("FINITE ESCAPE: the integration stopped at t = %.4f s (%s)\n", tr.t_reached,
                std::string(to_string(tr.status)).c_str());
    std::printf(
        "  exact tracking needs atan(x2) up to %.4f > pi/2 = %.4f: x2 -> inf, u -> inf (max |u| %.3g)\n",
        required, std::numbers::pi / 2, max_u);
    std::printf(
        "  before that, max |y - y_d| = %.4f (predicted steady amplitude %.4f, %.1f %% of the "
        "disturbance amplitude %g)\n",
        max_error, predicted, 100 * max_error / amplitude, amplitude);
  } else {
    std::printf("ultimate error bound (t >= %g s): %.4f; predicted steady amplitude %.4f (%.1f %% of %g)\n",
                tf / 2, ultimate, predicted, 100 * ultimate / amplitude, amplitude);
  }
  std::printf("generic controller vs (180): max relative diff %.2e\n", max_u_diff);
  std::printf("CVODE: %ld steps, %ld RHS evaluations\n", tr.stats.steps, tr.stats.rhs_evals);
  std::cout << (ok ? "check passed\n" : "CHECK FAILED\n");
  return ok ? 0 : 1;
}
