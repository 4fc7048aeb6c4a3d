// SPDX-License-Identifier: BSD-3-Clause
//
// atan_tracking: the paper's system (177)-(180) (Sec. 5, Figure 8). x1' = atan(x2) + d(t), x2' = u,
// y = x1, disturbance d = 0.8 sin 2t, reference y_d = -cos t, x0 = (-1, 0), alpha = (256, 16), eps = 1.
// The generic feedback-linearizing controller (A, b by automatic differentiation) is checked against the
// paper's closed form (180) along the simulated trajectory.
//
// Exact escape condition. With e = x1 - y_d and xi = atan(x2) - y_d' (the normal-form coordinates of
// the controller, L_f h = atan(x2)), the closed loop is, exactly and for as long as x2 is finite,
//   e' = xi + d,   xi' = -(a1/eps^2) e - (a2/eps) xi          (a1, a2) = (256, 16)
// because d/dt atan(x2) = u / (1 + x2^2) = y_d'' - (a1/eps^2) e - (a2/eps) xi. This is linear, so e and
// xi = e' - d exist for all t; x2 = tan(y_d' + xi) = tan(sin t + e' - d) exists exactly while
//   |z(t)| < pi/2,   z(t) = sin t + xi(t) = sin t - d(t) + e'(t),
// and x2 -> inf (a finite escape, u -> inf) at the first t where |z| = pi/2. The e' term matters:
// sin t - d alone (what an exact tracking with e' = 0 would need) underestimates |z| near the peaks.
// From x0 = (-1, 0): e(0) = 0, xi(0) = 0, so xi = -(a1/eps^2)/(s^2 + (a2/eps) s + a1/eps^2) d, linear in
// the amplitude. The program evaluates z in closed form (matrix exponential plus phasor), so the
// threshold amplitude (no escape on [0, tf]) follows by bisection of the convex max_t |z| in the
// amplitude; --find-max-amplitude also bisects on simulated runs and reports both.
// The steady error: e'' + 16 e' + 256 e = 16 d + d' = 12.8 sin 2t + 1.6 cos 2t (poles -8 +- 13.9j), amplitude
// 0.8 |16 + 2j| / |256 - 4 + 32j| = 0.0508; the simulated e must follow the closed-form e (checked).
// Checks (non-zero exit otherwise): the generic controller equals (180) along the trajectory (to 1e-13
// of its rounding scale); the simulated error equals the closed-form one; and the run reaches tf
// exactly when max |z| < pi/2 on [0, tf], and otherwise stops inside the predicted escape interval.
// With d = 0.8 sin 2t (the paper) |z| reaches pi/2 at t = 4.013314 s: Figure 8 cannot be reproduced
// past it. The largest amplitude without escape on [0, 10] s is 0.757207 (--find-max-amplitude).
// The escape is reported in ctrlkit's words: the simulation's Status (integration_failure), the time it
// reached and its message (the CVODE flag and a hint); CVODE itself prints nothing, since
// ctrlkit::simulation installs its own error handler, which records the message instead.
// Error figures are given per interval of [0, tf] only for the part the run reached: an interval after
// the escape is reported as not reached (null in --json), one cut by it with the time it ends at.
//
// Options, output and exit statuses follow docs/examples.md: --help, --json, --out DIR, --no-plot.
// Writes atan_tracking.csv (t, y, y_d, e, x2, u, e_exact) and atan_tracking.png (y and y_d, the error
// and its closed form); --find-max-amplitude writes no file.

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <iostream>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <ctrlkit/control/feedback_linearization.hpp>
#include <ctrlkit/control/reference.hpp>
#include <ctrlkit/models/atan_system.hpp>
#include <ctrlkit/simulation/closed_loop.hpp>

#include "common/cli.hpp"
#include "common/output.hpp"
#include "common/plot.hpp"

