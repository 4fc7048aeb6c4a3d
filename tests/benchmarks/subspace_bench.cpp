// SPDX-License-Identifier: BSD-3-Clause
// Subspace identification on sys4 (n = 4, s = 10), N = 1e3, 1e4 (tests/data) and 1e5 (the full est.csv,
// passed as CTRLKIT_SYS4_EST=/path/to/est.csv; skipped otherwise). Baseline in the same run: one explicit
// Householder QR of the Hankel matrix (the textbook LQ step).
// GCC 12 reports a false -Wmaybe-uninitialized inside its own avx512fintrin.h when Eigen is built with
// -O3 -march=native; the warning is in the compiler header, not in ctrlkit code.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include <benchmark/benchmark.h>

#include <benchmarks/fail_on_error_main.hpp>
#include <ctrlkit/identification/subspace.hpp>

namespace {

namespace id = ctrlkit::identification;

const Eigen::MatrixXd& table(Eigen::Index n) {
  static const Eigen::MatrixXd small =
      id::read_table(std::string(CTRLKIT_TEST_DATA_DIR) + "/subspace/est_1e4.csv");
  static const Eigen::MatrixXd big = [] {
    const char* p = std::getenv("CTRLKIT_SYS4_EST");
    return p ? id::read_table(p) : Eigen::MatrixXd();
  }();
  return n <= small.rows() ? small : big;
}

// The first n samples (u, y) of the record, or false (and the benchmark skipped) if it is not available.
bool record(benchmark::State& state, Eigen::Index n, Eigen::MatrixXd& u, Eigen::MatrixXd& y) {
  const Eigen::MatrixXd& t = table(n);
  if (t.rows() < n) {
    state.SkipWithError("set CTRLKIT_SYS4_EST to the 1e5-row est.csv");
    return false;
  }
  u = t.topLeftCorner(n, 2);
  y = t.block(0, 2, n, 2);
  return true;
}

// Sanity check, so that a broken build cannot report a fast time: sys4's spectral radius is
// |0.85 + 0.35i| = 0.919; every N here estimates it to better than 0.01.
void check_model(benchmark::State& state, const id::SubspaceResult& r) {
  if (std::abs(r.spectral_radius - 0.9192) > 0.01) state.SkipWithError("identified spectral radius is off");
}

void BM_Subspace_Identify(benchmark::State& state) {
  const Eigen::Index n = state.range(0);
  state.SetComplexityN(n);  // also for a skipped run: the complexity fit needs N of every run
  Eigen::MatrixXd u, y;
  if (!record(state, n, u, y)) return;
  id::SubspaceOptions o;
  o.order = 4;
  o.block_rows = 10;
  o.method = static_cast<id::SubspaceMethod>(state.range(1));
  for (auto _ : state) benchmark::DoNotOptimize(id::identify_subspace(u, y, o));
  check_model(state, id::identify_subspace(u, y, o));
}
BENCHMARK(BM_Subspace_Identify)
    ->ArgsProduct({{1000, 10000, 100000}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);

// The two-pass streaming path, chunks of 4096 samples: memory independent of N.
void BM_Subspace_IdentifyStreamed(benchmark::State& state) {
  const Eigen::Index n = state.range(0);
  Eigen::MatrixXd u, y;
  if (!record(state, n, u, y)) return;
  id::SubspaceOptions o;
  o.order = 4;
  const auto chunks = [&](const id::ChunkSink& sink) {
    for (Eigen::Index k = 0; k < n; k += 4096) {
      const Eigen::Index rows = std::min<Eigen::Index>(4096, n - k);
      sink(u.middleRows(k, rows), y.middleRows(k, rows));
    }
  };
  for (auto _ : state) benchmark::DoNotOptimize(id::identify_subspace_streamed(2, 2, chunks, o));
  check_model(state, id::identify_subspace_streamed(2, 2, chunks, o));
}
BENCHMARK(BM_Subspace_IdentifyStreamed)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

void BM_Subspace_HankelCorrelation(benchmark::State& state) {
  const Eigen::Index n = state.range(0);
  Eigen::MatrixXd u, y;
  if (!record(state, n, u, y)) return;
  for (auto _ : state) {
    id::HankelCorrelation c(2, 2, 10);
    c.push(u, y);
    benchmark::DoNotOptimize(c.correlation());
  }
}
BENCHMARK(BM_Subspace_HankelCorrelation)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

void BM_Subspace_BaselineQr(benchmark::State& state) {
  const Eigen::Index n = state.range(0);
  Eigen::MatrixXd u, y;
  if (!record(state, n, u, y)) return;
  for (auto _ : state) benchmark::DoNotOptimize(id::hankel_factor(u, y, 10, id::Factorization::qr));
}
BENCHMARK(BM_Subspace_BaselineQr)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) { return ctrlkit::bench::run(argc, argv); }
