// SPDX-License-Identifier: BSD-3-Clause
//
// design_report: the biped paper's "human-machine interface" as a command. For a model and a
// feedback-linearizing design (eps, gains alpha, constant reference, disturbance a sin(omega t)
// along q) it prints the relative degrees, the involutivity of span{g}, the condition number of the
// decoupling matrix over a sampled box around x0, the Lyapunov matrices E_L, the convergence
// certificate (Theorem 2, Appendix B) with pass/fail, and the peak torque; then it simulates the
// closed loop (CVODE) and renders ||e_bar(t)|| against the certified balls (the paper's Figures
// 5-7) with gnuplot.
//
// Models: biped (five-link biped, App. A; 0.1 sin t on th1''), atan (system (177); 0.8 sin 2t on
// x1'), flexible (Spong's flexible joint, relative degree 4; 0.1 sin t on the link acceleration,
// whose gain L_q L_f^3 h depends on x: the maximum over the box is used).
//
// Two certificates are printed: the paper's (Young weight c = 1/46) and the same argument with the
// Young weight that minimises the radius; and the direct Lyapunov bound of the same V_i without
// the Young split (docs/paper-reproduction.md). Consistency checks (non-zero exit on failure):
// the simulation succeeds and ||e_bar(t)|| stays below every bound that certifies something.
//
// Expected output (--model biped): r = 2 for all joints, span{g} involutive, the paper's
// certificate fails (P < 0), the direct bound holds with ultimate bound ~1e-4, peak torque ~1e5.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SVD>

#include <ctrlkit/analysis.hpp>
#include <ctrlkit/autodiff/lie_bracket.hpp>
#include <ctrlkit/control.hpp>
#include <ctrlkit/models.hpp>
#include <ctrlkit/simulation.hpp>

#include "common/example_support.hpp"

