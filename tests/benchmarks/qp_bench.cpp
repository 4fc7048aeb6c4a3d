// SPDX-License-Identifier: BSD-3-Clause
// QpSolver on the three QP benchmark families of ../shared/reference/qp (condensed MPC mpc_s and
// mpc_l, DeePC): set-up, cold solve, the 100-step receding-horizon loop (per-step median, minimum and
// maximum; the median over the steps with active constraints), against a same-run baseline, an Eigen
// LLT factorisation of the same Hessian. Every result is checked against Uref / zref
// (‖u − u_ref‖∞ ≤ 1e-8) before it is timed. The data come from CTRLKIT_DATA_DIR/../reference/qp, or
// tests/data/qp (first instances only: no loop). See docs/optimization.md.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored \
    "-Wmaybe-uninitialized"  // Eigen 3.4 GEMM at -O3 -march=native (lyapunov_bench.cpp)
#endif

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <benchmarks/fail_on_error_main.hpp>
#include <ctrlkit/optimization.hpp>
#include <optimization/qp_problems.hpp>

namespace {

namespace opt = ctrlkit::optimization;
namespace tq = ctrlkit::test_qp;

constexpr double accuracy = 1e-8;  // ‖u − u_ref‖∞ (the target)

std::filesystem::path data_root() {
  const std::filesystem::path full = std::filesystem::path(CTRLKIT_DATA_DIR) / ".." / "reference" / "qp";
  if (std::filesystem::exists(full / "mpc_s" / "x0seq.txt")) return full;
  return std::filesystem::path(CTRLKIT_TEST_DATA_DIR) / "qp";
}

// One benchmark family as a dense QP with its reference solutions (instance k: q, l, u, solution).
struct Family {
  tq::DenseQp qp;
  tq::CondensedMpc mpc;  // MPC only
  tq::MpcData data;      // MPC only
  Eigen::VectorXd zref;  // DeePC only
  bool is_mpc = false;
  [[nodiscard]] bool empty() const { return qp.P.size() == 0; }
};

const Family& family(int id) {
  static const Family families[3] = {
      [] {
        Family f;
        f.data = tq::load_mpc(data_root() / "mpc_s");
        if (!f.data.empty()) f.mpc = tq::condense(f.data), f.qp = f.mpc.qp, f.is_mpc = true;
        return f;
      }(),
      [] {
        Family f;
        f.data = tq::load_mpc(data_root() / "mpc_l");
        if (!f.data.empty()) f.mpc = tq::condense(f.data), f.qp = f.mpc.qp, f.is_mpc = true;
        return f;
      }(),
      [] {
        Family f;
        const tq::DeepcData d = tq::load_deepc(data_root() / "deepc");
        if (!d.empty()) f.qp = tq::deepc_qp(d), f.zref = d.zref;
        return f;
      }(),
  };
  return families[id];
}

const char* family_name(int id) { return id == 0 ? "mpc_s" : id == 1 ? "mpc_l" : "deepc"; }

opt::QpSettings settings_for(int method) {
  opt::QpSettings s;
  s.method = method == 0 ? opt::QpMethod::active_set : opt::QpMethod::admm;
  return s;
}

double first_error(const Family& f, const opt::QpResult& r) {
  if (r.status != opt::QpStatus::solved) return 1e300;
  const Eigen::VectorXd ref = f.is_mpc ? Eigen::VectorXd(f.data.Uref.row(0).transpose()) : f.zref;
  return (r.x - ref).lpNorm<Eigen::Infinity>();
}

// Per-solve wall times: the README of the reference reports the minimum over repetitions (the machine
// is shared), so each timed iteration is also measured on its own; min and median are reported.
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
  }
};

bool load_or_skip(benchmark::State& state, const Family& f) {
  if (f.empty()) {
    state.SkipWithError("benchmark data missing (CTRLKIT_DATA_DIR/../reference/qp or tests/data/qp)");
    return false;
  }
  state.SetLabel(std::string(family_name(static_cast<int>(state.range(0)))));
  return true;
}

// Baseline of the same run: an Eigen LLT of the Hessian (n³/3 flops), and LLT plus one solve.
void BM_Baseline_HessianLLT(benchmark::State& state) {
  const Family& f = family(static_cast<int>(state.range(0)));
  if (!load_or_skip(state, f)) return;
  Eigen::LLT<Eigen::MatrixXd> llt(f.qp.P.rows());
  Samples t;
  for (auto _ : state) {
    t.time([&] {
      llt.compute(f.qp.P);
      benchmark::DoNotOptimize(llt.matrixLLT().data());
    });
  }
  t.report(state);
}

// setup(): copies and checks the data, factorises P (active set) and allocates the workspace.
void BM_Qp_Setup(benchmark::State& state) {
  const Family& f = family(static_cast<int>(state.range(0)));
  if (!load_or_skip(state, f)) return;
  opt::QpSolver solver;
  Samples t;
  for (auto _ : state) {
    t.time([&] {
      solver.setup(f.qp.P, f.qp.q, f.qp.A, f.qp.l, f.qp.u, settings_for(static_cast<int>(state.range(1))));
      benchmark::DoNotOptimize(&solver);
    });
  }
  t.report(state);
}

