// SPDX-License-Identifier: BSD-3-Clause
// Deepc on the DeePC family of ../shared/reference/qp (tests/data/qp/deepc: the experiment u_d, y_d,
// T_ini = 4, N = 20, λ_g‖g‖₂² = 1, λ_y‖σ_y‖₂² = 1000, |u| ≤ 1): construction (Hankel blocks, PE check,
// row-space basis, Hessian factorisation), the cold solve with the Hessian factorised, and a 100-step
// warm-started closed loop. Every result is checked before timing: the cold solve against zref
// (‖g − g_ref‖∞ and ‖u − u_ref‖∞ ≤ 1e-8), every loop step against an independent solve of the full
// 185-variable QP (tests/optimization/qp_problems.hpp, QpSolver, cold). Same-run baseline: QpSolver on
// that full QP (setup + solve, as tests/benchmarks/qp_bench.cpp). The ℓ1 formulations (λ_g‖g‖₁, ‖σ_y‖₁)
// cold, against tests/data/deepc_l1. See docs/predictive-control.md ("DeePC").
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored \
    "-Wmaybe-uninitialized"  // Eigen 3.4 GEMM at -O3 -march=native (lyapunov_bench.cpp)
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Core>

#include <benchmarks/fail_on_error_main.hpp>
#include <ctrlkit/control/deepc.hpp>
#include <ctrlkit/optimization/qp_solver.hpp>
#include <optimization/qp_problems.hpp>

