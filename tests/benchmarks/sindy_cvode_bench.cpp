// SPDX-License-Identifier: BSD-3-Clause
// Simulating the identified Lorenz model with CVODE for 10 time units (issue 6; PySINDy's
// `model.simulate` takes 4.85 s on this machine class). The model is identified once from the CVODE
// Lorenz trajectory (x0 = (-8, 8, 27), dt = 0.002, N = 10^4, STLSQ 0.1 / 0.05); the simulation
// outputs 5001 samples (dt = 0.002) from x0. Two tolerance settings: ctrlkit's defaults
// (rtol 1e-3, atol 1e-6) and PySINDy's (rtol = atol = 1e-12, its LSODA defaults), with BDF and Adams.
// GCC 12 at -O3 -march=native (AVX-512) reports a false -Wmaybe-uninitialized inside its own
// avx512fintrin.h while inlining Eigen kernels (not in ctrlkit code).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Core>

#include <benchmarks/fail_on_error_main.hpp>
#include <ctrlkit/identification/sindy.hpp>
#include <ctrlkit/models/lorenz.hpp>
#include <ctrlkit/simulation.hpp>

namespace {

namespace sindy = ctrlkit::identification::sindy;
namespace sim = ctrlkit::simulation;

const sindy::SindyModel& identified_lorenz() {
  static const sindy::SindyModel model = [] {
    const ctrlkit::models::Lorenz lorenz;
    const auto f = [&lorenz](double, const auto& x) {
      using S = typename std::remove_cvref_t<decltype(x)>::Scalar;
      return lorenz.drift<S>(x);
    };
    sim::Options o;
    o.rtol = o.atol = 1e-10;
    const std::vector<double> grid = sim::time_grid(0.0, 0.002 * 9999, 10000);
    const Eigen::MatrixXd x =
        sim::integrate(f, ctrlkit::Vector<double, 3>(-8.0, 8.0, 27.0), grid, o).states().transpose();
    return sindy::fit(sindy::polynomial_library(3, {.degree = 2}), x, 3, 0.002).model;
  }();
  return model;
}

void BM_SimulateSindy_Lorenz10(benchmark::State& state) {
  const sindy::SindyModel& model = identified_lorenz();
  const Eigen::MatrixXd truth = ctrlkit::models::Lorenz{}.polynomial_coefficients();
  if (!((model.coefficients().array() != 0.0) == (truth.array() != 0.0)).all())
    state.SkipWithError("identified model does not have Lorenz's support");
  sim::SindySimulationOptions o;
  o.integrator.method = state.range(0) == 0 ? sim::Method::bdf : sim::Method::adams;
  if (state.range(1) == 1) o.integrator.rtol = o.integrator.atol = 1e-12;
  const std::vector<double> grid = sim::time_grid(0.0, 10.0, 5001);
  Eigen::VectorXd x0(3);
  x0 << -8.0, 8.0, 27.0;
  long steps = 0;
  for (auto _ : state) {
    const sim::SindyTrajectory r = sim::simulate_sindy(model, x0, grid, o);
    if (!r.ok()) state.SkipWithError(r.message.c_str());
    steps = r.stats.steps;
    benchmark::DoNotOptimize(r.x.back());
  }
  state.counters["steps"] = double(steps);
}
BENCHMARK(BM_SimulateSindy_Lorenz10)
    ->ArgNames({"adams", "pysindy_tol"})
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) { return ctrlkit::bench::run(argc, argv); }
