// SPDX-License-Identifier: BSD-3-Clause
// Lyapunov solvers against the cost of one real Schur decomposition of the same matrix (the
// O(n³) step Bartels–Stewart starts with). Report the ratio BM_Lyapunov_* / BM_RealSchur_Decompose
// per n; see docs/performance.md.
// GCC 12 at -O3 -march=native on AVX-512 machines reports -Wmaybe-uninitialized inside Eigen
// 3.4's GEMM packing (gemm_pack_lhs, avx512fintrin.h), a false positive in third-party code that
// -Werror turns into a build failure; it is silenced for this benchmark only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <random>

#include <benchmark/benchmark.h>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <benchmarks/fail_on_error_main.hpp>
#include <ctrlkit/analysis/lyapunov.hpp>

namespace {

// Deterministic test matrix: uniform entries in [-1, 1], diagonal shifted left by `shift`. With
// shift = n + 1 it is Hurwitz (Gershgorin: centres <= -n, radii <= n - 1, so Re λ <= -1).
Eigen::MatrixXd bench_matrix(int n, double shift) {
  std::mt19937_64 gen(42 + static_cast<std::uint64_t>(n));
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  Eigen::MatrixXd A(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) A(i, j) = d(gen);
  A.diagonal().array() -= shift;
  return A;
}

// Sanity check, so that a broken build cannot report a fast time: the solution must be accepted and its
// backward error O(n u) (1e-12 leaves a factor ~20 over n u at n = 200).
void check_solution(benchmark::State& state, const ctrlkit::analysis::LyapunovResult& r) {
  if (r.status != ctrlkit::Status::success || !(r.relative_residual < 1e-12))
    state.SkipWithError("Lyapunov solution rejected or residual too large");
}

void BM_RealSchur_Decompose(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Eigen::MatrixXd A = bench_matrix(n, n + 1.0);
  for (auto _ : state) {
    Eigen::RealSchur<Eigen::MatrixXd> s(A, true);
    benchmark::DoNotOptimize(s.matrixT().data());
  }
}

void BM_Lyapunov_Continuous(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Eigen::MatrixXd A = bench_matrix(n, n + 1.0);
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(n, n);
  for (auto _ : state) {
    auto r = ctrlkit::analysis::solve_lyapunov(A, Q);
    benchmark::DoNotOptimize(r.X.data());
  }
  check_solution(state, ctrlkit::analysis::solve_lyapunov(A, Q));
}

void BM_Lyapunov_Discrete(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  // Entries in [-1, 1] / (2n): every row sum of |a_ij| <= 1/2, so the spectral radius is <= 1/2.
  const Eigen::MatrixXd A = bench_matrix(n, 0.0) / (2.0 * n);
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(n, n);
  for (auto _ : state) {
    auto r = ctrlkit::analysis::solve_discrete_lyapunov(A, Q);
    benchmark::DoNotOptimize(r.X.data());
  }
  check_solution(state, ctrlkit::analysis::solve_discrete_lyapunov(A, Q));
}

}  // namespace

BENCHMARK(BM_RealSchur_Decompose)->Arg(10)->Arg(50)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Lyapunov_Continuous)->Arg(10)->Arg(50)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Lyapunov_Discrete)->Arg(10)->Arg(50)->Arg(200)->Unit(benchmark::kMicrosecond);
int main(int argc, char** argv) { return ctrlkit::bench::run(argc, argv); }
