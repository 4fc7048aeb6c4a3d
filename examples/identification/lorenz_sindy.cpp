// SPDX-License-Identifier: BSD-3-Clause
// lorenz_sindy: identify the Lorenz system from a sampled trajectory with SINDy.
//
// Problem: given samples x(t_k) of x' = sigma (y - x), y' = x (rho - z) - y, z' = x y - beta z
// (sigma 10, rho 28, beta 8/3), recover the right-hand side as a sparse combination of the
// monomials of degree <= 2 (PySINDy's default pipeline: PolynomialLibrary(2), FiniteDifference(),
// STLSQ(threshold 0.1, alpha 0.05)).
//
// Usage: lorenz_sindy [--data FILE.csv] [--states N] [--noise SIGMA] [--seed S] [--threshold T]
//                     [--alpha A] [--degree D] [--out PREFIX] [--no-plot] [--json] [--help]
// By default it simulates Lorenz with CVODE from x0 = (-8, 8, 27), dt = 0.002, N = 10^4 (BDF,
// rtol = atol = 1e-10); --data FILE.csv reads a trajectory instead (columns t, x0, x1, x2, ...).
// The identified model is then simulated by CVODE (simulation::simulate_sindy) over the first 2 time
// units from the same x0; the maximum trajectory error is reported, PREFIX_trajectory.csv is written
// (t, true x y z, identified x y z) and rendered with lorenz_sindy.gp to PREFIX_trajectory.png when
// gnuplot is available (--no-plot skips it). --noise adds Gaussian noise of SIGMA times each state's RMS
// (seeded) and then differentiates with Savitzky-Golay smoothing. Expected output on the default data:
//   x' = -9.999 x + 9.999 y
//   y' = 27.992 x - 0.999 y - 1.000 x z
//   z' = -2.666 z + 1.000 x y
// and a maximum relative coefficient error of ~1e-3 (finite differences at dt = 0.002).
// Returns non-zero if the identified support is wrong on the Lorenz reference data.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <ctrlkit/identification.hpp>
#include <ctrlkit/models/lorenz.hpp>
#include <ctrlkit/simulation.hpp>

#include "../common/example_support.hpp"

namespace sindy = ctrlkit::identification::sindy;

namespace {

struct Options {
  std::string data;  // empty: simulate Lorenz with CVODE
  bool user_data = false;
  std::string out = "lorenz_sindy";
  bool plot = true;
  int states = 3;
  double noise = 0.0;
  unsigned long long seed = 1;
  double threshold = 0.1, alpha = 0.05;
  int degree = 2;
  bool json = false;
};

void usage(std::ostream& os) {
  os << "usage: lorenz_sindy [--data FILE.csv] [--states N] [--noise SIGMA] [--seed S] [--threshold T]\n"
        "                    [--alpha A] [--degree D] [--out PREFIX] [--no-plot] [--json] [--help]\n"
        "  --data FILE.csv  trajectory: first column t, then the states (default: Lorenz by CVODE)\n"
        "  --states N       number of state columns after t (default 3)\n"
        "  --noise SIGMA    add Gaussian noise, SIGMA x each state's RMS; uses smoothed differences\n"
        "  --seed S         noise seed (default 1)\n"
        "  --threshold T    STLSQ threshold (default 0.1)\n"
        "  --alpha A        STLSQ ridge weight (default 0.05)\n"
        "  --degree D       polynomial library degree (default 2)\n"
        "  --out PREFIX     output prefix of the CSV and PNG (default lorenz_sindy)\n"
        "  --no-plot        do not run gnuplot\n"
        "  --json           print coefficients, errors and timings as one JSON object\n";
}

// Parses argv; returns false (after a message) on a bad option.
bool parse(int argc, char** argv, Options& o, bool& help) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* what) -> const char* {
      if (i + 1 >= argc) {
        std::cerr << "lorenz_sindy: " << a << " needs " << what << "\n";
        return nullptr;
      }
      return argv[++i];
    };
    auto number = [&](const char* s, double& out) {
      char* end = nullptr;
      out = std::strtod(s, &end);
      if (end == s || *end != '\0' || !std::isfinite(out)) {
        std::cerr << "lorenz_sindy: " << a << ": not a number: '" << s << "'\n";
        return false;
      }
      return true;
    };
    double v = 0.0;
    const char* s = nullptr;
    if (a == "--help" || a == "-h") {
      help = true;
    } else if (a == "--json") {
      o.json = true;
    } else if (a == "--no-plot") {
      o.plot = false;
    } else if (a == "--out") {
      if (!(s = value("a prefix"))) return false;
      o.out = s;
    } else if (a == "--data") {
      if (!(s = value("a file name"))) return false;
      o.data = s;
      o.user_data = o.data.find("tests/data/sindy/lorenz_N") == std::string::npos;
    } else if (a == "--states" || a == "--degree") {
      if (!(s = value("an integer")) || !number(s, v)) return false;
      if (v < 1 || v != std::floor(v)) {
        std::cerr << "lorenz_sindy: " << a << " must be a positive integer, got " << s << "\n";
        return false;
      }
      (a == "--states" ? o.states : o.degree) = int(v);
    } else if (a == "--noise" || a == "--threshold" || a == "--alpha" || a == "--seed") {
      if (!(s = value("a number")) || !number(s, v)) return false;
      if (v < 0) {
        std::cerr << "lorenz_sindy: " << a << " must be >= 0, got " << s << "\n";
        return false;
      }
      if (a == "--noise")
        o.noise = v;
      else if (a == "--threshold")
        o.threshold = v;
      else if (a == "--alpha")
        o.alpha = v;
      else
        o.seed = static_cast<unsigned long long>(v);
    } else {
      std::cerr << "lorenz_sindy: unknown option '" << a << "' (try --help)\n";
      return false;
    }
  }
  return true;
}