namespace {

using namespace ctrlkit;
using Reference = control::SinusoidReference<1>;
using Controller = control::FeedbackLinearization<2, models::AtanSystem, Reference>;
using cd = std::complex<double>;
constexpr double half_pi = std::numbers::pi / 2;

/// The paper's closed form (180).
double u_paper(double t, const Vector<double, 2>& x) {
  return (x(1) * x(1) + 1) *
         (std::cos(t) - 256 * (x(0) - (-std::cos(t))) - 16 * (std::atan(x(1)) - std::sin(t)));
}

struct Settings {
  double tf = 10, eps = 1, amplitude = 0.8, omega = 2, rtol = 1e-8, atol = 1e-10;
};

/// The exact error dynamics s = (e, xi), s' = A s + b d(t), A = [[0, 1], [-a1, -a2]], b = (1, 0),
/// d = amplitude sin(omega t), s(0) = 0 (x0 = (-1, 0) starts on y_d with atan(x2(0)) = y_d'(0)), in
/// closed form: s = s_p + e^{At}(-s_p(0)), s_p = Im(S e^{j omega t}), S = (j omega I - A)^{-1} b.
struct ErrorDynamics {
  double a1, a2, amplitude, omega;
  cd l1, l2, S_e, S_xi;
  ErrorDynamics(const Settings& s)
      : a1(256 / (s.eps * s.eps)), a2(16 / s.eps), amplitude(s.amplitude), omega(s.omega) {
    const cd disc = std::sqrt(cd(a2 * a2 - 4 * a1));
    l1 = 0.5 * (-a2 + disc);
    l2 = 0.5 * (-a2 - disc);
    // (j w I - A) S = b: j w S_e - S_xi = 1, a1 S_e + (j w + a2) S_xi = 0.
    const cd jw(0, omega), det = jw * (jw + a2) + a1;
    S_e = (jw + a2) / det;
    S_xi = -a1 / det;
  }
  /// (e, xi) at t, per unit amplitude times amplitude.
  [[nodiscard]] std::pair<double, double> at(double t) const {
    const cd ph = std::exp(cd(0, omega * t));
    const double pe = (S_e * ph).imag(), px = (S_xi * ph).imag();
    const double pe0 = S_e.imag(), px0 = S_xi.imag();
    // e^{At} = (e^{l1 t}(A - l2 I) - e^{l2 t}(A - l1 I)) / (l1 - l2), applied to -(pe0, px0).
    const cd E1 = std::exp(l1 * t), E2 = std::exp(l2 * t), dl = l1 - l2;
    const cd h_e = (E1 * (-l2 * -pe0 + -px0) - E2 * (-l1 * -pe0 + -px0)) / dl;
    const cd h_x = (E1 * (-a1 * -pe0 + (-a2 - l2) * -px0) - E2 * (-a1 * -pe0 + (-a2 - l1) * -px0)) / dl;
    return {amplitude * (pe + h_e.real()), amplitude * (px + h_x.real())};
  }
  /// z = atan(x2) = sin t + xi.
  [[nodiscard]] double z(double t) const { return std::sin(t) + at(t).second; }
};

/// max |z| on [0, tf] (dense scan at 1e-4 s, then golden-section refinement around the largest sample)
/// and the first time |z| reaches pi/2 (bisection to 1e-12 s), if any.
struct EscapeCondition {
  double z_max = 0, t_at_max = 0;
  std::optional<double> t_escape;
  double t_escape_end = 0;  // end of the first interval with |z| >= pi/2 (tf if it lasts)
};
EscapeCondition escape_condition(const ErrorDynamics& d, double tf) {
  EscapeCondition c;
  const int n = std::max(10, static_cast<int>(std::ceil(tf / 1e-4)));
  double prev_t = 0;
  for (int k = 0; k <= n; ++k) {
    const double t = tf * k / n, z = std::abs(d.z(t));
    if (!c.t_escape && z >= half_pi) {
      double lo = prev_t, hi = t;
      for (int it = 0; it < 60 && hi - lo > 1e-12; ++it) {
        const double mid = 0.5 * (lo + hi);
        (std::abs(d.z(mid)) >= half_pi ? hi : lo) = mid;
      }
      c.t_escape = hi;
      c.t_escape_end = tf;
    }
    if (c.t_escape && c.t_escape_end == tf && t > *c.t_escape && z < half_pi) {
      double lo = prev_t, hi = t;
      for (int it = 0; it < 60 && hi - lo > 1e-12; ++it) {
        const double mid = 0.5 * (lo + hi);
        (std::abs(d.z(mid)) >= half_pi ? lo : hi) = mid;
      }
      c.t_escape_end = lo;
    }
    if (z > c.z_max) {
      c.z_max = z;
      c.t_at_max = t;
    }
    prev_t = t;
  }
  // Golden section on [t_max - h, t_max + h]: |z| is smooth and unimodal there.
  double lo = std::max(0.0, c.t_at_max - tf / n), hi = std::min(tf, c.t_at_max + tf / n);
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  for (int it = 0; it < 80; ++it) {
    const double m1 = hi - g * (hi - lo), m2 = lo + g * (hi - lo);
    (std::abs(d.z(m1)) > std::abs(d.z(m2)) ? hi : lo) = (std::abs(d.z(m1)) > std::abs(d.z(m2)) ? m2 : m1);
  }
  const double tm = 0.5 * (lo + hi);
  if (std::abs(d.z(tm)) > c.z_max) {
    c.z_max = std::abs(d.z(tm));
    c.t_at_max = tm;
  }
  return c;
}

// Output and reference, then the error and its closed form; the escape time marked. Variables: datafile,
// plottitle, tstop (the time the run reached).
constexpr std::string_view plot_script = R"gp(
tstop = tstop + 0
set terminal pngcairo size 900,700 font ",11" noenhanced
set output outfile
set datafile separator ","
set multiplot layout 2,1 title plottitle
set grid
set xlabel "t [s]"
set arrow 1 from tstop, graph 0 to tstop, graph 1 nohead dt 3 lc rgb "#d62728"
set ylabel "y"
set key top right
plot datafile using 1:2 skip 1 with lines lw 2 title "y = x1", datafile using 1:3 skip 1 with lines dt 2 lw 2 title "y_d = -cos t"
set ylabel "y - y_d"
plot datafile using 1:4 skip 1 with lines lw 2 title "e (simulated)", datafile using 1:7 skip 1 with lines dt 2 lw 1 title "e (closed form)"
unset multiplot
)gp";