namespace {

namespace opt = ctrlkit::optimization;
namespace tq = ctrlkit::test_qp;
using ctrlkit::control::Deepc;
using ctrlkit::control::DeepcSettings;

constexpr double accuracy = 1e-8;
constexpr int loop_steps = 100;

struct Data {
  tq::DeepcData d;
  Eigen::MatrixXd ud, yd;
  DeepcSettings settings;
  // The closed loop: (u_ini, y_ini) per step and the independent reference plan per step.
  std::vector<Eigen::VectorXd> uini, yini, uref;
  bool ok = false;
};

std::filesystem::path dir() { return std::filesystem::path(CTRLKIT_TEST_DATA_DIR) / "qp" / "deepc"; }

// Independent solve of the full QP in (g, σ_y) for a given initial trajectory.
Eigen::VectorXd reference_plan(const tq::DeepcData& d, const Eigen::VectorXd& uini,
                               const Eigen::VectorXd& yini, const Eigen::VectorXd& r) {
  tq::DeepcData di = d;
  di.uini = uini;
  di.yini = yini;
  di.r = r;
  const tq::DenseQp qp = tq::deepc_qp(di);
  opt::QpSolver s;
  s.setup(qp.P, qp.q, qp.A, qp.l, qp.u);
  const opt::QpResult& res = s.solve();
  if (res.status != opt::QpStatus::solved) return {};
  return d.Uf * res.x.head(d.Up.cols());
}

const Data& data() {
  static const Data D = [] {
    Data x;
    x.d = tq::load_deepc(dir());
    if (x.d.empty()) return x;
    x.ud = tq::read_matrix(dir() / "ud.txt");
    x.yd = tq::read_matrix(dir() / "yd.txt");
    DeepcSettings& s = x.settings;
    s.t_ini = 4;
    s.horizon = 20;
    s.Q = x.d.Qy;
    s.R = x.d.Ru;
    s.u_min = x.d.umin.head(2);
    s.u_max = x.d.umax.head(2);
    s.lambda_g = x.d.lambda_g;
    s.slack = ctrlkit::control::DeepcSlack::l2_squared;
    s.lambda_y = x.d.lambda_y;
    // Closed loop on the data-driven predictor itself: apply u_0, measure y_0 of the plan plus noise of
    // the experiment's level (σ = 0.01); the reference switches sign at step 50 (the input box binds).
    Deepc deepc(x.ud, x.yd, s);
    Eigen::VectorXd uini = x.d.uini, yini = x.d.yini, r = x.d.r;
    std::mt19937_64 rng(11);
    std::normal_distribution<double> n01(0.0, 1.0);
    for (int k = 0; k < loop_steps; ++k) {
      if (k == 50) r = -r;
      x.uini.push_back(uini);
      x.yini.push_back(yini);
      x.uref.push_back(reference_plan(x.d, uini, yini, r));
      const ctrlkit::control::DeepcResult& res = deepc.step(uini, yini, r);
      if (res.status != opt::QpStatus::solved || x.uref.back().size() == 0) return x;
      const Eigen::VectorXd u0 = res.u, y0 = res.y_plan.head(2);
      uini.head(6) = uini.tail(6).eval();
      uini.tail(2) = u0;
      yini.head(6) = yini.tail(6).eval();
      Eigen::VectorXd noise(2);
      noise(0) = n01(rng);
      noise(1) = n01(rng);
      yini.tail(2) = y0 + 0.01 * noise;
    }
    x.ok = true;
    return x;
  }();
  return D;
}

bool load_or_skip(benchmark::State& state) {
  if (!data().ok) {
    state.SkipWithError("tests/data/qp/deepc missing or the loop reference failed");
    return false;
  }
  return true;
}

struct Samples {
  std::vector<double> us;
  Samples() { us.reserve(1 << 16); }
  template <class F>
  void time(F&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    const auto t1 = std::chrono::steady_clock::now();
    if (us.size() < us.capacity()) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  void report(benchmark::State& state) {
    if (us.empty()) return;
    std::sort(us.begin(), us.end());
    state.counters["min_us"] = us.front();
    state.counters["median_us"] = us[us.size() / 2];
    state.counters["max_us"] = us.back();
  }
};

// Construction: Hankel blocks, persistency-of-excitation check, row-space basis, QP set-up with the
// Hessian factorisation. Done once per experiment.
void BM_Deepc_Construct(benchmark::State& state) {
  if (!load_or_skip(state)) return;
  const Data& x = data();
  Samples t;
  for (auto _ : state) {
    t.time([&] {
      Deepc deepc(x.ud, x.yd, x.settings);
      benchmark::DoNotOptimize(&deepc);
    });
  }
  t.report(state);
}

// Times cold steps of `deepc` on the reference instance (reset: no warm start).
void time_cold_steps(benchmark::State& state, Deepc& deepc, const Data& x) {
  Samples t;
  for (auto _ : state) {
    t.time([&] {
      deepc.reset();
      benchmark::DoNotOptimize(deepc.step(x.d.uini, x.d.yini, x.d.r).u.data());
    });
  }
  t.report(state);
}

// Cold solve of the reference instance with the Hessian already factorised (reset: no warm start).
void BM_Deepc_ColdSolve(benchmark::State& state) {
  if (!load_or_skip(state)) return;
  const Data& x = data();
  Deepc deepc(x.ud, x.yd, x.settings);
  const ctrlkit::control::DeepcResult& r = deepc.step(x.d.uini, x.d.yini, x.d.r);
  const Eigen::Index ng = x.d.Up.cols();
  const double eg =
      r.status == opt::QpStatus::solved ? (r.g - x.d.zref.head(ng)).lpNorm<Eigen::Infinity>() : 1e300;
  const double eu = r.status == opt::QpStatus::solved
                        ? (r.u_plan - x.d.Uf * x.d.zref.head(ng)).lpNorm<Eigen::Infinity>()
                        : 1e300;
  if (!(eg <= accuracy && eu <= accuracy)) {
    state.SkipWithError("cold solve: ‖g − g_ref‖∞ or ‖u − u_ref‖∞ above 1e-8");
    return;
  }
  time_cold_steps(state, deepc, x);
  state.counters["iterations"] = deepc.result().iterations;
  state.counters["error_g"] = eg;
  state.counters["error_u"] = eu;
  state.counters["qp_variables"] = static_cast<double>(deepc.diagnostics().qp_variables);
}

// The 100-step closed loop, warm-started from the previous step; per step the minimum over the
// repetitions, then the median, minimum and maximum over the steps.
void BM_Deepc_WarmLoop(benchmark::State& state) {
  if (!load_or_skip(state)) return;
  const Data& x = data();
  Deepc deepc(x.ud, x.yd, x.settings);
  std::vector<double> best(loop_steps, 1e300);
  double worst = 0.0;
  long iterations = 0;
  bool first = true;
  for (auto _ : state) {
    deepc.reset();
    Eigen::VectorXd r = x.d.r;
    for (int k = 0; k < loop_steps; ++k) {
      if (k == 50) r = -r;
      const auto t0 = std::chrono::steady_clock::now();
      const ctrlkit::control::DeepcResult& res =
          deepc.step(x.uini[std::size_t(k)], x.yini[std::size_t(k)], r);
      const auto t1 = std::chrono::steady_clock::now();
      best[std::size_t(k)] =
          std::min(best[std::size_t(k)], std::chrono::duration<double, std::micro>(t1 - t0).count());
      if (first) {
        worst = std::max(worst, res.status == opt::QpStatus::solved
                                    ? (res.u_plan - x.uref[std::size_t(k)]).lpNorm<Eigen::Infinity>()
                                    : 1e300);
        iterations += res.iterations;
      }
    }
    if (first && !(worst <= accuracy)) {
      state.counters["error_u"] = worst;
      state.SkipWithError("loop: ‖u − u_ref‖∞ above 1e-8");
      return;
    }
    first = false;
  }
  std::vector<double> v = best;
  std::sort(v.begin(), v.end());
  state.counters["step_median_us"] = 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  state.counters["step_min_us"] = v.front();
  state.counters["step_max_us"] = v.back();
  state.counters["iterations_per_step"] = double(iterations) / double(loop_steps);
  state.counters["error_u"] = worst;
}

// ℓ1 DeePC on the same instance (λ_g‖g‖₁ = 1; slack λ_y = 1000, ‖σ_y‖₂² or ‖σ_y‖₁), default settings:
// cold steps (ADMM on the split QP, 370 or 378 variables, polished). Checked first against
// tests/data/deepc_l1/large_* (CVXOPT interior point with an exact KKT finish, README there):
// ‖u − u_ref‖∞ ≤ 1e-8 and the cost to 1e-10 relative.
void BM_DeepcL1_ColdSolve(benchmark::State& state, ctrlkit::control::DeepcSlack slack, const char* name) {
  if (!load_or_skip(state)) return;
  const Data& x = data();
  const std::filesystem::path ref = std::filesystem::path(CTRLKIT_TEST_DATA_DIR) / "deepc_l1" / name;
  const Eigen::VectorXd uref = tq::read_vector(ref / "u_plan.txt");
  if (uref.size() != x.d.Uf.rows()) {
    state.SkipWithError("tests/data/deepc_l1 reference missing");
    return;
  }
  const double cref = tq::read_matrix(ref / "cost.txt")(0, 0);
  DeepcSettings s = x.settings;
  s.regularization = ctrlkit::control::DeepcRegularization::l1;
  s.lambda_g = 1.0;
  s.slack = slack;
  Deepc deepc(x.ud, x.yd, s);
  const ctrlkit::control::DeepcResult& r = deepc.step(x.d.uini, x.d.yini, x.d.r);
  const double eu = r.status == opt::QpStatus::solved ? (r.u_plan - uref).lpNorm<Eigen::Infinity>() : 1e300;
  const double ec = r.status == opt::QpStatus::solved ? std::abs(r.cost - cref) / std::abs(cref) : 1e300;
  if (!(eu <= accuracy && ec <= 1e-10)) {
    state.counters["error_u"] = eu;
    state.SkipWithError("l1 cold solve: ‖u − u_ref‖∞ above 1e-8 or the cost off by 1e-10");
    return;
  }
  const int iterations = r.iterations;
  time_cold_steps(state, deepc, x);
  state.counters["iterations"] = iterations;
  state.counters["polished"] = deepc.solver().result().polished ? 1 : 0;
  state.counters["error_u"] = eu;
  state.counters["error_cost_rel"] = ec;
  state.counters["qp_variables"] = static_cast<double>(deepc.diagnostics().qp_variables);
}

// Same-run baseline: QpSolver on the full QP in (g, σ_y), 185 variables (setup + solve, cold).
void BM_Baseline_FullQpSetupAndSolve(benchmark::State& state) {
  if (!load_or_skip(state)) return;
  const tq::DenseQp qp = tq::deepc_qp(data().d);
  opt::QpSolver solver;
  Samples t;
  for (auto _ : state) {
    t.time([&] {
      solver.setup(qp.P, qp.q, qp.A, qp.l, qp.u);
      benchmark::DoNotOptimize(solver.solve().x.data());
    });
  }
  t.report(state);
  state.counters["error_z"] = (solver.result().x - data().d.zref).lpNorm<Eigen::Infinity>();
}

}  // namespace

BENCHMARK(BM_Deepc_Construct)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Deepc_ColdSolve)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Deepc_WarmLoop)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Baseline_FullQpSetupAndSolve)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DeepcL1_ColdSolve, l1g_l2slack, ctrlkit::control::DeepcSlack::l2_squared,
                  "large_l1g_l2slack")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);
BENCHMARK_CAPTURE(BM_DeepcL1_ColdSolve, l1g_l1slack, ctrlkit::control::DeepcSlack::l1, "large_l1g_l1slack")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

int main(int argc, char** argv) { return ctrlkit::bench::run(argc, argv); }