// Cold solve from scratch: setup + solve (every factorisation included).
void BM_Qp_SetupAndSolve(benchmark::State& state) {
  const Family& f = family(static_cast<int>(state.range(0)));
  if (!load_or_skip(state, f)) return;
  const opt::QpSettings s = settings_for(static_cast<int>(state.range(1)));
  opt::QpSolver solver;
  int iterations = 0;
  Samples t;
  for (auto _ : state) {
    t.time([&] {
      solver.setup(f.qp.P, f.qp.q, f.qp.A, f.qp.l, f.qp.u, s);
      iterations = solver.solve().iterations;
    });
  }
  t.report(state);
  const double err = first_error(f, solver.result());
  if (!(err <= accuracy)) state.SkipWithError("cold solve: ‖u − u_ref‖∞ above 1e-8");
  state.counters["iterations"] = iterations;
  state.counters["error"] = err;
}

// Cold solve with the constant Hessian already factorised (setup once, no warm start).
void BM_Qp_ColdSolve(benchmark::State& state) {
  const Family& f = family(static_cast<int>(state.range(0)));
  if (!load_or_skip(state, f)) return;
  opt::QpSolver solver;
  solver.setup(f.qp.P, f.qp.q, f.qp.A, f.qp.l, f.qp.u, settings_for(static_cast<int>(state.range(1))));
  (void)solver.solve();  // first touch of the workspace (ADMM: its factorisation) outside the timing
  const double err = first_error(f, solver.result());
  if (!(err <= accuracy)) {
    state.SkipWithError("cold solve: ‖u − u_ref‖∞ above 1e-8");
    return;
  }
  Samples t;
  for (auto _ : state) {
    t.time([&] {
      solver.cold_start();
      benchmark::DoNotOptimize(solver.solve().x.data());
    });
  }
  t.report(state);
  state.counters["iterations"] = solver.result().iterations;
  state.counters["error"] = err;
}

// The 100-step receding-horizon loop: q and bounds updated from x0seq row k, warm start from step k−1.
// Each step is timed on its own; per step the minimum over the repetitions is kept (the machine is
// shared), then the median, minimum and maximum over the steps are reported, and the median over the
// steps with active constraints.
void BM_Qp_WarmLoop(benchmark::State& state) {
  const Family& f = family(static_cast<int>(state.range(0)));
  if (!load_or_skip(state, f)) return;
  if (!f.is_mpc || f.data.x0seq.rows() < 2) {
    state.SkipWithError("no receding-horizon sequence (needs the full reference folder)");
    return;
  }
  const Eigen::Index steps = f.data.x0seq.rows();
  opt::QpSolver solver;
  solver.setup(f.qp.P, f.qp.q, f.qp.A, f.qp.l, f.qp.u, settings_for(static_cast<int>(state.range(1))));
  Eigen::VectorXd q = f.qp.q, l = f.qp.l, u = f.qp.u;
  std::vector<double> best(static_cast<std::size_t>(steps), 1e300);
  std::vector<int> active(static_cast<std::size_t>(steps), 0);
  double worst_err = 0.0;
  long total_iterations = 0;
  bool first = true;
  for (auto _ : state) {
    solver.cold_start();
    for (Eigen::Index k = 0; k < steps; ++k) {
      f.mpc.set_x0(f.data.x0seq.row(k).transpose(), q, l, u);
      const auto t0 = std::chrono::steady_clock::now();
      solver.update_q(q);
      solver.update_bounds(l, u);
      const opt::QpResult& r = solver.solve();
      const auto t1 = std::chrono::steady_clock::now();
      auto& b = best[static_cast<std::size_t>(k)];
      b = std::min(b, std::chrono::duration<double, std::micro>(t1 - t0).count());
      if (first) {
        worst_err = std::max(worst_err, r.status == opt::QpStatus::solved
                                            ? (r.x - f.data.Uref.row(k).transpose()).lpNorm<Eigen::Infinity>()
                                            : 1e300);
        active[static_cast<std::size_t>(k)] = r.active_constraints;
        total_iterations += r.iterations;
      }
    }
    first = false;
  }
  if (!(worst_err <= accuracy)) state.SkipWithError("loop: ‖u − u_ref‖∞ above 1e-8");
  std::vector<double> all = best, constrained;
  for (std::size_t k = 0; k < best.size(); ++k)
    if (active[k] > 0) constrained.push_back(best[k]);
  auto median = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  state.counters["step_median_us"] = median(all);
  state.counters["step_min_us"] = *std::min_element(all.begin(), all.end());
  state.counters["step_max_us"] = *std::max_element(all.begin(), all.end());
  state.counters["constrained_median_us"] = median(constrained);
  state.counters["constrained_steps"] = static_cast<double>(constrained.size());
  state.counters["iterations_per_step"] = double(total_iterations) / double(steps);
  state.counters["error"] = worst_err;
}

void families(benchmark::internal::Benchmark* b) {
  for (int f = 0; f < 3; ++f) b->Args({f, 0});
}
void families_and_methods(benchmark::internal::Benchmark* b) {
  for (int m = 0; m < 2; ++m)
    for (int f = 0; f < 3; ++f) b->Args({f, m});
}
void mpc_and_methods(benchmark::internal::Benchmark* b) {
  for (int m = 0; m < 2; ++m)
    for (int f = 0; f < 2; ++f) b->Args({f, m});
}

}  // namespace

// Arguments: family (0 mpc_s, 1 mpc_l, 2 deepc), method (0 active set, 1 ADMM).
BENCHMARK(BM_Baseline_HessianLLT)->Apply(families)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Qp_Setup)->Apply(families)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Qp_SetupAndSolve)->Apply(families_and_methods)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Qp_ColdSolve)->Apply(families_and_methods)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Qp_WarmLoop)->Apply(mpc_and_methods)->Unit(benchmark::kMicrosecond)->Iterations(20);
int main(int argc, char** argv) { return ctrlkit::bench::run(argc, argv); }