/// Max |e| over one interval [from, to) of [0, tf] (the last one closed), for the part the run reached.
struct Interval {
  double from = 0, to = 0;
  double reached_to = 0;            ///< min(to, t_reached); meaningful when `max_error` is set
  std::optional<double> max_error;  ///< empty: the run never reached the interval
};

struct RunResult {
  bool ok = false, escaped = false, escape_explained = false, bound_ok = false, controller_ok = false;
  double t_reached = 0, max_error = 0, ultimate = 0, max_u = 0, max_u_diff = 0, max_error_vs_exact = 0;
  std::optional<double> ultimate_bound;  ///< max |e| over [tf/2, tf]; empty unless the run reached tf
  std::vector<Interval> intervals;
  double predicted = 0;
  int cvode_flag = 0;
  long steps = 0, rhs_evals = 0;
  EscapeCondition condition;
  ctrlkit::Status status = ctrlkit::Status::success;
  std::string message;  // the simulation's own message on failure
};

/// The intervals [0, 1), [1, 2), [2, 5), [5, tf], cut at tf.
std::vector<Interval> intervals_of(double tf) {
  std::vector<Interval> v;
  double from = 0;
  for (const double edge : {1.0, 2.0, 5.0}) {
    if (edge >= tf) break;
    v.push_back({from, edge, 0.0, std::nullopt});
    from = edge;
  }
  v.push_back({from, tf, 0.0, std::nullopt});
  return v;
}

