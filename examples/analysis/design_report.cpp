// SPDX-License-Identifier: BSD-3-Clause
//
// design_report: the biped paper's "human-machine interface" as a command. For a model and a
// feedback-linearizing design (eps, gains alpha, reference, disturbance a sin(omega t) along q) it
// prints the relative degrees, the involutivity of span{g}, the condition number of the decoupling
// matrix over a sampled box around x0, the Lyapunov matrices E_L, the convergence certificate
// (Theorem 2, Appendix B) in the reading chosen by --reading (docs/analysis.md, "Readings of
// Theorem 2"; --reading all prints every reading) with pass/fail, and the peak torque; then it
// simulates the closed loop (CVODE) and renders ||e_bar(t)|| against the certified balls (the
// paper's Figures 5-7) with gnuplot.
//
// Models, each with its own design (the paper's for biped and atan):
//   biped     five-link biped (App. A), eps = 0.1, alpha = (1000, 1000), y_d = 0, 0.1 sin t on th1'';
//   atan      system (177)-(180): eps = 1, alpha = (256, 16), y_d = -cos t, d = 0.8 sin 2t on x1',
//             x0 = (-1, 0); --reference is refused (the reference is the paper's -cos t);
//   flexible  Spong's flexible joint (relative degree 4), eps = 0.1, alpha = (1, 4, 6, 4), 0.1 sin t
//             on the link acceleration, whose gain L_q L_f^3 h depends on x (max over the box).
// k = 200 sqrt(eps) for every model (the paper's choice for the biped; it gives none for (177)).
//
// Two certificates are printed besides the chosen reading: the same argument with the Young weight
// that minimises the radius, and the direct Lyapunov bound of the same V_i without the Young split
// (docs/paper-reproduction.md). Consistency checks (non-zero exit on failure): the simulation
// reaches tf and ||e_bar(t)|| stays below every bound that certifies something.
//
// Expected output (--model biped): r = 2 for all joints, span{g} involutive, the paper's
// certificate fails (P < 0), the direct bound holds with ultimate bound ~1e-4, peak torque ~1e5.
// --model atan: the paper's design has a finite escape at t = 4.013 s (atan(x2) reaches pi/2,
// examples/control/atan_tracking), reported as such; the bounds hold up to it.
//
// Wording: a certificate is "computed" when every A_L^i is Hurwitz (its Status is success; otherwise
// nothing in it is meaningful); whether it certifies anything is a separate line: the hypothesis of
// Theorem 2 (P > 0 and S*S2 > 1) "holds" or "is not met", and the verdict says what follows.
//
// Options, output and exit statuses follow docs/examples.md: --help, --json, --out DIR, --no-plot.
// Writes design_report_<model>.csv (t, error_norm, direct_bound, direct_ultimate, young_bound,
// young_ultimate) and design_report_<model>.png.
//
// The program is split in two halves (design_report.hpp): this file never instantiates a model;
// design_report_<model>.cpp hold the models, their AD and the CVODE loop.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SVD>

#include <ctrlkit/analysis/convergence_certificate.hpp>
#include <ctrlkit/analysis/stability.hpp>

#include "analysis/design_report.hpp"
#include "common/cli.hpp"
#include "common/output.hpp"
#include "common/plot.hpp"

