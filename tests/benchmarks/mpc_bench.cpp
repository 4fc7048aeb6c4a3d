// SPDX-License-Identifier: BSD-3-Clause
// LinearMpc on the reference problems mpc_s and mpc_l of ../shared/reference/qp: construction, a cold
// step, and the 100-step receding-horizon loop (per step the minimum over repetitions; then the
// median, minimum and maximum over the steps and the median over the constrained steps), with the
// shifted and the unshifted warm start; and, for the condensed/sparse choice, the same QP in sparse
// form (states as variables, dynamics as equality rows) solved by the same QpSolver. Every result is
// checked against Uref (‖u − u_ref‖∞ ≤ 1e-8) before it is timed. See docs/predictive-control.md.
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
#include <Eigen/Core>

#include <benchmarks/fail_on_error_main.hpp>
#include <ctrlkit/control/linear_mpc.hpp>
#include <ctrlkit/optimization/qp_solver.hpp>
#include <optimization/qp_problems.hpp>

namespace {

namespace ctl = ctrlkit::control;
namespace opt = ctrlkit::optimization;
namespace tq = ctrlkit::test_qp;
using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double accuracy = 1e-8;

std::filesystem::path data_root() {
  const std::filesystem::path full = std::filesystem::path(CTRLKIT_DATA_DIR) / ".." / "reference" / "qp";
  if (std::filesystem::exists(full / "mpc_s" / "x0seq.txt")) return full;
  return std::filesystem::path(CTRLKIT_TEST_DATA_DIR) / "qp";
}

const tq::MpcData& data(int id) {
  static const tq::MpcData d[2] = {tq::load_mpc(data_root() / "mpc_s"), tq::load_mpc(data_root() / "mpc_l")};
  return d[id];
}

ctl::LinearMpc make_mpc(const tq::MpcData& d, ctl::MpcWarmStart ws = ctl::MpcWarmStart::shifted) {
  const Eigen::Index nx = d.A.rows(), nu = d.B.cols();
  ctl::MpcWeights w;
  w.Q = d.Q;
  w.R = d.R;
  w.P = d.P;
  ctl::MpcConstraints c;
  c.u_min = d.umin;
  c.u_max = d.umax;
  c.x_min = d.xmin;
  c.x_max = d.xmax;
  ctl::MpcSettings s;
  s.horizon = d.N;
  s.warm_start = ws;
  return ctl::LinearMpc(d.A, d.B, MatrixXd::Identity(nx, nx), MatrixXd::Zero(nx, nu), w, c, s);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

double us_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
}

bool load_or_skip(benchmark::State& state, const tq::MpcData& d) {
  if (d.empty()) {
    state.SkipWithError("benchmark data missing (CTRLKIT_DATA_DIR/../reference/qp or tests/data/qp)");
    return false;
  }
  state.SetLabel(state.range(0) == 0 ? "mpc_s" : "mpc_l");
  return true;
}

// Construction: prediction matrices, condensed Hessian and constraint matrix, QP setup (Cholesky).
void BM_LinearMpc_Construct(benchmark::State& state) {
  const tq::MpcData& d = data(static_cast<int>(state.range(0)));
  if (!load_or_skip(state, d)) return;
  std::vector<double> t;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    ctl::LinearMpc mpc = make_mpc(d);
    benchmark::DoNotOptimize(&mpc);
    t.push_back(us_since(t0));
  }
  state.counters["median_us"] = median(t);
  state.counters["min_us"] = *std::min_element(t.begin(), t.end());
}

// A cold step from x0 (the first, hardest instance): reset() forgets every warm start.
void BM_LinearMpc_ColdStep(benchmark::State& state) {
  const tq::MpcData& d = data(static_cast<int>(state.range(0)));
  if (!load_or_skip(state, d)) return;
  ctl::LinearMpc mpc = make_mpc(d);
  const VectorXd x0 = d.x0seq.row(0).transpose();
  const double err = (mpc.step(x0).plan - d.Uref.row(0).transpose()).lpNorm<Eigen::Infinity>();
  if (!(mpc.result().status == ctl::MpcStatus::solved && err <= accuracy)) {
    state.SkipWithError("cold step: ‖u − u_ref‖∞ above 1e-8");
    return;
  }
  std::vector<double> t;
  t.reserve(1 << 16);
  for (auto _ : state) {
    mpc.reset();
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(mpc.step(x0).u.data());
    if (t.size() < t.capacity()) t.push_back(us_since(t0));
  }
  state.counters["median_us"] = median(t);
  state.counters["min_us"] = *std::min_element(t.begin(), t.end());
  state.counters["iterations"] = mpc.result().iterations;
  state.counters["error"] = err;
}

