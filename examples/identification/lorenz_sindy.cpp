// SPDX-License-Identifier: BSD-3-Clause
// lorenz_sindy: identify the Lorenz system from a sampled trajectory with SINDy.
//
// Problem: given samples x(t_k) of x' = sigma (y - x), y' = x (rho - z) - y, z' = x y - beta z
// (sigma 10, rho 28, beta 8/3), recover the right-hand side as a sparse combination of the
// monomials of degree <= 2 (PySINDy's default pipeline: PolynomialLibrary(2), FiniteDifference(),
// STLSQ(threshold 0.1, alpha 0.05)).
//
// Usage: lorenz_sindy [--data FILE.csv] [--states N] [--noise SIGMA] [--seed S] [--threshold T]
//                     [--alpha A] [--degree D] [--window W] [--polyorder P] [--out PREFIX] [--no-plot]
//                     [--json] [--help]   (options parsed by example::Cli; a bad one exits with 2)
// By default it simulates Lorenz with CVODE from x0 = (-8, 8, 27), dt = 0.002, N = 10^4 (BDF,
// rtol = atol = 1e-10); --data FILE.csv reads a trajectory instead (columns t, x0, x1, x2, ...).
// The identified model is then simulated by CVODE (simulation::simulate_sindy) over the first 2 time
// units from the same x0; the maximum trajectory error is reported, PREFIX_trajectory.csv is written
// (t, true x y z, identified x y z) and rendered with lorenz_sindy.gp to PREFIX_trajectory.png when
// gnuplot is available (--no-plot skips it). --noise adds Gaussian noise of SIGMA times each state's
// standard deviation (seeded) and then follows PySINDy's SmoothedFiniteDifference pipeline
// (sindy::fit_smoothed: Savitzky-Golay window W = 11, degree P = 3; derivatives and regressors from the
// smoothed states). Expected output on the default data:
//   x' = -9.999 x + 9.999 y
//   y' = 27.992 x - 0.999 y - 1.000 x z
//   z' = -2.666 z + 1.000 x y
// and a maximum relative coefficient error of ~1e-3 (finite differences at dt = 0.002).
// With --noise 0.01 the support is still Lorenz's (errors of a few %). Returns non-zero if the
// identified support is wrong on the Lorenz data (simulated or the reference files), with or without noise.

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
  bool no_plot = false;
  int states = 3;
  double noise = 0.0;
  unsigned long long seed = 1;
  double threshold = 0.1, alpha = 0.05;
  int degree = 2;
  int window = 11, polyorder = 3;  // Savitzky-Golay, with --noise (PySINDy's defaults)
  bool json = false;
};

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
  double states = o.states, degree = o.degree, seed = double(o.seed), window = o.window,
         polyorder = o.polyorder;
  example::Cli cli(
      "lorenz_sindy",
      "Identify the Lorenz system (or a trajectory from --data) with SINDy: polynomial library,\n"
      "finite differences (Savitzky-Golay smoothed with --noise), STLSQ.");
  cli.text("--data", "FILE.csv", "trajectory: first column t, then the states (none: Lorenz by CVODE)",
           o.data);
  cli.number("--states", "number of state columns after t", states);
  cli.number("--noise", "add Gaussian noise, X times each state's standard deviation; smoothed differences",
             o.noise);
  cli.number("--seed", "noise seed", seed);
  cli.number("--threshold", "STLSQ threshold (see docs/sindy.md, \"Noisy data\")", o.threshold);
  cli.number("--alpha", "STLSQ ridge weight", o.alpha);
  cli.number("--degree", "polynomial library degree", degree);
  cli.number("--window", "Savitzky-Golay window (odd number of samples), with --noise", window);
  cli.number("--polyorder", "Savitzky-Golay polynomial degree, with --noise", polyorder);
  cli.text("--out", "PREFIX", "output prefix of the CSV and PNG", o.out);
  cli.flag("--no-plot", "do not run gnuplot", o.no_plot);
  cli.flag("--json", "print coefficients, errors and timings as one JSON object", o.json);
  if (const auto code = cli.parse(argc, argv)) return *code;
  const auto positive_int = [](double v) { return v >= 1 && v <= 64 && v == std::floor(v); };
  if (!positive_int(states) || !positive_int(degree)) {
    std::cerr << "lorenz_sindy: --states and --degree must be positive integers, got " << states << " and "
              << degree << "\n";
    return 2;
  }
  if (o.noise < 0 || o.alpha < 0 || seed < 0 || seed != std::floor(seed)) {
    std::cerr << "lorenz_sindy: --noise and --alpha must be >= 0 and --seed a non-negative integer\n";
    return 2;
  }
  if (window < 1 || window > 1e6 || window != std::floor(window) || int(window) % 2 == 0 || polyorder < 0 ||
      polyorder >= window || polyorder != std::floor(polyorder)) {
    std::cerr << "lorenz_sindy: --window must be an odd positive integer and --polyorder an integer in [0, "
                 "window), got "
              << window << " and " << polyorder << "\n";
    return 2;
  }
  o.window = int(window);
  o.polyorder = int(polyorder);
  o.states = int(states);
  o.degree = int(degree);
  o.seed = static_cast<unsigned long long>(seed);
  o.user_data = !o.data.empty() && o.data.find("tests/data/sindy/lorenz_N") == std::string::npos;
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
        // Relative to the state's standard deviation, not its RMS: z's mean of ~23.5 is not signal
        // (1 % of z's RMS would be 3 % of its variation).
        const double sd = std::sqrt((x.col(j).array() - x.col(j).mean()).square().sum() / double(x.rows()));
        for (Eigen::Index i = 0; i < x.rows(); ++i) x(i, j) += o.noise * sd * normal(gen);
      }
    }
    const double dt = t(1) - t(0);
    const bool uniform =
        ((t.tail(t.size() - 1) - t.head(t.size() - 1)).array() - dt).abs().maxCoeff() < 1e-9 * dt;
    std::vector<std::string> names;
    for (int i = 0; i < o.states; ++i)
      names.push_back(o.states == 3 ? std::string(1, "xyz"[i]) : std::string("x") += std::to_string(i));
    const sindy::FeatureLibrary lib = sindy::polynomial_library(o.states, {.degree = o.degree}, names);
    const sindy::Stlsq stlsq{.threshold = o.threshold, .alpha = o.alpha};
    // Noisy data: PySINDy's SmoothedFiniteDifference pipeline, as sindy::fit_smoothed (the method of the
    // library test NoisyLorenz.SmoothedDifferencesFindTheSupportAtOnePercentNoise): Savitzky-Golay
    // smoothing, differences of the smoothed states, and the smoothed states as regressors. Spelled out
    // here to time the stages. Uniform time: PySINDy's formulas with dt; otherwise Lagrange stencils.
    t0 = std::chrono::steady_clock::now();
    const Eigen::MatrixXd xs = o.noise > 0.0 ? sindy::savitzky_golay_smooth(x, o.window, o.polyorder) : x;
    const Eigen::MatrixXd dx = uniform ? sindy::finite_difference(xs, dt) : sindy::finite_difference(xs, t);
    const double diff_ms = ms_since(t0);
    t0 = std::chrono::steady_clock::now();
    const sindy::SindyFit fit = sindy::fit(lib, xs, dx, stlsq);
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
    if (!o.no_plot && have_reference && !o.json &&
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