namespace {

using namespace ctrlkit;
using design_report::ModelRun;
using design_report::Settings;

// The direct Lyapunov bound for output i: V = e' E e, eps e' = A_L e + phi w, dV/dt <= (1/eps)(-|e|^2
// + 2 |e| beta), beta = |E phi| w_bar; with theta = 1/2, V(t) <= max(V(0) e^{-gamma t}, lambda_max
// (2 beta / theta)^2), gamma = (1 - theta)/(eps lambda_max).
struct DirectBound {
  std::vector<Eigen::MatrixXd> E;
  std::vector<double> lmin, lmax, beta, gamma, v0;
  double theta = 0.5;
  [[nodiscard]] double at(double t) const {
    double s = 0;
    for (std::size_t i = 0; i < E.size(); ++i) {
      const double floor = lmax[i] * std::pow(2 * beta[i] / theta, 2);
      s += std::max(v0[i] * std::exp(-gamma[i] * t), floor) / lmin[i];
    }
    return std::sqrt(s);
  }
  [[nodiscard]] double ultimate() const {
    double s = 0;
    for (std::size_t i = 0; i < E.size(); ++i) s += lmax[i] * std::pow(2 * beta[i] / theta, 2) / lmin[i];
    return std::sqrt(s);
  }
  [[nodiscard]] double rate() const { return 0.5 * *std::min_element(gamma.begin(), gamma.end()); }
};

std::string matrix_text(const Eigen::MatrixXd& M) {
  std::string s = "[";
  for (Eigen::Index r = 0; r < M.rows(); ++r) {
    s += r ? "; " : "";
    for (Eigen::Index c = 0; c < M.cols(); ++c) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%s%.7g", c ? " " : "", M(r, c));
      s += buf;
    }
  }
  return s + "]";
}

example::JsonValue flat(const Eigen::MatrixXd& M) {
  example::JsonValue v = example::JsonValue::array();
  for (Eigen::Index r = 0; r < M.rows(); ++r)
    for (Eigen::Index c = 0; c < M.cols(); ++c) v.push_back(M(r, c));
  return v;
}

/// What a certificate establishes, in one phrase.
std::string verdict(const analysis::ConvergenceCertificate& c) {
  if (c.status != Status::success) return "NOT CERTIFIED: some A_L^i is not Hurwitz";
  if (c.condition_holds) return "CERTIFIED: the rate and the ultimate bound below hold";
  if (c.S > 0)
    return "hypothesis not met (S*S2 <= 1), but S > 0: the rate and the bound of (A121) still hold";
  return "NOT CERTIFIED: nothing follows from this reading (S <= 0)";
}

// A certificate (fields of ConvergenceCertificate, equation numbers of the paper) in words that do not
// contradict each other: "computed" for a certificate whose every A_L^i is Hurwitz, and then whether
// the hypothesis of Theorem 2 holds.
std::string certificate_text(const analysis::ConvergenceCertificate& c) {
  std::string s = fmt::format("  theorem {}, reading {}, eps = {}, k = {:.6g}\n", c.theorem,
                              analysis::to_string(c.reading), c.eps, c.k);
  if (c.status != Status::success) {
    s += fmt::format("  not computed: {} (some A_L^i is not Hurwitz)\n", ctrlkit::to_string(c.status));
    return s;
  }
  s += "  computed: every A_L^i is Hurwitz\n";
  for (std::size_t i = 0; i < c.E_L.size(); ++i) {
    s += fmt::format("  output {}: E_L = {}, lambda in [{:.6g}, {:.6g}]", i + 1, matrix_text(c.E_L[i]),
                     c.lambda_min[i], c.lambda_max[i]);
    if (i < c.phi_norm.size())
      s += fmt::format(", |phi| = {:.6g}, d = {:.6g}", c.phi_norm[i], c.disturbance_penalty[i]);
    s += "\n";
  }
  s += fmt::format("  lambda*_max = {:.6g} (116), lambda*_min = {:.6g} (117)\n", c.lambda_max_star,
                   c.lambda_min_star);
  if (c.theorem == 1) s += fmt::format("  P11 = {:.6g} (156), P12 = {:.6g} (157)\n", c.P11, c.P12);
  s += fmt::format("  P = {:.6g} {}, alpha_s = {:.6g}, S = {:.6g}\n", c.P,
                   c.theorem == 1 ? "(P22, 158)" : "(168)", c.alpha_s, c.S);
  s += fmt::format("  S1 = {:.6g}, S2 = {:.6g}, Q_min = {:.6g}, Q_max = {:.6g}\n", c.S1, c.S2, c.Q_min,
                   c.Q_max);
  s += fmt::format("  hypothesis of Theorem {} (P > 0 and S*S2 > 1): P {}, S*S2 = {:.6g} {}: {}\n", c.theorem,
                   c.P_positive ? "> 0" : "<= 0", c.S_times_S2, c.S_times_S2 > 1 ? "> 1" : "<= 1",
                   c.condition_holds ? "holds" : "not met");
  if (c.S > 0) {
    s += fmt::format("  rate S*S2/Q_max = {:.6g}, output-error rate S*S2/(2 Q_max) = {:.6g}\n", c.rate,
                     c.output_rate);
    s += fmt::format("  radius sqrt(S1/(S*S2)) = {:.6g}, ultimate bound radius*sqrt(Q_max/Q_min) = {:.6g}\n",
                     c.radius, c.ultimate_bound);
  } else {
    s += "  rate, radius and ultimate bound: none (S <= 0)\n";
  }
  return s + "  -> " + verdict(c) + "\n";
}