// The 100-step loop through LinearMpc::step (x0seq row k, r = 0), warm started (range(1): 0 shifted,
// 1 the solver's unshifted previous solution).
void BM_LinearMpc_Loop(benchmark::State& state) {
  const tq::MpcData& d = data(static_cast<int>(state.range(0)));
  if (!load_or_skip(state, d)) return;
  if (d.x0seq.rows() < 2) {
    state.SkipWithError("no receding-horizon sequence (needs the full reference folder)");
    return;
  }
  const auto ws = state.range(1) == 0 ? ctl::MpcWarmStart::shifted : ctl::MpcWarmStart::previous;
  ctl::LinearMpc mpc = make_mpc(d, ws);
  const Eigen::Index steps = d.x0seq.rows();
  std::vector<double> best(static_cast<std::size_t>(steps), 1e300);
  std::vector<int> active(static_cast<std::size_t>(steps), 0);
  double worst_err = 0.0;
  long total_iterations = 0;
  bool first = true;
  for (auto _ : state) {
    mpc.reset();
    for (Eigen::Index k = 0; k < steps; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      const ctl::MpcResult& r = mpc.step(d.x0seq.row(k).transpose());
      const double us = us_since(t0);
      auto& b = best[static_cast<std::size_t>(k)];
      b = std::min(b, us);
      if (first) {
        worst_err = std::max(worst_err, r.status == ctl::MpcStatus::solved
                                            ? (r.plan - d.Uref.row(k).transpose()).lpNorm<Eigen::Infinity>()
                                            : 1e300);
        active[static_cast<std::size_t>(k)] = r.active_constraints;
        total_iterations += r.iterations;
      }
    }
    first = false;
  }
  if (!(worst_err <= accuracy)) state.SkipWithError("loop: ‖u − u_ref‖∞ above 1e-8");
  std::vector<double> constrained, rest;
  for (std::size_t k = 0; k < best.size(); ++k) (active[k] > 0 ? constrained : rest).push_back(best[k]);
  state.counters["first_step_us"] = best[0];
  state.counters["step_median_us"] = median(best);
  state.counters["step_min_us"] = *std::min_element(best.begin(), best.end());
  state.counters["step_max_us"] = *std::max_element(best.begin(), best.end());
  state.counters["warm_after_first_max_us"] = *std::max_element(best.begin() + 1, best.end());
  state.counters["constrained_median_us"] = median(constrained);
  state.counters["unconstrained_median_us"] = median(rest);
  state.counters["constrained_steps"] = static_cast<double>(constrained.size());
  state.counters["iterations_per_step"] = double(total_iterations) / double(steps);
  state.counters["error"] = worst_err;
}

// The sparse form: w = (u_0..u_{N−1}, x_1..x_N), dynamics as N nx equality rows, the same cost and
// bounds; the same QpSolver (dense algorithms). Only q's x-independent part is constant; the first
// equality row block carries A x0.
struct SparseMpc {
  MatrixXd H, Ac;
  VectorXd g, l, u;
  Eigen::Index nU = 0, nx = 0;
  void set_x0(const tq::MpcData& d, const VectorXd& x0) {
    l.head(nx) = d.A * x0;
    u.head(nx) = l.head(nx);
  }
};