/// One closed-loop run at s.amplitude, with every check; fills `csv` when given.
RunResult run_once(const Settings& s, example::Csv* csv) {
  RunResult r;
  const models::AtanSystem model;
  // -cos t = sin(t - pi/2)
  const Reference yd(Vector<double, 1>(1.0), Vector<double, 1>(1.0), Vector<double, 1>(-std::numbers::pi / 2),
                     Vector<double, 1>(0.0));
  const Controller controller(model, Eigen::Matrix<int, 1, 1>(2),
                              control::TrackingGains::uniform(1, Eigen::Vector2d(256, 16), s.eps), yd);
  const double amplitude = s.amplitude, omega = s.omega;
  const auto disturbance = [amplitude, omega](double t) {
    return Vector<double, 1>(amplitude * std::sin(omega * t));
  };
  simulation::Options options;
  options.rtol = s.rtol;
  options.atol = s.atol;
  const auto grid = simulation::time_grid(0.0, s.tf, 1001);
  const auto tr = simulation::simulate_closed_loop(model, controller, disturbance,
                                                   Vector<double, 2>(-1.0, 0.0), grid, options);
  r.escaped = !tr.ok();
  r.status = tr.status;
  r.message = tr.message;
  r.cvode_flag = tr.cvode_flag;
  r.t_reached = tr.t_reached;
  r.steps = tr.stats.steps;
  r.rhs_evals = tr.stats.rhs_evals;

  const ErrorDynamics exact(s);
  r.condition = escape_condition(exact, s.tf);
  // Predicted steady-state error amplitude: |S_e| times the amplitude.
  r.predicted = s.amplitude * std::abs(exact.S_e);

  r.intervals = intervals_of(s.tf);
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double t = tr.t[k];
    const Vector<double, 2>& x = tr.x[k];
    const double u_generic = controller(t, x)(0), u180 = u_paper(t, x);
    r.max_u = std::max(r.max_u, std::abs(u180));
    // The rounding scale of (180): (1 + x2^2) times the sum of the magnitudes inside its bracket (the
    // bracket itself is d/dt atan(x2), which passes through 0 where atan(x2) peaks: relative to |u| the
    // comparison would be ill-conditioned there).
    const double scale = (1 + x(1) * x(1)) * (1 + std::abs(std::cos(t)) + 256 * std::abs(x(0) + std::cos(t)) +
                                              16 * std::abs(std::atan(x(1))) + 16 * std::abs(std::sin(t)));
    r.max_u_diff = std::max(r.max_u_diff, std::abs(u_generic - u180) / scale);
    const double e = x(0) + std::cos(t), e_exact = exact.at(t).first;
    r.max_error = std::max(r.max_error, std::abs(e));
    r.max_error_vs_exact = std::max(r.max_error_vs_exact, std::abs(e - e_exact));
    for (Interval& b : r.intervals)
      if (t >= b.from && (t < b.to || (t == b.to && b.to == s.tf))) {
        b.max_error = std::max(b.max_error.value_or(0.0), std::abs(e));
        b.reached_to = std::min(b.to, r.t_reached);
      }
    if (t >= s.tf / 2) r.ultimate = std::max(r.ultimate, std::abs(e));
    if (csv != nullptr) csv->row({t, x(0), -std::cos(t), e, x(1), tr.u[k](0), e_exact});
  }
  if (!r.escaped) r.ultimate_bound = r.ultimate;
  // (180) and the generic controller are the same formula, evaluated in another order: they agree to
  // a few ulps of the rounding scale above, sample by sample, also near an escape where |x2| ~ 1e150
  // and |u| ~ 1e303; 1e-13 leaves a wide margin.
  r.controller_ok = r.max_u_diff <= 1e-13;
  // The simulated error against the closed form: CVODE's global error at rtol 1e-8 on |e| <= 0.06 plus
  // the atol 1e-10 accumulated over the run; 1e-6 leaves a wide margin (1e-9 observed away from escapes).
  const bool exact_ok = r.max_error_vs_exact <= 1e-6;
  // The ultimate bound over the second half of the run is the steady-state amplitude (transient decays
  // as exp(-8 t): < 1e-17 after 5 s); 1 % covers the sampling of the peak on a 0.01 s grid.
  r.bound_ok = s.tf < 4 || std::abs(r.ultimate - r.predicted) <= 0.01 * r.predicted;
  // An escape is explained when the exact condition predicts one and CVODE stops inside the first
  // interval where |z| >= pi/2 (x2 = tan z undefined): at its start for a transversal crossing (1e-7 s
  // observed at amplitude 0.8), somewhere inside it when z only grazes pi/2 (just above the threshold
  // the interval is ~3e-4 s wide and x2 ~ 1e8 before it). 1e-4 s of slack on either side.
  r.escape_explained = r.escaped && r.condition.t_escape && r.t_reached >= *r.condition.t_escape - 1e-4 &&
                       r.t_reached <= r.condition.t_escape_end + 1e-4;
  const bool consistent = r.escaped ? r.escape_explained : (!r.condition.t_escape && r.bound_ok);
  r.ok = r.controller_ok && exact_ok && consistent;
  return r;
}