example::JsonValue certificate_json(const analysis::ConvergenceCertificate& c, double young) {
  // nlohmann/json writes a non-finite number (the radius when S <= 0) as null.
  return {{"reading", std::string(analysis::to_string(c.reading))},
          {"young_weight", young},
          {"status", std::string(ctrlkit::to_string(c.status))},
          {"lambda_max_star", c.lambda_max_star},
          {"lambda_min_star", c.lambda_min_star},
          {"P", c.P},
          {"alpha_s", c.alpha_s},
          {"S", c.S},
          {"S1", c.S1},
          {"S2", c.S2},
          {"Q_min", c.Q_min},
          {"Q_max", c.Q_max},
          {"S_times_S2", c.S_times_S2},
          {"rate", c.rate},
          {"output_rate", c.output_rate},
          {"radius", c.radius},
          {"ultimate_bound", c.ultimate_bound},
          {"P_positive", c.P_positive},
          {"condition_holds", c.condition_holds},
          {"verdict", verdict(c)}};
}

// ||e_bar(t)|| against the direct Lyapunov bound and its ultimate bound (the paper's Figures 5-7).
// Variables: datafile, plottitle, tstop (where the simulation stopped).
constexpr std::string_view plot_script = R"gp(
tstop = tstop + 0
set terminal pngcairo size 900,560 font ",11" noenhanced
set output outfile
set datafile separator ","
set title plottitle
set xlabel "t [s]"
set ylabel "||e_bar(t)||"
set logscale y
set format y "%.0e"
set grid
set key top right
set xrange [0:tstop]
plot datafile using 1:2 skip 1 with lines lw 2 title "simulated ||e_bar||", \
     datafile using 1:3 skip 1 with lines lw 2 dt 2 title "direct Lyapunov bound", \
     datafile using 1:4 skip 1 with lines lw 2 dt 4 lc rgb "#d62728" title "its ultimate bound"
)gp";

// What the user chose; an empty value takes the model's own design.
struct Choices {
  std::string model = "biped", reading = "corrected";
  std::optional<double> eps, reference, amplitude, omega, theta0, box;
  std::vector<double> alpha;
  double tf = 10;
};

// The model's own design for every setting the user left unset (the paper's for biped and atan).
// \throws example::UsageError when a setting does not apply to the model.
Settings apply_defaults(const Choices& c) {
  struct Design {
    double eps, theta0, box, reference, amplitude, omega;
    std::vector<double> alpha;
  };
  // (177)-(180): u = (x2^2 + 1)[cos t - 256 (x1 + cos t) - 16 (atan x2 - sin t)], i.e. eps = 1,
  // alpha = (256, 16), y_d = -cos t; d = 0.8 sin 2t (178); x0 = (-1, 0) (Figure 8 starts on y_d).
  // Flexible joint: (s + 1)^4, poles at -1/eps; link and motor velocities reach a few rad/s (box 5).
  const Design d = c.model == "atan"       ? Design{1, -1, 1, 0, 0.8, 2, {256, 16}}
                   : c.model == "flexible" ? Design{0.1, 0.2, 5, 0, 1, 1, {1, 4, 6, 4}}
                                           : Design{0.1, 0.2, 0.3, 0, 1, 1, {1000, 1000}};
  if (c.model == "atan" && c.reference)
    throw example::UsageError(
        "--reference: --model atan tracks the paper's y_d = -cos t of (180); a constant reference applies to "
        "--model biped and flexible only");
  Settings s;
  s.model = c.model;
  s.reading = c.reading;
  s.tf = c.tf;
  s.eps = c.eps.value_or(d.eps);
  s.theta0 = c.theta0.value_or(d.theta0);
  s.box = c.box.value_or(d.box);
  s.reference = c.reference.value_or(d.reference);
  s.amplitude = c.amplitude.value_or(d.amplitude);
  s.omega = c.omega.value_or(d.omega);
  s.alpha = c.alpha.empty() ? d.alpha : c.alpha;
  return s;
}