namespace {

using namespace ctrlkit;

struct Settings {
  std::string model = "biped";
  double eps = 0.1, tf = 10, reference = 0, amplitude = -1, omega = -1, theta0 = std::nan(""),
         box = std::nan("");
  std::vector<double> alpha;
  std::string out = ".";
  bool json = false, no_plot = false;
};

struct Bounds {
  double P = 0, rate = 0, ultimate = 0;
};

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

template <int K, class Nominal>
int report(const Settings& s, const Nominal& nominal, const Matrix<double, Nominal::state_dim, 1>& q,
           const Vector<double, Nominal::state_dim>& x0) {
  constexpr int n = Nominal::state_dim, p = Nominal::output_dim;
  using Plant = models::AdditiveDisturbance<Nominal, 1>;
  using Reference = control::ConstantReference<p>;
  const Plant plant(nominal, q);
  std::ostream& log = s.json ? std::cerr : std::cout;
  bool ok = true;

  // Structure at x0.
  const auto rd = control::relative_degree<K>(nominal, x0);
  const auto inv = ad::input_involutivity(nominal, x0);
  if (rd.status != Status::success) {
    std::cerr << "design_report: relative degree undefined at x0: " << rd.message << "\n";
    return 1;
  }
  if (rd.degrees.maxCoeff() > K || static_cast<int>(s.alpha.size()) != rd.degrees.maxCoeff()) {
    std::cerr << "design_report: --alpha needs " << rd.degrees.maxCoeff() << " coefficients (the relative "
              << "degree), got " << s.alpha.size() << "\n";
    return 2;
  }
  const Eigen::VectorXd alpha =
      Eigen::Map<const Eigen::VectorXd>(s.alpha.data(), Eigen::Index(s.alpha.size()));
  if (!analysis::check_hurwitz(analysis::companion_matrix(alpha)).stable) {
    std::cerr << "design_report: --alpha is not Hurwitz (s^r + alpha_r s^(r-1) + ... + alpha_1)\n";
    return 2;
  }

  // Operating region: the box x0 +- box (every coordinate).
  const Vector<double, n> lo = x0.array() - s.box, hi = x0.array() + s.box;
  const auto samples = analysis::box_samples(lo, hi, 200, 20261213, 10);
  double cond_max = 0, cond_min = std::numeric_limits<double>::infinity();
  for (const auto& x : samples) {
    const auto d = ad::decoupling<K>(nominal, x, rd.degrees);
    const Eigen::MatrixXd A = d.A;
    const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(A).singularValues();
    const double c =
        sv(sv.size() - 1) > 0 ? sv(0) / sv(sv.size() - 1) : std::numeric_limits<double>::infinity();
    cond_max = std::max(cond_max, c);
    cond_min = std::min(cond_min, c);
  }
  const analysis::DisturbanceGains phi = analysis::disturbance_gains<K>(plant, rd.degrees, samples);

  // Certificates at k = 200 sqrt(eps).
  const double k = 200 * std::sqrt(s.eps), wbar = std::abs(s.amplitude);
  analysis::CertificateDesign design = analysis::make_certificate_design(
      std::vector<Eigen::VectorXd>(static_cast<std::size_t>(p), alpha), phi, wbar);
  const analysis::ConvergenceCertificate paper = analysis::certify_convergence(design, s.eps, k);
  design.young_weight = 1.0;
  const analysis::ConvergenceCertificate unit = analysis::certify_convergence(design, s.eps, k);
  double d1 = 0;
  for (double d : unit.disturbance_penalty) d1 += d;
  const double a = 1.0 / (s.eps * unit.lambda_max_star);
  // Young weight minimising the radius: P(c) = a - d(1)/c, radius^2 ~ c / P(c), optimum c = 2 d(1)/a.
  design.young_weight = d1 > 0 ? 2 * d1 / a : analysis::CertificateDesign{}.young_weight;
  const analysis::ConvergenceCertificate best = analysis::certify_convergence(design, s.eps, k);

  // Simulation.
  control::TrackingGains gains(std::vector<Eigen::VectorXd>(static_cast<std::size_t>(p), alpha), s.eps);
  const control::FeedbackLinearization<K, Nominal, Reference> controller(
      nominal, rd.degrees, gains, Reference(Vector<double, p>::Constant(s.reference)));
  const double amp = s.amplitude, om = s.omega;
  const auto w = [amp, om](double t) { return Vector<double, 1>(amp * std::sin(om * t)); };
  std::vector<double> grid;
  for (int j = 0; j <= 2000; ++j) grid.push_back(s.tf * j / 2000.0);
  simulation::Options opt;
  opt.rtol = 1e-9;
  opt.atol = 1e-11;
  const auto tr =
      simulation::simulate_closed_loop(plant, controller, w, x0, std::span<const double>(grid), opt);
  if (tr.status != Status::success) {
    log << "CHECK FAILED: integration failed at t = " << tr.t.back() << "\n";
    ok = false;
  }
  // Scaled errors e_bar_i = (e_i, eps e_i', ..., eps^{r-1} e_i^{(r-1)}), e_i^{(j)} = L_f^j h_i - y_d^{(j)}.
  auto scaled = [&](const Vector<double, n>& x) {
    const auto d = ad::decoupling<K>(nominal, x, rd.degrees);
    std::vector<Eigen::VectorXd> e(static_cast<std::size_t>(p));
    for (int i = 0; i < p; ++i) {
      e[static_cast<std::size_t>(i)].resize(rd.degrees(i));
      double sc = 1;
      for (int j = 0; j < rd.degrees(i); ++j, sc *= s.eps)
        e[static_cast<std::size_t>(i)](j) = sc * (d.lie(i, j) - (j == 0 ? s.reference : 0.0));
    }
    return e;
  };
  DirectBound direct;
  {
    const auto e0 = scaled(x0);
    for (int i = 0; i < p; ++i) {
      const std::size_t si = static_cast<std::size_t>(i);
      Eigen::MatrixXd F = phi.Phi[si];
      double sc = s.eps;
      for (Eigen::Index j = 0; j < F.rows(); ++j, sc *= s.eps) F.row(j) *= sc;
      const Eigen::MatrixXd& E = best.E_L[si];
      direct.E.push_back(E);
      direct.lmin.push_back(best.lambda_min[si]);
      direct.lmax.push_back(best.lambda_max[si]);
      direct.beta.push_back((E * F).norm() * wbar);  // Frobenius >= spectral norm: still a bound
      direct.gamma.push_back((1 - direct.theta) / (s.eps * best.lambda_max[si]));
      direct.v0.push_back(e0[si].dot(E * e0[si]));
    }
  }
  double L0 = 0;
  for (std::size_t i = 0; i < direct.v0.size(); ++i) L0 += 0.5 * k * direct.v0[i];
  const double allowance = 1e-8;  // CVODE global error of this contracting loop: a small multiple of atol
  double peak_torque = 0, tail = 0, worst_ratio = 0;
  const std::string csv = s.out + "/design_report_" + s.model + ".csv";
  std::ofstream f(csv);
  f << "t,error_norm,direct_bound,direct_ultimate,young_bound,young_ultimate\n";
  for (std::size_t j = 0; j < tr.t.size(); ++j) {
    const auto e = scaled(tr.x[j]);
    double nrm2 = 0;
    for (const auto& ei : e) nrm2 += ei.squaredNorm();
    const double nrm = std::sqrt(nrm2), t = tr.t[j];
    peak_torque = std::max(peak_torque, tr.u[j].cwiseAbs().maxCoeff());
    if (t >= 0.5 * s.tf) tail = std::max(tail, nrm);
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
  if (paper.condition_holds && paper.S > 0 && tail > paper.ultimate_bound) ok = false;

  if (!s.no_plot && ok)
    ok &= example::render(std::filesystem::path(CTRLKIT_SOURCE_DIR) / "examples/analysis/design_report.gp",
                          {{"datafile", csv}, {"plottitle", s.model + ", eps = " + std::to_string(s.eps)}},
                          s.out + "/design_report_" + s.model + ".png", log);

  if (s.json) {
    auto o = example::Json::object();
    std::vector<double> r, el;
    for (int i = 0; i < p; ++i) r.push_back(rd.degrees(i));
    o.set("program", "design_report").set("model", s.model).set("eps", s.eps).set("k", k).set("tf", s.tf);
    o.set("alpha", s.alpha).set("reference", s.reference).set("disturbance_amplitude", s.amplitude);
    o.set("disturbance_omega", s.omega).set("relative_degrees", r).set("involutive", inv.involutive);
    o.set("involutivity_residual", inv.residual).set("decoupling_condition_max", cond_max);
    o.set("decoupling_condition_min", cond_min)
        .set("box_halfwidth", s.box)
        .set("box_samples", int(samples.size()));
    o.set("disturbance_gains_state_dependent", phi.state_dependent);
    std::vector<example::Json> phis;
    for (const auto& F : phi.Phi) phis.push_back(flat(F));
    o.set("disturbance_gains", example::Json::array(phis)).set("E_L", flat(paper.E_L[0]));
    auto cert = [](const analysis::ConvergenceCertificate& c, double young) {
      auto j = example::Json::object();
      j.set("young_weight", young).set("lambda_max_star", c.lambda_max_star);
      j.set("lambda_min_star", c.lambda_min_star).set("P", c.P).set("alpha_s", c.alpha_s).set("S", c.S);
      j.set("S1", c.S1).set("S2", c.S2).set("Q_min", c.Q_min).set("Q_max", c.Q_max);
      j.set("S_times_S2", c.S_times_S2).set("rate", c.rate).set("output_rate", c.output_rate);
      j.set("radius", std::isfinite(c.radius) ? example::Json(c.radius) : example::Json("inf"));
      j.set("ultimate_bound",
            std::isfinite(c.ultimate_bound) ? example::Json(c.ultimate_bound) : example::Json("inf"));
      j.set("P_positive", c.P_positive).set("condition_holds", c.condition_holds);
      return j;
    };
    o.set("certificate_paper", cert(paper, 1.0 / 46.0));
    o.set("certificate_best_young", cert(best, design.young_weight));
    o.set("direct_output_rate", direct.rate()).set("direct_ultimate_bound", direct.ultimate());
    o.set("observed_ultimate", tail).set("peak_torque", peak_torque).set("ok", ok);
    std::cout << o.str() << "\n";
  } else {
    std::printf("design_report: model %s, eps = %g, k = 200 sqrt(eps) = %g, alpha = (", s.model.c_str(),
                s.eps, k);
    for (std::size_t i = 0; i < s.alpha.size(); ++i) std::printf("%s%g", i ? ", " : "", s.alpha[i]);
    std::printf("), y_d = %g, w = %g sin(%g t)\n", s.reference, s.amplitude, s.omega);
    std::printf("relative degrees:");
    for (int i = 0; i < p; ++i) std::printf(" %d", rd.degrees(i));
    std::printf("\nspan{g} involutive at x0: %s (residual %.2e)\n", inv.involutive ? "yes" : "no",
                inv.residual);
    std::printf("cond(decoupling matrix) over x0 +- %g (%zu samples): %.4g .. %.4g\n", s.box, samples.size(),
                cond_min, cond_max);
    std::printf("disturbance gains Phi^i (%s):",
                phi.state_dependent ? "state-dependent: max over the box" : "constant");
    for (const auto& F : phi.Phi) std::printf(" %s", matrix_text(F).c_str());
    std::printf("\nE_L^1 = %s\n\n", matrix_text(paper.E_L[0]).c_str());
    std::cout << "The paper's certificate (Young weight 1/46):\n" << paper;
    std::printf("  -> %s\n\n", paper.condition_holds ? "PASS" : "FAIL (condition S*S2 > 1 / P > 0 not met)");
    std::printf("Same argument, Young weight %.4g (minimises the radius):\n", design.young_weight);
    std::cout << best;
    std::printf("  -> %s\n\n", best.condition_holds
                                   ? "PASS"
                                   : (best.S > 0 ? "S*S2 <= 1, but S > 0: rate and bound (A121) valid"
                                                 : "FAIL: nothing certified"));
    std::printf(
        "Direct Lyapunov bound (no Young split, theta = 1/2): output rate %.4g 1/s, ultimate bound %.4g\n",
        direct.rate(), direct.ultimate());
    std::printf("simulation: ||e_bar|| over the second half <= %.4g; max ||e_bar|| / direct bound = %.4f\n",
                tail, worst_ratio);
    std::printf("peak torque: %.4g\nwrote %s\n", peak_torque, csv.c_str());
    std::cout << (ok ? "check passed: the simulation respects every certified bound\n" : "CHECK FAILED\n");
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
  cli.text("--model", "NAME", "biped | atan | flexible", s.model);
  cli.number("--eps", "eps > 0 (default 0.1)", s.eps);
  cli.text("--alpha", "LIST", "gains alpha_1,...,alpha_r (default: biped/atan 1000,1000; flexible 1,4,6,4)",
           alpha_text);
  cli.number("--reference", "constant reference y_d of every output", s.reference);
  cli.number("--amplitude", "disturbance amplitude a of w = a sin(omega t) (default per model)", s.amplitude);
  cli.number("--omega", "disturbance frequency omega [rad/s] (default per model)", s.omega);
  cli.number("--theta0",
             "initial output value, other states at rest (default: biped 0.2, atan 0.05, flexible 0.2)",
             s.theta0);
  cli.number("--box",
             "half-width of the sampled operating box around x0 (default: biped 0.3, atan 1, flexible 5)",
             s.box);
  cli.number("--tf", "final time [s]", s.tf);
  cli.text("--out", "DIR", "folder for the CSV and PNG files", s.out);
  cli.flag("--json", "print every quantity as one JSON object", s.json);
  cli.flag("--no-plot", "do not render the PNG", s.no_plot);
  if (const auto code = cli.parse(argc, argv)) return *code;
  if (!(s.eps > 0) || !(s.tf > 0) || s.box <= 0) {
    std::cerr << "design_report: expected positive --eps, --tf and --box\n";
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
  std::filesystem::create_directories(s.out);
  try {
    if (s.model == "biped") {
      using Nominal = models::FirstOrder<models::Biped5, models::StateLayout::interleaved>;
      if (s.alpha.empty()) s.alpha = {1000, 1000};
      if (std::isnan(s.theta0)) s.theta0 = 0.2;
      if (std::isnan(s.box)) s.box = 0.3;
      if (s.amplitude < 0) s.amplitude = 1;
      if (s.omega < 0) s.omega = 1;
      Matrix<double, 10, 1> q = Matrix<double, 10, 1>::Zero();
      q(1) = 0.1;  // q_noise_1 (50)
      const Vector<double, 5> q0 = Vector<double, 5>::Constant(s.theta0), qd0 = Vector<double, 5>::Zero();
      return report<2>(s, Nominal{}, q, Nominal::state(q0, qd0));
    }
    if (s.model == "atan") {
      if (s.alpha.empty()) s.alpha = {1000, 1000};
      if (std::isnan(s.theta0)) s.theta0 = 0.05;  // |atan| < pi/2 limits the reachable x1' = -e/eps
      if (std::isnan(s.box)) s.box = 1;
      if (s.amplitude < 0) s.amplitude = 0.8;  // (178): d = 0.8 sin 2t
      if (s.omega < 0) s.omega = 2;
      return report<2>(s, models::AtanSystem{}, Matrix<double, 2, 1>(1, 0), Vector<double, 2>(s.theta0, 0));
    }
    if (s.model == "flexible") {
      if (s.alpha.empty()) s.alpha = {1, 4, 6, 4};  // (s + 1)^4: poles at -1/eps
      if (std::isnan(s.theta0)) s.theta0 = 0.2;
      if (std::isnan(s.box)) s.box = 5;  // link and motor velocities reach a few rad/s
      if (s.amplitude < 0) s.amplitude = 1;
      if (s.omega < 0) s.omega = 1;
      return report<4>(s, models::FlexibleJoint{}, Matrix<double, 4, 1>(0, 0.1, 0, 0),
                       Vector<double, 4>(s.theta0, 0, s.theta0, 0));
    }
  } catch (const ctrlkit::invalid_argument& e) {
    std::cerr << "design_report: " << e.what() << "\n";
    return 2;
  }
  std::cerr << "design_report: unknown --model '" << s.model << "' (biped | atan | flexible)\n";
  return 2;
}