void print_run(const Settings& s, const RunResult& r) {
  std::printf("amplitude %.9g: ", s.amplitude);
  if (r.escaped)
    std::printf("finite escape at t = %.6f s (predicted: |z| >= pi/2 on [%.6f, %.6f] s)", r.t_reached,
                r.condition.t_escape.value_or(NAN), r.condition.t_escape_end);
  else
    std::printf("reached tf = %g s", s.tf);
  std::printf(", max |atan(x2)| = max |z| = %.9f (pi/2 = %.9f) at t = %.4f s, %s\n", r.condition.z_max,
              half_pi, r.condition.t_at_max, r.ok ? "consistent" : "INCONSISTENT");
}

example::JsonValue optional_json(const std::optional<double>& x) {
  return x ? example::JsonValue(*x) : example::JsonValue();
}

example::JsonValue intervals_json(const RunResult& r) {
  example::JsonValue v = example::JsonValue::array();
  for (const Interval& b : r.intervals)
    v.push_back({{"from", b.from},
                 {"to", b.to},
                 {"reached_to", b.max_error ? example::JsonValue(b.reached_to) : example::JsonValue()},
                 {"max_abs_error", optional_json(b.max_error)}});
  return v;
}

/// The largest amplitude without escape on [0, tf]: by the exact condition and by bisection on runs.
int find_max_amplitude(const example::App& app, const Settings& s) {
  // The exact threshold: max_t |z| is convex in the amplitude (z is affine in it), 1 at amplitude 0 for
  // tf >= pi/2, so {no escape} is an interval [0, a*): bisection.
  auto z_max = [&](double a) {
    Settings t = s;
    t.amplitude = a;
    return escape_condition(ErrorDynamics(t), s.tf).z_max;
  };
  double lo = 0, hi = 1;
  while (z_max(hi) < half_pi && hi < 1e6) hi *= 2;
  if (z_max(hi) < half_pi)
    throw example::UsageError("no amplitude up to 1e6 makes the run escape on [0, tf]");
  while (hi - lo > 1e-12 * hi) {
    const double mid = 0.5 * (lo + hi);
    (z_max(mid) < half_pi ? lo : hi) = mid;
  }
  const double exact = lo;
  // The simulated threshold: bisection on runs (escape or not), bracket width 1e-7 relative.
  double slo = 0, shi = std::max(hi, 1.0);
  int runs = 0;
  Settings t = s;
  while (shi - slo > 1e-7 * shi) {
    t.amplitude = 0.5 * (slo + shi);
    const RunResult r = run_once(t, nullptr);
    ++runs;
    (r.escaped ? shi : slo) = t.amplitude;
  }
  Settings below = s, above = s;
  below.amplitude = slo;
  above.amplitude = shi;
  const RunResult rb = run_once(below, nullptr), ra = run_once(above, nullptr);
  // The two thresholds agree when the bracket of runs contains the exact one, up to the bracket width.
  const bool agree = slo <= exact * (1 + 1e-7) && exact <= shi * (1 + 1e-7);
  const bool ok = !rb.escaped && rb.ok && ra.escaped && ra.ok && agree;
  if (app.json()) {
    example::print_json({{"program", "atan_tracking"},
                         {"mode", "find_max_amplitude"},
                         {"tf", s.tf},
                         {"eps", s.eps},
                         {"omega", s.omega},
                         {"rtol", s.rtol},
                         {"atol", s.atol},
                         {"max_amplitude_exact", exact},
                         {"max_amplitude_simulated_low", slo},
                         {"max_amplitude_simulated_high", shi},
                         {"bisection_runs", runs},
                         {"below_escaped", rb.escaped},
                         {"below_z_max", rb.condition.z_max},
                         {"below_ok", rb.ok},
                         {"above_escaped", ra.escaped},
                         {"above_status", std::string(to_string(ra.status))},
                         {"above_t_reached", ra.t_reached},
                         {"above_t_escape_predicted", optional_json(ra.condition.t_escape)},
                         {"above_z_max", ra.condition.z_max},
                         {"above_ok", ra.ok},
                         {"ok", ok}});
  } else {
    std::printf("Largest disturbance amplitude without finite escape on [0, %g] s (omega = %g, eps = %g):\n",
                s.tf, s.omega, s.eps);
    std::printf("  exact condition max |sin t + xi(t)| < pi/2: a* = %.6f (%.12g)\n", exact, exact);
    std::printf("  bisection on simulated runs (%d runs): a* in [%.9g, %.9g] -> %.6f\n", runs, slo, shi, slo);
    std::printf("bracketing runs:\n  ");
    print_run(below, rb);
    std::printf("  ");
    print_run(above, ra);
    std::cout << (ok ? "check passed: the runs just below and above the threshold behave as predicted\n"
                     : "CHECK FAILED\n");
  }
  return ok ? example::exit_ok : example::exit_check_failed;
}

