// SPDX-License-Identifier: BSD-3-Clause
// SINDy benchmarks (issue 6): STLSQ fit (differentiation + library + Gram + thresholding) at
// N = 1e4, 1e5, 1e6, streaming fit, weak SINDy, E-SINDy, predict, and peak memory at N = 1e6.
// The 1e4 / 1e5 fits use the reference trajectories (the same data PySINDy was timed on). The 1e6
// trajectory is not shipped: it is generated here by fixed-step RK4 (dt = 0.002, 4 substeps) from
// x0 = (-8, 8, 27); its prefixes give the linear-scaling series. Every fit is checked after timing
// (Lorenz's support, coefficients within 1 % of the truth: the finite-difference error is ~1.5e-3), so a
// broken fit is reported with SkipWithError instead of being timed as if it worked.
// GCC 12 at -O3 -march=native (AVX-512) reports a false -Wmaybe-uninitialized inside its own
// avx512fintrin.h while inlining Eigen kernels (not in ctrlkit code).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Core>

#include <benchmarks/fail_on_error_main.hpp>
#include <ctrlkit/identification/sindy.hpp>
#include <ctrlkit/models/lorenz.hpp>

namespace {

namespace sindy = ctrlkit::identification::sindy;
constexpr double dt = 0.002;

Eigen::MatrixXd read_states(const std::string& name) {
  std::ifstream in(std::string(CTRLKIT_TEST_DATA_DIR) + "/sindy/" + name);
  std::vector<double> v;
  std::string line;
  Eigen::Index rows = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string cell;
    for (int j = 0; j < 4 && std::getline(ss, cell, ','); ++j)
      if (j > 0) v.push_back(std::stod(cell));
    ++rows;
  }
  Eigen::MatrixXd x(rows, 3);
  for (Eigen::Index i = 0; i < rows; ++i)
    for (int j = 0; j < 3; ++j) x(i, j) = v[std::size_t(3 * i + j)];
  return x;
}

Eigen::MatrixXd rk4_lorenz(Eigen::Index n) {
  auto f = [](const Eigen::Vector3d& x) {
    return Eigen::Vector3d(10.0 * (x(1) - x(0)), x(0) * (28.0 - x(2)) - x(1), x(0) * x(1) - 8.0 / 3.0 * x(2));
  };
  Eigen::MatrixXd out(n, 3);
  Eigen::Vector3d x(-8.0, 8.0, 27.0);
  const double h = dt / 4;
  for (Eigen::Index k = 0; k < n; ++k) {
    out.row(k) = x.transpose();
    for (int s = 0; s < 4; ++s) {
      const Eigen::Vector3d k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
      x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
  }
  return out;
}

const Eigen::MatrixXd& reference(Eigen::Index n) {
  static const Eigen::MatrixXd a = read_states("lorenz_N10000.csv"), b = read_states("lorenz_N100000.csv");
  return n == 10000 ? a : b;
}
const Eigen::MatrixXd& generated() {
  static const Eigen::MatrixXd x = rk4_lorenz(1000000);
  return x;
}
const sindy::FeatureLibrary& library() {
  static const sindy::FeatureLibrary lib = sindy::polynomial_library(3, {.degree = 2});
  return lib;
}

// Lorenz's support and coefficients within `tol` (relative to the largest, 28) of the truth.
bool lorenz_ok(const Eigen::MatrixXd& xi, double tol = 1e-2) {
  static const Eigen::MatrixXd truth = ctrlkit::models::Lorenz{}.polynomial_coefficients();
  return xi.rows() == truth.rows() && xi.cols() == truth.cols() &&
         ((xi.array() != 0.0) == (truth.array() != 0.0)).all() &&
         (xi - truth).cwiseAbs().maxCoeff() <= tol * truth.cwiseAbs().maxCoeff();
}
void check(benchmark::State& state, const Eigen::MatrixXd& xi) {
  if (!lorenz_ok(xi)) state.SkipWithError("wrong Lorenz coefficients: the benchmark measures broken code");
}

// PySINDy's SINDy(STLSQ(0.1, 0.05), PolynomialLibrary(2), FiniteDifference()).fit(x, t=dt).
void BM_Sindy_FitReference(benchmark::State& state) {
  const Eigen::MatrixXd& x = reference(state.range(0));
  Eigen::MatrixXd xi;
  for (auto _ : state) {
    sindy::SindyFit f = sindy::fit(library(), x, 3, dt);
    benchmark::DoNotOptimize(f.model.coefficients().data());
    xi = f.model.coefficients();
  }
  check(state, xi);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_Sindy_FitReference)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

// The same fit on prefixes of the generated trajectory: cost linear in N.
void BM_Sindy_Fit(benchmark::State& state) {
  const Eigen::MatrixXd& all = generated();
  const auto x = all.topRows(state.range(0));
  Eigen::MatrixXd xi;
  for (auto _ : state) {
    sindy::SindyFit f = sindy::fit(library(), x, 3, dt);
    benchmark::DoNotOptimize(f.model.coefficients().data());
    xi = f.model.coefficients();
  }
  check(state, xi);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_Sindy_Fit)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond);