SparseMpc sparse_mpc(const tq::MpcData& d) {
  const Eigen::Index nx = d.A.rows(), nu = d.B.cols(), N = d.N, nU = N * nu, n = nU + N * nx;
  SparseMpc s;
  s.nU = nU;
  s.nx = nx;
  s.H = MatrixXd::Zero(n, n);
  s.g = VectorXd::Zero(n);
  for (Eigen::Index k = 0; k < N; ++k) {
    s.H.block(k * nu, k * nu, nu, nu) = 2.0 * d.R;
    s.H.block(nU + k * nx, nU + k * nx, nx, nx) = 2.0 * (k == N - 1 ? d.P : d.Q);
  }
  const Eigen::Index m = N * nx + nU + N * nx;
  s.Ac = MatrixXd::Zero(m, n);
  s.l.resize(m);
  s.u.resize(m);
  for (Eigen::Index k = 0; k < N; ++k) {
    s.Ac.block(k * nx, nU + k * nx, nx, nx).setIdentity();
    s.Ac.block(k * nx, k * nu, nx, nu) = -d.B;
    if (k > 0) s.Ac.block(k * nx, nU + (k - 1) * nx, nx, nx) = -d.A;
    s.l.segment(k * nx, nx).setZero();
    s.u.segment(k * nx, nx).setZero();
    s.Ac.block(N * nx + k * nu, k * nu, nu, nu).setIdentity();
    s.l.segment(N * nx + k * nu, nu) = d.umin;
    s.u.segment(N * nx + k * nu, nu) = d.umax;
    s.Ac.block(N * nx + nU + k * nx, nU + k * nx, nx, nx).setIdentity();
    s.l.segment(N * nx + nU + k * nx, nx) = d.xmin;
    s.u.segment(N * nx + nU + k * nx, nx) = d.xmax;
  }
  s.set_x0(d, d.x0seq.row(0).transpose());
  return s;
}

// Sparse form: cold solve (setup once, Hessian factorised) and the loop (range(1) = 1).
void BM_SparseForm(benchmark::State& state) {
  const tq::MpcData& d = data(static_cast<int>(state.range(0)));
  if (!load_or_skip(state, d)) return;
  SparseMpc s = sparse_mpc(d);
  opt::QpSolver solver;
  solver.setup(s.H, s.g, s.Ac, s.l, s.u);
  const opt::QpResult& r0 = solver.solve();
  const double err0 = r0.status == opt::QpStatus::solved
                          ? (r0.x.head(s.nU) - d.Uref.row(0).transpose()).lpNorm<Eigen::Infinity>()
                          : 1e300;
  if (!(err0 <= accuracy)) {
    state.SkipWithError("sparse form: ‖u − u_ref‖∞ above 1e-8");
    return;
  }
  const bool loop = state.range(1) == 1 && d.x0seq.rows() > 1;
  std::vector<double> t;
  double worst = err0;
  for (auto _ : state) {
    solver.cold_start();
    if (!loop) {
      s.set_x0(d, d.x0seq.row(0).transpose());
      solver.update_bounds(s.l, s.u);
      const auto t0 = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(solver.solve().x.data());
      t.push_back(us_since(t0));
      continue;
    }
    for (Eigen::Index k = 0; k < d.x0seq.rows(); ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      s.set_x0(d, d.x0seq.row(k).transpose());
      solver.update_bounds(s.l, s.u);
      const opt::QpResult& r = solver.solve();
      t.push_back(us_since(t0));
      worst = std::max(worst, r.status == opt::QpStatus::solved
                                  ? (r.x.head(s.nU) - d.Uref.row(k).transpose()).lpNorm<Eigen::Infinity>()
                                  : 1e300);
    }
  }
  if (!(worst <= accuracy)) state.SkipWithError("sparse loop: ‖u − u_ref‖∞ above 1e-8");
  state.counters["median_us"] = median(t);
  state.counters["max_us"] = *std::max_element(t.begin(), t.end());
  state.counters["variables"] = static_cast<double>(s.H.rows());
  state.counters["rows"] = static_cast<double>(s.Ac.rows());
  state.counters["error"] = worst;
}

void both(benchmark::internal::Benchmark* b) {
  for (int f = 0; f < 2; ++f) b->Args({f, 0});
}
void both_and_modes(benchmark::internal::Benchmark* b) {
  for (int m = 0; m < 2; ++m)
    for (int f = 0; f < 2; ++f) b->Args({f, m});
}

}  // namespace

// Arguments: problem (0 mpc_s, 1 mpc_l), then warm start (0 shifted, 1 previous) or sparse mode (0 cold, 1
// loop).
BENCHMARK(BM_LinearMpc_Construct)->Apply(both)->Unit(benchmark::kMicrosecond)->Iterations(20);
BENCHMARK(BM_LinearMpc_ColdStep)->Apply(both)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LinearMpc_Loop)->Apply(both_and_modes)->Unit(benchmark::kMicrosecond)->Iterations(20);
BENCHMARK(BM_SparseForm)->Apply(both_and_modes)->Unit(benchmark::kMicrosecond)->Iterations(3);
int main(int argc, char** argv) { return ctrlkit::bench::run(argc, argv); }
