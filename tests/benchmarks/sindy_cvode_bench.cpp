// SPDX-License-Identifier: BSD-3-Clause
// Simulating the identified Lorenz model with CVODE for 10 time units (issue 6; PySINDy's
// `model.simulate` takes 4.85 s on this machine class). The model is identified once from the CVODE
// Lorenz trajectory (x0 = (-8, 8, 27), dt = 0.002, N = 10^4, STLSQ 0.1 / 0.05); the simulation
// outputs 5001 samples (dt = 0.002) from x0. Two tolerance settings: ctrlkit's defaults
// (rtol 1e-3, atol 1e-6) and PySINDy's (rtol = atol = 1e-12, its LSODA defaults), with BDF and Adams,
// and Adams limited to order 8 at 1e-12.
// GCC 12 at -O3 -march=native (AVX-512) reports a false -Wmaybe-uninitialized inside its own
// avx512fintrin.h while inlining Eigen kernels (not in ctrlkit code).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <cmath>
#include <cstddef>
#include <type_traits>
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

// x(10) of the identified model by output-by-output integration (one CV_NORMAL `CvodeIntegrator::advance`
// per output time, fixed size) at rtol = atol = 1e-13: the reference of the 1e-12 runs, independent of
// the dense-output loop shared by `integrate` and `simulate_sindy`.
const Eigen::Vector3d& reference_final_state() {
  static const Eigen::Vector3d x = [] {
    const sindy::SindyModel& model = identified_lorenz();
    const auto f = [&model](double, const auto& x3) {
      using S = typename std::remove_cvref_t<decltype(x3)>::Scalar;
      return ctrlkit::Vector<S, 3>(model.rhs<S>(ctrlkit::Vector<S, ctrlkit::dynamic>(x3)));
    };
    sim::Options o;
    o.method = sim::Method::adams;
    o.rtol = o.atol = 1e-13;
    const std::vector<double> grid = sim::time_grid(0.0, 10.0, 5001);
    sim::CvodeIntegrator<3, decltype(f)> cv(f, grid[0], ctrlkit::Vector<double, 3>(-8.0, 8.0, 27.0), o);
    for (std::size_t k = 1; k < grid.size(); ++k)
      if (cv.advance(grid[k], grid.back()) < 0)
        return Eigen::Vector3d(Eigen::Vector3d::Constant(NAN));  // fails the check
    return Eigen::Vector3d(cv.state());
  }();
  return x;
}

// Arguments: method (0 BDF, 1 Adams), tolerances (0 defaults, 1 PySINDy's 1e-12), max_order (0 CVODE's).
void BM_SimulateSindy_Lorenz10(benchmark::State& state) {
  const sindy::SindyModel& model = identified_lorenz();
  const Eigen::MatrixXd truth = ctrlkit::models::Lorenz{}.polynomial_coefficients();
  if (!((model.coefficients().array() != 0.0) == (truth.array() != 0.0)).all())
    state.SkipWithError("identified model does not have Lorenz's support");
  sim::SindySimulationOptions o;
  o.integrator.method = state.range(0) == 0 ? sim::Method::bdf : sim::Method::adams;
  const bool pysindy_tol = state.range(1) == 1;
  if (pysindy_tol) o.integrator.rtol = o.integrator.atol = 1e-12;
  o.integrator.max_order = int(state.range(2));
  const std::vector<double> grid = sim::time_grid(0.0, 10.0, 5001);
  Eigen::VectorXd x0(3);
  x0 << -8.0, 8.0, 27.0;
  sim::SindyTrajectory r;
  for (auto _ : state) {
    r = sim::simulate_sindy(model, x0, grid, o);
    benchmark::DoNotOptimize(r.x.back());
  }
  // Every output time, on the attractor (|x_i| < 60); at 1e-12, x(10) within 1e-4 of the 1e-13
  // reference (the chaotic flow amplifies the local errors by ~1e4 over 10 time units: ~3e-6 seen).
  // At rtol 1e-3 the trajectory has decorrelated from the reference by t = 10, so only the first.
  bool ok = r.ok() && r.x.size() == grid.size() && r.t == grid;
  for (const Eigen::VectorXd& x : r.x) ok = ok && x.allFinite() && x.cwiseAbs().maxCoeff() < 60.0;
  const double error = (r.x.back() - reference_final_state()).cwiseAbs().maxCoeff();
  if (!ok) state.SkipWithError(r.ok() ? "trajectory off the grid or off the attractor" : r.message.c_str());
  if (pysindy_tol && !(error < 1e-4)) state.SkipWithError("x(10) is not within 1e-4 of the reference");
  state.counters["steps"] = double(r.stats.steps);
  state.counters["rhs"] = double(r.stats.rhs_evals);
  state.counters["jac"] = double(r.stats.jacobian_evals);
  state.counters["err_x10"] = error;
}
BENCHMARK(BM_SimulateSindy_Lorenz10)
    ->ArgNames({"adams", "pysindy_tol", "max_order"})
    ->Args({0, 0, 0})
    ->Args({1, 0, 0})
    ->Args({0, 1, 0})
    ->Args({1, 1, 0})
    ->Args({1, 1, 8})  // the recommendation for tight tolerances (docs/sindy.md)
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) { return ctrlkit::bench::run(argc, argv); }