int run(int argc, char** argv) {
  Settings s;
  bool find_max = false;
  example::App app(
      "atan_tracking",
      "The paper's system (177): feedback-linearizing tracking of -cos t under a sin(omega t) (Figure 8), "
      "the finite escape it has at the paper's amplitude 0.8, and the exact condition that predicts it.");
  const example::Range tolerance{0.0, 1.0, true};
  app.number("--tf", s.tf, "final time [s]", example::Range{0.0, 1000.0, true})
      .number("--eps", s.eps, "eps of the gains (the paper: 1)", example::Range{0.0, 100.0, true})
      .number("--amplitude", s.amplitude, "disturbance amplitude a", example::Range::between(0, 100))
      .number("--omega", s.omega, "disturbance frequency omega [rad/s]", example::Range{0.0, 1000.0, true})
      .number("--rtol", s.rtol, "CVODE relative tolerance", tolerance)
      .number("--atol", s.atol, "CVODE absolute tolerance", tolerance)
      .flag(
          "--find-max-amplitude", find_max,
          "bisect the largest amplitude without escape on [0, tf] (simulated runs and the exact condition); "
          "writes no file");
  if (const auto code = app.parse(argc, argv)) return *code;
  const example::OutputDir out(app.out_dir());
  std::ostream& log = app.log();
  if (find_max) return find_max_amplitude(app, s);

  example::Csv csv({"t", "y", "y_d", "e", "x2", "u", "e_exact"});
  const RunResult r = run_once(s, &csv);
  const auto written = csv.save(out, "atan_tracking.csv", log);
  bool ok = r.ok;
  if (app.plot()) {
    const std::string title =
        r.escaped ? fmt::format("System (177) under {} sin {}t: finite escape at t = {:.4f} s", s.amplitude,
                                s.omega, r.t_reached)
                  : fmt::format("System (177) under {} sin {}t: y tracks y_d = -cos t", s.amplitude, s.omega);
    ok &= example::plot(out, plot_script,
                        {{"datafile", written.string()},
                         {"plottitle", title},
                         {"tstop", fmt::format("{}", r.escaped ? r.t_reached : s.tf)}},
                        "atan_tracking.png", log) != example::PlotOutcome::failed;
  }
  const std::string status(to_string(r.status));
  if (app.json()) {
    example::print_json(
        {{"program", "atan_tracking"},
         {"tf", s.tf},
         {"eps", s.eps},
         {"amplitude", s.amplitude},
         {"omega", s.omega},
         {"rtol", s.rtol},
         {"atol", s.atol},
         {"status", status},
         {"t_reached", r.t_reached},
         {"simulation_message", r.escaped ? example::JsonValue(r.message) : example::JsonValue()},
         {"escaped", r.escaped},
         {"t_escape_predicted", optional_json(r.condition.t_escape)},
         {"escape_explained", r.escape_explained},
         {"max_abs_atan_x2", r.condition.z_max},
         {"max_error", r.max_error},
         {"error_by_interval", intervals_json(r)},
         {"ultimate_error_bound", optional_json(r.ultimate_bound)},
         {"predicted_steady_amplitude", r.predicted},
         {"max_error_vs_exact", r.max_error_vs_exact},
         {"controller_vs_180_max_scaled_diff", r.max_u_diff},
         {"max_abs_u", r.max_u},
         {"steps", r.steps},
         {"rhs_evaluations", r.rhs_evals},
         {"ok", ok}});
    return ok ? example::exit_ok : example::exit_check_failed;
  }
  std::printf("\nSystem (177): x1' = atan(x2) + %g sin %gt, x2' = u; y_d = -cos t, x0 = (-1, 0)\n",
              s.amplitude, s.omega);
  std::printf("FL controller alpha = (256, 16), eps = %g; CVODE BDF rtol %g, atol %g\n", s.eps, s.rtol,
              s.atol);
  if (r.escaped)
    std::printf("simulation: status %s, stopped at t = %.6f s of %g s\n", status.c_str(), r.t_reached, s.tf);
  else
    std::printf("simulation: status %s, reached tf = %g s\n", status.c_str(), s.tf);
  std::printf("\nmax |y - y_d|:\n");
  for (const Interval& b : r.intervals) {
    const char* close = b.to == s.tf ? "]" : ")";
    if (!b.max_error)
      std::printf("  [%g, %g%s s: not reached\n", b.from, b.to, close);
    else if (b.reached_to < b.to)
      std::printf("  [%g, %g%s s: %.4f up to t = %.4f s, where the run stopped\n", b.from, b.to, close,
                  *b.max_error, b.reached_to);
    else
      std::printf("  [%g, %g%s s: %.4f\n", b.from, b.to, close, *b.max_error);
  }
  std::printf(
      "exact condition: atan(x2) = z = sin t - d + e' must stay in (-pi/2, pi/2); max |z| on [0, %g] = %.6f "
      "at t = %.4f s\n",
      s.tf, r.condition.z_max, r.condition.t_at_max);
  if (r.escaped) {
    if (r.condition.t_escape)
      std::printf(
          "FINITE ESCAPE, as predicted: |z| reaches pi/2 = %.6f at t = %.6f s, where x2 = tan z -> inf and u "
          "-> "
          "inf (max |u| %.3g); the run stopped %.2g s from it\n",
          half_pi, *r.condition.t_escape, r.max_u, std::abs(r.t_reached - *r.condition.t_escape));
    else
      std::printf(
          "the run stopped, NOT EXPLAINED: max |z| = %.6f < pi/2, the exact condition predicts no escape\n",
          r.condition.z_max);
    std::printf("  the simulation's message: %s\n", r.message.c_str());
    std::printf("  before that, max |y - y_d| = %.4f (predicted steady amplitude %.4f)\n", r.max_error,
                r.predicted);
  } else {
    std::printf("no escape (max |z| < pi/2, as predicted: %s)\n", r.condition.t_escape ? "NO" : "yes");
    std::printf("ultimate error bound (t >= %g s): %.4f; predicted steady amplitude %.4f (%.1f %% of %g)\n",
                s.tf / 2, r.ultimate, r.predicted, 100 * r.ultimate / std::max(s.amplitude, 1e-300),
                s.amplitude);
  }
  std::printf("simulated error vs the closed-form linear error: max diff %.2e\n", r.max_error_vs_exact);
  std::printf("generic controller vs (180): max diff %.2e of the rounding scale of (180)\n", r.max_u_diff);
  std::printf("CVODE: %ld steps, %ld RHS evaluations\n", r.steps, r.rhs_evals);
  std::cout << (ok ? "check passed\n" : "CHECK FAILED\n");
  return ok ? example::exit_ok : example::exit_check_failed;
}

}  // namespace

int main(int argc, char** argv) {
  return example::guarded_main("atan_tracking", [&] { return run(argc, argv); });
}