int report(const example::App& app, const example::OutputDir& out, const Settings& s, const ModelRun& run) {
  const int p = run.outputs;
  std::ostream& log = app.log();
  bool ok = true;
  const Eigen::VectorXd alpha =
      Eigen::Map<const Eigen::VectorXd>(s.alpha.data(), Eigen::Index(s.alpha.size()));

  double cond_max = 0, cond_min = std::numeric_limits<double>::infinity();
  for (const Eigen::MatrixXd& A : run.decoupling) {
    const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(A).singularValues();
    const double c =
        sv(sv.size() - 1) > 0 ? sv(0) / sv(sv.size() - 1) : std::numeric_limits<double>::infinity();
    cond_max = std::max(cond_max, c);
    cond_min = std::min(cond_min, c);
  }

  // Certificates at k = 200 sqrt(eps).
  const double k = 200 * std::sqrt(s.eps), wbar = std::abs(s.amplitude);
  analysis::CertificateDesign design;
  design.gains.assign(static_cast<std::size_t>(p), alpha);
  design.disturbance_gains = run.Phi;
  design.disturbance_bound = wbar;
  std::vector<analysis::CertificateReading> readings;
  for (const analysis::CertificateReading r : analysis::certificate_readings)
    if (s.reading == "all" || s.reading == analysis::to_string(r)) readings.push_back(r);
  std::vector<analysis::ConvergenceCertificate> chosen;
  for (const analysis::CertificateReading r : readings)
    chosen.push_back(analysis::certify_convergence(design, s.eps, k, r));
  const analysis::ConvergenceCertificate paper = analysis::certify_convergence(design, s.eps, k);
  design.young_weight = 1.0;
  const analysis::ConvergenceCertificate unit = analysis::certify_convergence(design, s.eps, k);
  double d1 = 0;
  for (double d : unit.disturbance_penalty) d1 += d;
  const double a = 1.0 / (s.eps * unit.lambda_max_star);
  // Young weight minimising the radius: P(c) = a - d(1)/c, radius^2 ~ c / P(c), optimum c = 2 d(1)/a.
  design.young_weight = d1 > 0 ? 2 * d1 / a : analysis::CertificateDesign{}.young_weight;
  const analysis::ConvergenceCertificate best = analysis::certify_convergence(design, s.eps, k);

  if (!run.integration_ok) ok = false;
  DirectBound direct;
  for (int i = 0; i < p; ++i) {
    const std::size_t si = static_cast<std::size_t>(i);
    Eigen::MatrixXd F = run.Phi[si];
    double sc = s.eps;
    for (Eigen::Index j = 0; j < F.rows(); ++j, sc *= s.eps) F.row(j) *= sc;
    const Eigen::MatrixXd& E = best.E_L[si];
    direct.E.push_back(E);
    direct.lmin.push_back(best.lambda_min[si]);
    direct.lmax.push_back(best.lambda_max[si]);
    direct.beta.push_back((E * F).norm() * wbar);  // Frobenius >= spectral norm: still a bound
    direct.gamma.push_back((1 - direct.theta) / (s.eps * best.lambda_max[si]));
    direct.v0.push_back(run.e0[si].dot(E * run.e0[si]));
  }
  double L0 = 0;
  for (std::size_t i = 0; i < direct.v0.size(); ++i) L0 += 0.5 * k * direct.v0[i];
  const double allowance = 1e-8;  // CVODE global error of this contracting loop: a small multiple of atol
  double peak_torque = 0, tail = 0, worst_ratio = 0, max_error = 0;
  bool tail_seen = false;
  example::Csv csv({"t", "error_norm", "direct_bound", "direct_ultimate", "young_bound", "young_ultimate"});
  for (std::size_t j = 0; j < run.t.size(); ++j) {
    double nrm2 = 0;
    for (const auto& ei : run.e[j]) nrm2 += ei.squaredNorm();
    const double nrm = std::sqrt(nrm2), t = run.t[j];
    max_error = std::max(max_error, nrm);
    peak_torque = std::max(peak_torque, run.max_abs_u[j]);
    if (t >= 0.5 * s.tf) {
      tail = std::max(tail, nrm);
      tail_seen = true;
    }
    const double db = direct.at(t);
    worst_ratio = std::max(worst_ratio, nrm / (db + allowance));
    double yb = std::numeric_limits<double>::infinity();
    if (best.S > 0) {
      yb = std::sqrt(L0 / best.Q_min) * std::exp(-best.output_rate * t) + best.ultimate_bound;
      if (nrm > yb + allowance) ok = false;
    }
    csv.row({t, nrm, db, direct.ultimate(), yb, best.ultimate_bound});
  }
  if (worst_ratio > 1) ok = false;

  // Settling time of each output error e_i = y_i - y_d (2 % of |e_i(0)|, the regulation semantics of
  // Table 2): the output time after the last sample with |e_i| >= band, and the crossing itself,
  // interpolating ln|e_i| linearly between the two samples around it (exact for an exponential decay,
  // which is what the error of a feedback-linearised loop is once the fast pole has died out).
  // NaN (null in --json, "-" in the text): the error never settled inside the run.
  std::vector<double> settle_grid(static_cast<std::size_t>(p), NAN), settle(static_cast<std::size_t>(p), NAN);
  for (int i = 0; i < p; ++i) {
    const std::size_t si = static_cast<std::size_t>(i);
    const double band = 0.02 * std::abs(run.e0[si](0));
    std::size_t last = run.t.size();  // last sample with |e| >= band
    for (std::size_t j = 0; j < run.t.size(); ++j)
      if (std::abs(run.e[j][si](0)) >= band) last = j;
    if (band > 0 && run.integration_ok && last + 1 < run.t.size()) {
      const double ea = std::abs(run.e[last][si](0)), eb = std::abs(run.e[last + 1][si](0));
      settle_grid[si] = run.t[last + 1];
      settle[si] =
          eb > 0 ? run.t[last] + (run.t[last + 1] - run.t[last]) * std::log(ea / band) / std::log(ea / eb)
                 : run.t[last + 1];
    }
  }
  if (paper.condition_holds && paper.S > 0 && tail_seen && tail > paper.ultimate_bound) ok = false;

  const std::string name = "design_report_" + s.model;
  const auto written = csv.save(out, name + ".csv", log);
  if (app.plot()) {
    const std::string title = fmt::format(
        "{}, eps = {}{}", s.model, s.eps,
        run.integration_ok ? std::string()
                           : fmt::format(" (the simulation stopped at t = {:.4f} s)", run.t_reached));
    ok &= example::plot(out, plot_script,
                        {{"datafile", written.string()},
                         {"plottitle", title},
                         {"tstop", fmt::format("{}", run.integration_ok ? s.tf : run.t_reached)}},
                        name + ".png", log) != example::PlotOutcome::failed;
  }

  const std::string reference =
      run.reference_text.empty() ? fmt::format("{}", s.reference) : run.reference_text;
  std::string failure;
  if (!run.integration_ok) {
    failure =
        fmt::format("status {} at t = {:.4f} s of {} s ({})", run.status, run.t_reached, s.tf, run.message);
    if (s.model == "atan")
      failure +=
          "; for (177) this is the expected finite escape: x2 = tan(y_d' + e_bar_2/eps) leaves R when "
          "atan(x2) "
          "reaches pi/2, while e_bar stays bounded (examples/control/atan_tracking --find-max-amplitude "
          "gives the "
          "largest amplitude without escape)";
  }

  if (app.json()) {
    example::JsonValue phis = example::JsonValue::array(), certs = example::JsonValue::array();
    for (const auto& F : run.Phi) phis.push_back(flat(F));
    for (const auto& c : chosen) certs.push_back(certificate_json(c, 1.0 / 46.0));
    example::print_json({{"program", "design_report"},
                         {"model", s.model},
                         {"eps", s.eps},
                         {"k", k},
                         {"tf", s.tf},
                         {"alpha", s.alpha},
                         {"reference", reference},
                         {"disturbance_amplitude", s.amplitude},
                         {"disturbance_omega", s.omega},
                         {"theta0", s.theta0},
                         {"relative_degrees", run.degrees},
                         {"involutive", run.involutive},
                         {"involutivity_residual", run.involutivity_residual},
                         {"decoupling_condition_max", cond_max},
                         {"decoupling_condition_min", cond_min},
                         {"box_halfwidth", s.box},
                         {"box_samples", run.decoupling.size()},
                         {"disturbance_gains_state_dependent", run.phi_state_dependent},
                         {"disturbance_gains", phis},
                         {"E_L", flat(paper.E_L[0])},
                         {"certificates", certs},
                         {"certificate_paper", certificate_json(paper, 1.0 / 46.0)},
                         {"certificate_best_young", certificate_json(best, design.young_weight)},
                         {"direct_output_rate", direct.rate()},
                         {"direct_ultimate_bound", direct.ultimate()},
                         {"simulation_status", run.status},
                         {"integration_ok", run.integration_ok},
                         {"t_reached", run.t_reached},
                         {"failure", failure.empty() ? example::JsonValue() : example::JsonValue(failure)},
                         {"max_error_norm", max_error},
                         {"observed_ultimate", tail_seen ? example::JsonValue(tail) : example::JsonValue()},
                         {"settling_time_grid", settle_grid},
                         {"settling_time", settle},
                         {"peak_torque", peak_torque},
                         {"ok", ok}});
    return ok ? example::exit_ok : example::exit_check_failed;
  }
  std::string alpha_text;
  for (std::size_t i = 0; i < s.alpha.size(); ++i)
    alpha_text += fmt::format("{}{}", i ? ", " : "", s.alpha[i]);
  std::string degrees, phi_text, settle_text;
  for (int d : run.degrees) degrees += fmt::format(" {}", d);
  for (const auto& F : run.Phi) phi_text += " " + matrix_text(F);
  for (int i = 0; i < p; ++i) {
    const std::size_t si = static_cast<std::size_t>(i);
    settle_text += std::isnan(settle[si]) ? std::string(" -")
                                          : fmt::format(" {:.5f} [{:.4g}]", settle[si], settle_grid[si]);
  }
  std::cout << fmt::format(
                   "design_report: model {}, eps = {}, k = 200 sqrt(eps) = {:.6g}, alpha = ({}), "
                   "y_d = {}, w = {} sin({} t)\n",
                   s.model, s.eps, k, alpha_text, reference, s.amplitude, s.omega)
            << "relative degrees:" << degrees << "\n"
            << fmt::format("span{{g}} involutive at x0: {} (residual {:.2e})\n",
                           run.involutive ? "yes" : "no", run.involutivity_residual)
            << fmt::format("cond(decoupling matrix) over x0 +- {} ({} samples): {:.4g} .. {:.4g}\n", s.box,
                           run.decoupling.size(), cond_min, cond_max)
            << fmt::format("disturbance gains Phi^i ({}):{}\n",
                           run.phi_state_dependent ? "state-dependent: max over the box" : "constant",
                           phi_text)
            << "E_L^1 = " << matrix_text(paper.E_L[0]) << "\n\n";
  for (const auto& c : chosen)
    std::cout << fmt::format("Certificate, reading {} (Young weight 1/46):\n", analysis::to_string(c.reading))
              << certificate_text(c) << "\n";
  std::cout << fmt::format("Same argument (reading corrected), Young weight {:.4g} (minimises the radius):\n",
                           design.young_weight)
            << certificate_text(best) << "\n"
            << fmt::format(
                   "Direct Lyapunov bound (no Young split, theta = 1/2): output rate {:.4g} 1/s, "
                   "ultimate bound {:.4g}\n",
                   direct.rate(), direct.ultimate());
  if (failure.empty())
    std::cout << fmt::format("simulation: status {}, reached tf = {} s\n", run.status, s.tf);
  else
    std::cout << "simulation: " << failure << "\n";
  std::cout << fmt::format("simulation: max ||e_bar|| = {:.4g}", max_error)
            << (tail_seen ? fmt::format(", over the second half <= {:.4g}", tail) : std::string())
            << fmt::format("; max ||e_bar|| / direct bound = {:.4f}\n", worst_ratio)
            << "settling time of y_i - y_d (2 % of |e_i(0)|), crossing [first output time after it]:"
            << settle_text << " s\n"
            << fmt::format("peak torque: {:.4g}\n", peak_torque);
  if (ok)
    std::cout << "check passed: the simulation respects every certified bound\n";
  else
    std::cout << "CHECK FAILED" << (run.integration_ok ? "" : ": the run did not reach tf") << "\n";
  return ok ? example::exit_ok : example::exit_check_failed;
}

