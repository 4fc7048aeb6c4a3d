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
// The program is split in two halves (design_report.hpp): this file never instantiates a model;
// design_report_<model>.cpp hold the models, their AD and the CVODE loop.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SVD>

#include <ctrlkit/analysis/convergence_certificate.hpp>
#include <ctrlkit/analysis/stability.hpp>

#include "analysis/design_report.hpp"
#include "common/example_support.hpp"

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

std::vector<double> flat(const Eigen::MatrixXd& M) {
  std::vector<double> v;
  for (Eigen::Index r = 0; r < M.rows(); ++r)
    for (Eigen::Index c = 0; c < M.cols(); ++c) v.push_back(M(r, c));
  return v;
}

example::Json finite_or_inf(double v) { return std::isfinite(v) ? example::Json(v) : example::Json("inf"); }

example::Json certificate_json(const analysis::ConvergenceCertificate& c, double young) {
  auto j = example::Json::object();
  j.set("reading", std::string(analysis::to_string(c.reading))).set("young_weight", young);
  j.set("lambda_max_star", c.lambda_max_star).set("lambda_min_star", c.lambda_min_star);
  j.set("P", c.P).set("alpha_s", c.alpha_s).set("S", c.S);
  j.set("S1", c.S1).set("S2", c.S2).set("Q_min", c.Q_min).set("Q_max", c.Q_max);
  j.set("S_times_S2", c.S_times_S2).set("rate", c.rate).set("output_rate", c.output_rate);
  j.set("radius", finite_or_inf(c.radius)).set("ultimate_bound", finite_or_inf(c.ultimate_bound));
  j.set("P_positive", c.P_positive).set("condition_holds", c.condition_holds);
  return j;
}

// CVODE's failure flags in words (cvode.h: CV_TOO_MUCH_WORK = -1, CV_TOO_MUCH_ACC = -2,
// CV_ERR_FAILURE = -3, CV_CONV_FAILURE = -4).
std::string failure_words(int flag) {
  switch (flag) {
    case -1:
      return "too many internal steps before the next output time";
    case -2:
      return "the tolerances could not be met in double precision";
    case -3:
      return "the local error test failed repeatedly with the step size at its minimum";
    case -4:
      return "the Newton iteration failed to converge with the step size at its minimum";
    default:
      return "CVODE flag " + std::to_string(flag);
  }
}

// The model's own design for every setting the user left unset; an error message when a setting does
// not apply to the model.
std::string apply_defaults(Settings& s) {
  const bool ref_given = !std::isnan(s.reference);
  auto set = [](double& v, double d) {
    if (std::isnan(v)) v = d;
  };
  if (s.model == "biped") {
    set(s.eps, 0.1);
    if (s.alpha.empty()) s.alpha = {1000, 1000};
    set(s.theta0, 0.2);
    set(s.box, 0.3);
    set(s.reference, 0);
    if (s.amplitude < 0) s.amplitude = 1;
    if (s.omega < 0) s.omega = 1;
  } else if (s.model == "atan") {
    // (177)-(180): u = (x2^2 + 1)[cos t - 256 (x1 + cos t) - 16 (atan x2 - sin t)], i.e. eps = 1,
    // alpha = (256, 16), y_d = -cos t; d = 0.8 sin 2t (178); x0 = (-1, 0) (Figure 8 starts on y_d).
    if (ref_given)
      return "--reference: --model atan tracks the paper's y_d = -cos t of (180); a constant reference "
             "applies to --model biped and flexible only";
    set(s.eps, 1);
    if (s.alpha.empty()) s.alpha = {256, 16};
    set(s.theta0, -1);
    set(s.box, 1);
    if (s.amplitude < 0) s.amplitude = 0.8;
    if (s.omega < 0) s.omega = 2;
  } else if (s.model == "flexible") {
    set(s.eps, 0.1);
    if (s.alpha.empty()) s.alpha = {1, 4, 6, 4};  // (s + 1)^4: poles at -1/eps
    set(s.theta0, 0.2);
    set(s.box, 5);  // link and motor velocities reach a few rad/s
    set(s.reference, 0);
    if (s.amplitude < 0) s.amplitude = 1;
    if (s.omega < 0) s.omega = 1;
  } else {
    return "unknown --model '" + s.model + "' (biped | atan | flexible)";
  }
  if (!(s.eps > 0) || !(s.tf > 0) || !(s.box > 0)) return "expected positive --eps, --tf and --box";
  return {};
}