// Reads a numeric CSV ('#' lines are comments); empty on failure.
Eigen::MatrixXd read_csv(const std::string& path, std::string& error) {
  std::ifstream in(path);
  if (!in) {
    error = "cannot open '" + path + "'";
    return {};
  }
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || std::isalpha(static_cast<unsigned char>(line[0]))) continue;
    std::vector<double> r;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) r.push_back(std::strtod(cell.c_str(), nullptr));
    if (!rows.empty() && r.size() != rows[0].size()) {
      error = "'" + path + "': rows of different lengths";
      return {};
    }
    rows.push_back(std::move(r));
  }
  Eigen::MatrixXd m(Eigen::Index(rows.size()), rows.empty() ? 0 : Eigen::Index(rows[0].size()));
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) m(i, j) = rows[std::size_t(i)][std::size_t(j)];
  if (m.rows() == 0) error = "'" + path + "': no data";
  return m;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  bool help = false;
  if (!parse(argc, argv, o, help)) return 2;
  if (help) {
    usage(std::cout);
    return 0;
  }
  try {
    auto t0 = std::chrono::steady_clock::now();
    std::string error;
    const ctrlkit::models::Lorenz lorenz_model;
    const auto lorenz_rhs = [&lorenz_model](double, const auto& xs) {
      using S = typename std::remove_cvref_t<decltype(xs)>::Scalar;
      return lorenz_model.drift<S>(xs);
    };
    ctrlkit::simulation::Options cvode;
    cvode.rtol = 1e-10;
    cvode.atol = 1e-10;
    const ctrlkit::Vector<double, 3> lorenz_x0(-8.0, 8.0, 27.0);
    Eigen::MatrixXd d;
    if (o.data.empty()) {
      o.data = "Lorenz by CVODE";
      const std::vector<double> grid = ctrlkit::simulation::time_grid(0.0, 0.002 * 9999, 10000);
      const auto tr = ctrlkit::simulation::integrate(lorenz_rhs, lorenz_x0, grid, cvode);
      if (!tr.ok()) {
        std::cerr << "lorenz_sindy: " << tr.message << "\n";
        return 1;
      }
      d.resize(Eigen::Index(grid.size()), 4);
      d.col(0) = Eigen::Map<const Eigen::VectorXd>(grid.data(), Eigen::Index(grid.size()));
      d.rightCols(3) = tr.states().transpose();
    } else {
      d = read_csv(o.data, error);
    }
    if (!error.empty()) {
      std::cerr << "lorenz_sindy: " << error << "\n";
      return 2;
    }
    if (d.cols() < o.states + 1) {
      std::cerr << "lorenz_sindy: '" << o.data << "' has " << d.cols() << " columns; need t and " << o.states
                << " states\n";
      return 2;
    }
    const double read_ms = ms_since(t0);
    Eigen::MatrixXd x = d.middleCols(1, o.states);
    const Eigen::VectorXd t = d.col(0);
    if (o.noise > 0.0) {
      std::mt19937_64 gen(o.seed);
      std::normal_distribution<double> normal(0.0, 1.0);
      for (Eigen::Index j = 0; j < x.cols(); ++j) {
        const double rms = std::sqrt(x.col(j).squaredNorm() / double(x.rows()));
        for (Eigen::Index i = 0; i < x.rows(); ++i) x(i, j) += o.noise * rms * normal(gen);
      }
    }
    // Uniform time: PySINDy's formulas with dt; otherwise non-uniform stencils.
    const double dt = t(1) - t(0);
    const bool uniform =
        ((t.tail(t.size() - 1) - t.head(t.size() - 1)).array() - dt).abs().maxCoeff() < 1e-9 * dt;
    t0 = std::chrono::steady_clock::now();
    const Eigen::MatrixXd dx =
        o.noise > 0.0 ? (uniform ? sindy::smoothed_finite_difference(x, dt)
                                 : sindy::finite_difference(sindy::savitzky_golay_smooth(x), t))
                      : (uniform ? sindy::finite_difference(x, dt) : sindy::finite_difference(x, t));
    const double diff_ms = ms_since(t0);
    std::vector<std::string> names;
    for (int i = 0; i < o.states; ++i)
      names.push_back(o.states == 3 ? std::string(1, "xyz"[i]) : std::string("x") += std::to_string(i));
    const sindy::FeatureLibrary lib = sindy::polynomial_library(o.states, {.degree = o.degree}, names);
    t0 = std::chrono::steady_clock::now();
    const sindy::SindyFit fit =
        sindy::fit(lib, x, dx, sindy::Stlsq{.threshold = o.threshold, .alpha = o.alpha});
    const double fit_ms = ms_since(t0);
    const Eigen::MatrixXd& xi = fit.model.coefficients();

    // Errors against the true Lorenz coefficients, when the data is (or may be) Lorenz.
    const bool lorenz = o.states == 3 && o.degree == 2;
    Eigen::MatrixXd truth = ctrlkit::models::Lorenz{}.polynomial_coefficients();
    double max_rel = 0.0;
    bool support_ok = true;
    if (lorenz) {
      support_ok = ((xi.array() != 0.0) == (truth.array() != 0.0)).all();
      for (Eigen::Index i = 0; i < xi.size(); ++i)
        if (truth(i) != 0.0) max_rel = std::max(max_rel, std::abs(xi(i) - truth(i)) / std::abs(truth(i)));
    }
    const std::vector<std::string> eq = fit.model.equations();

    // Simulate the identified model from the data's first sample over (at most) 2 time units, next to
    // the true Lorenz trajectory (or the data itself for a user's file), and write both as CSV.
    t0 = std::chrono::steady_clock::now();
    const double horizon = std::min(2.0, t(t.size() - 1) - t(0));
    const Eigen::Index samples = std::min<Eigen::Index>(t.size(), 1001);
    const std::vector<double> sim_grid = ctrlkit::simulation::time_grid(t(0), t(0) + horizon, int(samples));
    const auto sim =
        ctrlkit::simulation::simulate_sindy(fit.model, x.row(0).transpose(), sim_grid, {.integrator = cvode});
    const double sim_ms = ms_since(t0);
    Eigen::MatrixXd reference;
    if (lorenz && !o.user_data) {
      const auto tr = ctrlkit::simulation::integrate(
          lorenz_rhs, ctrlkit::Vector<double, 3>(x.row(0).transpose()), sim_grid, cvode);
      reference = tr.states().transpose();
    }
    double traj_err = 0.0;
    {
      std::ofstream csv(o.out + "_trajectory.csv");
      csv << "t";
      for (const std::string& nm : names) csv << ",true_" << nm;
      for (const std::string& nm : names) csv << ",sindy_" << nm;
      csv << "\n";
      csv.precision(10);
      for (std::size_t k = 0; k < sim.x.size(); ++k) {
        const Eigen::VectorXd ref = reference.rows() > Eigen::Index(k)
                                        ? Eigen::VectorXd(reference.row(Eigen::Index(k)).transpose())
                                        : Eigen::VectorXd::Constant(o.states, NAN);
        traj_err = std::max(traj_err, (sim.x[k] - ref).cwiseAbs().maxCoeff());
        csv << sim.t[k];
        for (Eigen::Index i = 0; i < ref.size(); ++i) csv << "," << ref(i);
        for (Eigen::Index i = 0; i < sim.x[k].size(); ++i) csv << "," << sim.x[k](i);
        csv << "\n";
      }
    }
    const bool have_reference = reference.rows() > 0;
    if (o.json) {
      std::printf("{\"data\": \"%s\", \"samples\": %ld, \"noise\": %g, \"threshold\": %g, \"alpha\": %g,\n",
                  o.data.c_str(), long(x.rows()), o.noise, o.threshold, o.alpha);
      std::printf(" \"status\": \"%s\", \"iterations\": %d,\n",
                  std::string(ctrlkit::to_string(fit.optimizer.status)).c_str(), fit.optimizer.iterations);
      std::printf(" \"feature_names\": [");
      for (int j = 0; j < lib.size(); ++j) std::printf("%s\"%s\"", j ? ", " : "", lib.name(j).c_str());
      std::printf("],\n \"coefficients\": [");
      for (int r = 0; r < xi.cols(); ++r) {
        std::printf("%s[", r ? ", " : "");
        for (int j = 0; j < xi.rows(); ++j) std::printf("%s%.17g", j ? ", " : "", xi(j, r));
        std::printf("]");
      }
      std::printf("],\n \"equations\": [");
      for (std::size_t r = 0; r < eq.size(); ++r) std::printf("%s\"%s\"", r ? ", " : "", eq[r].c_str());
      std::printf("],\n");
      if (lorenz)
        std::printf(" \"support_correct\": %s, \"max_relative_error\": %.6g,\n",
                    support_ok ? "true" : "false", max_rel);
      std::printf(" \"simulation\": {\"status\": \"%s\", \"t_reached\": %.6g, \"horizon\": %.6g",
                  std::string(ctrlkit::to_string(sim.status)).c_str(), sim.t_reached, horizon);
      if (have_reference) std::printf(", \"max_trajectory_error\": %.6g", traj_err);
      std::printf("},\n");
      std::printf(
          " \"timings_ms\": {\"data\": %.3f, \"differentiate\": %.3f, \"fit\": %.3f, \"simulate\": %.3f}}\n",
          read_ms, diff_ms, fit_ms, sim_ms);
    } else {
      std::printf("SINDy on %ld samples of '%s'%s\n", long(x.rows()), o.data.c_str(),
                  o.noise > 0.0 ? " (with noise, smoothed differences)" : "");
      for (const std::string& e : eq) std::printf("  %s\n", e.c_str());
      if (lorenz) {
        std::printf("coefficient errors vs the true Lorenz system (relative):\n");
        for (int r = 0; r < 3; ++r)
          for (int j = 0; j < lib.size(); ++j)
            if (truth(j, r) != 0.0 || xi(j, r) != 0.0)
              std::printf(
                  "  %s' %-5s true %9.4f  found %9.4f  error %.2e\n", names[std::size_t(r)].c_str(),
                  lib.name(j).c_str(), truth(j, r), xi(j, r),
                  truth(j, r) != 0.0 ? std::abs(xi(j, r) - truth(j, r)) / std::abs(truth(j, r)) : INFINITY);
        std::printf("max relative error %.3e; support %s\n", max_rel, support_ok ? "correct" : "WRONG");
      }
      std::printf("identified model simulated by CVODE over %.3g time units: %s", horizon,
                  sim.ok() ? "ok" : sim.message.c_str());
      if (have_reference) std::printf("; max |x - x_true| = %.3e", traj_err);
      std::printf("\ntrajectories: %s_trajectory.csv\n", o.out.c_str());
      std::printf("timings: data %.2f ms, differentiate %.2f ms, fit %.3f ms, simulate %.2f ms; status %s\n",
                  read_ms, diff_ms, fit_ms, sim_ms,
                  std::string(ctrlkit::to_string(fit.optimizer.status)).c_str());
    }
    if (o.plot && have_reference && !o.json &&
        !example::render(
            std::filesystem::path(CTRLKIT_SOURCE_DIR) / "examples/identification/lorenz_sindy.gp",
            {{"prefix", o.out}}, o.out + "_trajectory.png", std::cout))
      return 1;
    if (!o.user_data && lorenz && !support_ok) {
      std::cerr << "lorenz_sindy: sanity check failed: wrong support on the reference data\n";
      return 1;
    }
    // Noiseless default data: the identified model must track the truth over 2 time units (coefficient
    // errors ~1e-3 grow like e^(0.9 t); 1.0 is ~2.5 % of the attractor's extent).
    if (!o.user_data && lorenz && o.noise == 0.0 && (!sim.ok() || traj_err > 1.0)) {
      std::cerr << "lorenz_sindy: sanity check failed: identified model simulation: "
                << (sim.ok() ? "trajectory error too large" : sim.message) << "\n";
      return 1;
    }
  } catch (const ctrlkit::invalid_argument& e) {
    std::cerr << "lorenz_sindy: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