int run(int argc, char** argv) {
  Choices c;
  std::vector<std::string> readings;
  for (const analysis::CertificateReading r : analysis::certificate_readings)
    readings.emplace_back(analysis::to_string(r));
  readings.emplace_back("all");
  example::App app("design_report",
                   "Feedback-linearizing design report: structure, convergence certificate (Theorem 2), "
                   "simulation against "
                   "the certified ball. Options without a default take the model's own design.");
  app.text("--model", "NAME", c.model, "biped | atan | flexible (each with its own design, see the source)",
           {"biped", "atan", "flexible"})
      .text("--reading", "NAME", c.reading,
            "reading of Theorem 2 (docs/analysis.md): " + fmt::format("{}", fmt::join(readings, " | ")),
            readings)
      .number("--eps", c.eps, "eps (the model's: biped and flexible 0.1, atan 1)", example::Range::positive())
      .numbers("--alpha", c.alpha,
               "gains alpha_1,...,alpha_r (the model's: biped 1000,1000; atan 256,16; flexible 1,4,6,4)",
               example::Range::positive())
      .number("--reference", c.reference, "constant reference y_d of every output (biped, flexible: 0)")
      .number("--amplitude", c.amplitude,
              "disturbance amplitude a of w = a sin(omega t) (the model's: biped 1, atan 0.8, flexible 1)",
              example::Range::non_negative())
      .number("--omega", c.omega,
              "disturbance frequency omega [rad/s] (the model's: biped 1, atan 2, flexible 1)",
              example::Range::non_negative())
      .number("--theta0", c.theta0,
              "initial output value, other states at rest (the model's: biped 0.2, atan -1, flexible 0.2)")
      .number(
          "--box", c.box,
          "half-width of the sampled operating box around x0 (the model's: biped 0.3, atan 1, flexible 5)",
          example::Range::positive())
      .number("--tf", c.tf, "final time [s]", example::Range{0.0, 1000.0, true});
  if (const auto code = app.parse(argc, argv)) return *code;
  const Settings s = apply_defaults(c);
  const Eigen::VectorXd alpha =
      Eigen::Map<const Eigen::VectorXd>(s.alpha.data(), Eigen::Index(s.alpha.size()));
  if (!analysis::check_hurwitz(analysis::companion_matrix(alpha)).stable)
    throw example::UsageError("--alpha is not Hurwitz (s^r + alpha_r s^(r-1) + ... + alpha_1)");
  const example::OutputDir out(app.out_dir());
  const ModelRun run = s.model == "biped"  ? design_report::run_biped(s)
                       : s.model == "atan" ? design_report::run_atan(s)
                                           : design_report::run_flexible(s);
  if (!run.error.empty()) throw example::UsageError(run.error);
  return report(app, out, s, run);
}

}  // namespace

int main(int argc, char** argv) {
  return example::guarded_main("design_report", [&] { return run(argc, argv); });
}