int report(const Settings& s, const ModelRun& run) {
  const int p = run.outputs;
  std::ostream& log = s.json ? std::cerr : std::cout;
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
  const std::string csv = s.out + "/design_report_" + s.model + ".csv";
  std::ofstream f(csv);
  f << "t,error_norm,direct_bound,direct_ultimate,young_bound,young_ultimate\n";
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
    f << t << "," << nrm << "," << db << "," << direct.ultimate() << "," << yb << "," << best.ultimate_bound
      << "\n";
  }
  f.close();
  if (worst_ratio > 1) ok = false;

  // Settling time of each output error e_i = y_i - y_d (2 % of |e_i(0)|, the regulation semantics of
  // Table 2): the output time after the last sample with |e_i| >= band, and the crossing itself,
  // interpolating ln|e_i| linearly between the two samples around it (exact for an exponential decay,
  // which is what the error of a feedback-linearised loop is once the fast pole has died out).
  std::vector<example::Json> settle_grid_json, settle_json;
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
    settle_grid_json.push_back(std::isnan(settle_grid[si]) ? example::Json()
                                                           : example::Json(settle_grid[si]));
    settle_json.push_back(std::isnan(settle[si]) ? example::Json() : example::Json(settle[si]));
  }
  if (paper.condition_holds && paper.S > 0 && tail_seen && tail > paper.ultimate_bound) ok = false;

  if (!s.no_plot && ok)
    ok &= example::render(std::filesystem::path(CTRLKIT_SOURCE_DIR) / "examples/analysis/design_report.gp",
                          {{"datafile", csv}, {"plottitle", s.model + ", eps = " + std::to_string(s.eps)}},
                          s.out + "/design_report_" + s.model + ".png", log);

  char ref_buf[32];
  std::snprintf(ref_buf, sizeof ref_buf, "%g", s.reference);
  const std::string reference = run.reference_text.empty() ? ref_buf : run.reference_text;
  std::string failure;
  if (!run.integration_ok) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "the integration stopped at t = %.4f s of %g s: %s", run.t_reached, s.tf,
                  failure_words(run.cvode_flag).c_str());
    failure = buf;
    if (s.model == "atan")
      failure +=
          "; for (177) this is a finite escape: x2 = tan(y_d' + e_bar_2/eps) leaves R when atan(x2) reaches "
          "pi/2, while e_bar stays bounded (examples/control/atan_tracking --find-max-amplitude gives the "
          "largest amplitude without escape)";
  }

  if (s.json) {
    auto o = example::Json::object();
    std::vector<double> r;
    for (int d : run.degrees) r.push_back(d);
    o.set("program", "design_report").set("model", s.model).set("eps", s.eps).set("k", k).set("tf", s.tf);
    o.set("alpha", s.alpha).set("reference", reference).set("disturbance_amplitude", s.amplitude);
    o.set("disturbance_omega", s.omega).set("relative_degrees", r).set("involutive", run.involutive);
    o.set("involutivity_residual", run.involutivity_residual).set("decoupling_condition_max", cond_max);
    o.set("decoupling_condition_min", cond_min)
        .set("box_halfwidth", s.box)
        .set("box_samples", int(run.decoupling.size()));
    o.set("disturbance_gains_state_dependent", run.phi_state_dependent);
    std::vector<example::Json> phis;
    for (const auto& F : run.Phi) phis.push_back(flat(F));
    o.set("disturbance_gains", example::Json::array(phis)).set("E_L", flat(paper.E_L[0]));
    std::vector<example::Json> certs;
    for (const auto& c : chosen) certs.push_back(certificate_json(c, 1.0 / 46.0));
    o.set("certificates", example::Json::array(certs));
    o.set("certificate_paper", certificate_json(paper, 1.0 / 46.0));
    o.set("certificate_best_young", certificate_json(best, design.young_weight));
    o.set("direct_output_rate", direct.rate()).set("direct_ultimate_bound", direct.ultimate());
    o.set("integration_ok", run.integration_ok).set("t_reached", run.t_reached);
    o.set("failure", failure.empty() ? example::Json() : example::Json(failure));
    o.set("max_error_norm", max_error);
    o.set("observed_ultimate", tail_seen ? example::Json(tail) : example::Json());
    o.set("settling_time_grid", example::Json::array(settle_grid_json));
    o.set("settling_time", example::Json::array(settle_json));
    o.set("peak_torque", peak_torque).set("ok", ok);
    std::cout << o.str() << "\n";
  } else {
    std::printf("design_report: model %s, eps = %g, k = 200 sqrt(eps) = %g, alpha = (", s.model.c_str(),
                s.eps, k);
    for (std::size_t i = 0; i < s.alpha.size(); ++i) std::printf("%s%g", i ? ", " : "", s.alpha[i]);
    std::printf("), y_d = %s, w = %g sin(%g t)\n", reference.c_str(), s.amplitude, s.omega);
    std::printf("relative degrees:");
    for (int d : run.degrees) std::printf(" %d", d);
    std::printf("\nspan{g} involutive at x0: %s (residual %.2e)\n", run.involutive ? "yes" : "no",
                run.involutivity_residual);
    std::printf("cond(decoupling matrix) over x0 +- %g (%zu samples): %.4g .. %.4g\n", s.box,
                run.decoupling.size(), cond_min, cond_max);
    std::printf("disturbance gains Phi^i (%s):",
                run.phi_state_dependent ? "state-dependent: max over the box" : "constant");
    for (const auto& F : run.Phi) std::printf(" %s", matrix_text(F).c_str());
    std::printf("\nE_L^1 = %s\n\n", matrix_text(paper.E_L[0]).c_str());
    for (const auto& c : chosen) {
      std::printf("Certificate, reading %s (Young weight 1/46):\n",
                  std::string(analysis::to_string(c.reading)).c_str());
      std::cout << c;
      std::printf("  -> %s\n\n", c.condition_holds ? "PASS" : "FAIL (condition S*S2 > 1 / P > 0 not met)");
    }
    std::printf("Same argument (reading corrected), Young weight %.4g (minimises the radius):\n",
                design.young_weight);
    std::cout << best;
    std::printf("  -> %s\n\n", best.condition_holds
                                   ? "PASS"
                                   : (best.S > 0 ? "S*S2 <= 1, but S > 0: rate and bound (A121) valid"
                                                 : "FAIL: nothing certified"));
    std::printf(
        "Direct Lyapunov bound (no Young split, theta = 1/2): output rate %.4g 1/s, ultimate bound %.4g\n",
        direct.rate(), direct.ultimate());
    if (!failure.empty()) std::printf("simulation: %s\n", failure.c_str());
    std::printf("simulation: max ||e_bar|| = %.4g", max_error);
    if (tail_seen) std::printf(", over the second half <= %.4g", tail);
    std::printf("; max ||e_bar|| / direct bound = %.4f\n", worst_ratio);
    std::printf("settling time of y_i - y_d (2 %% of |e_i(0)|), crossing [first output time after it]:");
    for (int i = 0; i < p; ++i) {
      const std::size_t si = static_cast<std::size_t>(i);
      if (std::isnan(settle[si]))
        std::printf(" -");
      else
        std::printf(" %.5f [%.4g]", settle[si], settle_grid[si]);
    }
    std::printf(" s\npeak torque: %.4g\nwrote %s\n", peak_torque, csv.c_str());
    if (ok)
      std::cout << "check passed: the simulation respects every certified bound\n";
    else
      std::cout << "CHECK FAILED" << (run.integration_ok ? "" : ": the run did not reach tf") << "\n";
  }
  return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Settings s;
  std::string alpha_text;
  example::Cli cli(
      "design_report",
      "Feedback-linearizing design report: structure, certificate, simulation against the certified ball.");
  cli.text("--model", "NAME", "biped | atan | flexible (each with its own design, see the source)", s.model);
  cli.text(
      "--reading", "NAME",
      "reading of Theorem 2: corrected (default) | printed_paper_eigenvalue | printed_corrected_eigenvalue | "
      "appendix_paper_eigenvalue | appendix_corrected_eigenvalue | corrected_paper_P | all",
      s.reading);
  cli.number("--eps", "eps > 0 (default: biped, flexible 0.1; atan 1)", s.eps);
  cli.text("--alpha", "LIST",
           "gains alpha_1,...,alpha_r (default: biped 1000,1000; atan 256,16; flexible 1,4,6,4)", alpha_text);
  cli.number("--reference", "constant reference y_d of every output (biped, flexible; default 0)",
             s.reference);
  cli.number("--amplitude",
             "disturbance amplitude a of w = a sin(omega t) (default: biped 1, atan 0.8, flexible 1)",
             s.amplitude);
  cli.number("--omega", "disturbance frequency omega [rad/s] (default: biped 1, atan 2, flexible 1)",
             s.omega);
  cli.number("--theta0",
             "initial output value, other states at rest (default: biped 0.2, atan -1, flexible 0.2)",
             s.theta0);
  cli.number("--box",
             "half-width of the sampled operating box around x0 (default: biped 0.3, atan 1, flexible 5)",
             s.box);
  cli.number("--tf", "final time [s]", s.tf);
  cli.text("--out", "DIR", "folder for the CSV and PNG files", s.out);
  cli.flag("--json", "print every quantity as one JSON object", s.json);
  cli.flag("--no-plot", "do not render the PNG", s.no_plot);
  if (const auto code = cli.parse(argc, argv)) return *code;
  bool known_reading = s.reading == "all";
  for (const analysis::CertificateReading r : analysis::certificate_readings)
    known_reading |= s.reading == analysis::to_string(r);
  if (!known_reading) {
    std::cerr << "design_report: unknown --reading '" << s.reading << "'\n";
    return 2;
  }
  if (!alpha_text.empty()) {
    const auto v = example::parse_list(alpha_text);
    if (!v) {
      std::cerr << "design_report: --alpha: expected a comma-separated list of numbers\n";
      return 2;
    }
    s.alpha = *v;
  }
  if (const std::string e = apply_defaults(s); !e.empty()) {
    std::cerr << "design_report: " << e << "\n";
    return 2;
  }
  const Eigen::VectorXd alpha =
      Eigen::Map<const Eigen::VectorXd>(s.alpha.data(), Eigen::Index(s.alpha.size()));
  if (!analysis::check_hurwitz(analysis::companion_matrix(alpha)).stable) {
    std::cerr << "design_report: --alpha is not Hurwitz (s^r + alpha_r s^(r-1) + ... + alpha_1)\n";
    return 2;
  }
  std::filesystem::create_directories(s.out);
  try {
    const ModelRun run = s.model == "biped"  ? design_report::run_biped(s)
                         : s.model == "atan" ? design_report::run_atan(s)
                                             : design_report::run_flexible(s);
    if (!run.error.empty()) {
      std::cerr << "design_report: " << run.error << "\n";
      return 2;
    }
    return report(s, run);
  } catch (const ctrlkit::invalid_argument& e) {
    std::cerr << "design_report: " << e.what() << "\n";
    return 2;
  }
}