// Streaming: samples in chunks of 8192, finite differences carried across chunks, O(p^2) memory.
void BM_Sindy_FitStream(benchmark::State& state) {
  const Eigen::MatrixXd& all = generated();
  const Eigen::Index n = state.range(0), chunk = 8192;
  Eigen::MatrixXd xi;
  for (auto _ : state) {
    sindy::SindyStream s(library(), 3, dt);
    for (Eigen::Index r = 0; r < n; r += chunk) s.add_samples(all.middleRows(r, std::min(chunk, n - r)));
    sindy::SindyFit f = s.fit();
    benchmark::DoNotOptimize(f.model.coefficients().data());
    xi = f.model.coefficients();
  }
  check(state, xi);
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_Sindy_FitStream)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond);

// Peak resident memory of one batch fit at N = 1e6 beyond the resident data (VmHWM reset first).
long status_kib(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key, 0) == 0) return std::stol(line.substr(std::string(key).size()));
  return -1;
}
void BM_Sindy_FitMemory(benchmark::State& state) {
  const Eigen::MatrixXd& x = generated();
  double extra_mib = 0.0;
  for (auto _ : state) {
    { std::ofstream("/proc/self/clear_refs") << "5"; }  // reset VmHWM to the current RSS
    const long before = status_kib("VmRSS:");
    sindy::SindyFit f = sindy::fit(library(), x, 3, dt);
    benchmark::DoNotOptimize(f.model.coefficients().data());
    extra_mib = double(status_kib("VmHWM:") - before) / 1024.0;
    check(state, f.model.coefficients());
  }
  state.counters["peak_MiB_beyond_data"] = extra_mib;
  state.counters["data_MiB"] = double(x.size()) * 8.0 / (1024.0 * 1024.0);
}
BENCHMARK(BM_Sindy_FitMemory)->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_Sindy_Weak(benchmark::State& state) {
  const Eigen::MatrixXd& x = reference(100000);
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(x.rows(), 0.0, dt * double(x.rows() - 1));
  Eigen::MatrixXd xi;
  for (auto _ : state) {
    sindy::SindyFit f =
        sindy::fit_weak(library(), x, t, 3, sindy::Stlsq{}, {.subdomains = 500, .half_width = 100});
    benchmark::DoNotOptimize(f.model.coefficients().data());
    xi = f.model.coefficients();
  }
  check(state, xi);
}
BENCHMARK(BM_Sindy_Weak)->Unit(benchmark::kMillisecond);

void BM_Sindy_Ensemble(benchmark::State& state) {
  const Eigen::MatrixXd& x = reference(100000);
  Eigen::MatrixXd xi;
  for (auto _ : state) {
    const Eigen::MatrixXd dx = sindy::finite_difference(x, dt);
    sindy::EnsembleFit e = sindy::fit_ensemble(library(), x, dx, sindy::Stlsq{}, {.models = 20});
    benchmark::DoNotOptimize(e.model.coefficients().data());
    xi = e.model.coefficients();
  }
  check(state, xi);
}
BENCHMARK(BM_Sindy_Ensemble)->Unit(benchmark::kMillisecond);

// predict on the 1e4 reference trajectory (PySINDy's model.predict(x)).
void BM_Sindy_Predict(benchmark::State& state) {
  const Eigen::MatrixXd& x = reference(10000);
  const sindy::SindyFit f = sindy::fit(library(), x, 3, dt);
  check(state, f.model.coefficients());
  for (auto _ : state) {
    Eigen::MatrixXd y = f.model.predict(x);
    benchmark::DoNotOptimize(y.data());
  }
}
BENCHMARK(BM_Sindy_Predict)->Unit(benchmark::kMicrosecond);

// One right-hand-side evaluation (what an ODE solver calls).
void BM_Sindy_Rhs(benchmark::State& state) {
  const Eigen::MatrixXd& x = reference(10000);
  const sindy::SindyFit f = sindy::fit(library(), x, 3, dt);
  check(state, f.model.coefficients());
  const Eigen::VectorXd x0 = x.row(0).transpose();
  for (auto _ : state) {
    Eigen::VectorXd y = f.model.rhs<double>(x0);
    benchmark::DoNotOptimize(y.data());
  }
}
BENCHMARK(BM_Sindy_Rhs)->Unit(benchmark::kNanosecond);

}  // namespace

int main(int argc, char** argv) { return ctrlkit::bench::run(argc, argv); }
