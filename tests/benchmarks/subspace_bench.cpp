// SPDX-License-Identifier: BSD-3-Clause
// Subspace identification on sys4 (n = 4, s = 10), N = 1e3, 1e4 (tests/data) and 1e5 (the full est.csv,
// passed as CTRLKIT_SYS4_EST=/path/to/est.csv; skipped otherwise). Baseline in the same run: one explicit
// Householder QR of the Hankel matrix (the textbook LQ step).
// Multi-output shapes (synthetic records, seeded): 6 outputs with s = 15 (n = 6, m = 2), and the shapes of
// the DaISy records (CD arm m = 2, p = 2, s = 15; dryer and robot arm m = p = 1, s = 10; 6 outputs with s =
// 10), identified whole and stage by stage (factor, subspace step, B/D/x0, noise model) so that a profile
// shows where the time goes; `BM_Subspace_StepSvd` times the subspace step's SVD alone, the Jacobi SVD it
// used before against `detail::left_svd`, in the same run. SLICOT's times for the same shapes:
// tools/slicot_compare/run.sh (Octave).
// GCC 12 reports a false -Wmaybe-uninitialized inside its own avx512fintrin.h when Eigen is built with
// -O3 -march=native; the warning is in the compiler header, not in ctrlkit code.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <benchmark/benchmark.h>

#include <benchmarks/fail_on_error_main.hpp>
#include <ctrlkit/identification/behavioral.hpp>
#include <ctrlkit/identification/subspace.hpp>

namespace {

namespace id = ctrlkit::identification::subspace;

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

// A synthetic record of shape (m, p), order n, N samples: rotations of radius 0.6..0.9, random B, C, white
// inputs, 5 % output noise. Deterministic (fixed-seed LCG), so every run times the same data.
struct Shape {
  Eigen::MatrixXd u, y;
};
Shape synthetic(Eigen::Index m, Eigen::Index p, Eigen::Index n, Eigen::Index samples) {
  std::uint64_t state = 12345;
  auto uniform = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return double(state >> 11) * 0x1.0p-53 * 2.0 - 1.0;
  };
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i + 1 < n; i += 2) {
    const double r = 0.6 + 0.3 * double(i) / double(n), th = 0.3 + 0.5 * double(i);
    a(i, i) = a(i + 1, i + 1) = r * std::cos(th);
    a(i, i + 1) = r * std::sin(th);
    a(i + 1, i) = -a(i, i + 1);
  }
  if (n % 2) a(n - 1, n - 1) = 0.5;
  const Eigen::MatrixXd b = Eigen::MatrixXd::NullaryExpr(n, m, uniform);
  const Eigen::MatrixXd c = Eigen::MatrixXd::NullaryExpr(p, n, uniform);
  Shape out{Eigen::MatrixXd::NullaryExpr(samples, m, uniform), Eigen::MatrixXd(samples, p)};
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  for (Eigen::Index k = 0; k < samples; ++k) {
    out.y.row(k) = (c * x).transpose();
    x = a * x + b * out.u.row(k).transpose();
  }
  for (Eigen::Index j = 0; j < p; ++j) {
    const double sd = std::sqrt(out.y.col(j).squaredNorm() / double(samples));
    for (Eigen::Index k = 0; k < samples; ++k) out.y(k, j) += 0.05 * sd * uniform() * std::sqrt(3.0);
  }
  return out;
}

// Args: m, p, s, N, stage (0 whole identification, 1 factor, 2 subspace step, 3 B/D/x0 by the whole-record
// regression, 4 noise model, 5 whole identification with CVA, 6 whole identification with
// InputEstimator::factor, 7 B/D from the factor plus x0 over the record's prefix).
void BM_Subspace_Shape(benchmark::State& state) {
  const Eigen::Index m = state.range(0), p = state.range(1), s = state.range(2), samples = state.range(3);
  const int stage = int(state.range(4));
  const Eigen::Index n = std::min<Eigen::Index>(6, p * (s - 1));
  const Shape d = synthetic(m, p, n, samples);
  id::SubspaceOptions o;
  o.order = n;
  o.block_rows = s;
  if (stage == 5) o.method = id::SubspaceMethod::cva;
  if (stage == 6) o.input_estimator = id::InputEstimator::factor;
  const id::HankelFactor f = id::hankel_factor(d.u, d.y, s, o.factorization, o.cholesky_tolerance);
  const id::SubspaceStep st = id::subspace_step(f, o);
  id::SubspaceResult res;
  res.model.A = st.A;
  res.model.C = st.C;
  for (auto _ : state) {
    switch (stage) {
      case 0:
      case 5:
      case 6:
        benchmark::DoNotOptimize(id::identify_subspace(d.u, d.y, o));
        break;
      case 7: {
        id::InputMatrices bd = id::detail::input_matrices_from_factor(f, st, true, o.rank_tolerance);
        id::detail::add_initial_state(bd, st.A, st.C, o.rank_tolerance,
                                      [&](id::InitialStateAccumulator& acc) { acc.push(d.u, d.y); });
        benchmark::DoNotOptimize(bd.x0.data());
        break;
      }
      case 1:
        benchmark::DoNotOptimize(id::hankel_factor(d.u, d.y, s, o.factorization, o.cholesky_tolerance));
        break;
      case 2:
        benchmark::DoNotOptimize(id::subspace_step(f, o));
        break;
      case 3:
        benchmark::DoNotOptimize(id::estimate_bd_x0(st.A, st.C, d.u, d.y, true, true, o.rank_tolerance));
        break;
      default:
        id::detail::estimate_noise(f, st, res, o.rank_tolerance);
        benchmark::DoNotOptimize(res.model.K);
    }
  }
  const id::SubspaceResult r = id::identify_subspace(d.u, d.y, o);
  if (!(r.spectral_radius < 1.0) || r.order != n) state.SkipWithError("identified model is off");
}
BENCHMARK(BM_Subspace_Shape)
    ->ArgsProduct({{2}, {6}, {15}, {1000, 10000}, {0, 1, 2, 3, 4, 6, 7}})  // 6 outputs, s = 15
    ->Args({2, 6, 10, 4000, 0})                                            // 6 outputs, s = 10
    ->Args({2, 6, 10, 4000, 5})                                            // the same, CVA
    ->Args({2, 6, 15, 1000, 5})                                            // 6 outputs, s = 15, CVA
    ->Args({2, 2, 15, 1024, 0})                                            // CD arm
    ->Args({1, 1, 10, 500, 0})                                             // dryer
    ->Args({1, 1, 10, 512, 0})                                             // robot arm
    ->Args({2, 6, 10, 4000, 6})  // 6 outputs, s = 10, B/D from the factor
    ->Args({2, 2, 15, 1024, 6})  // CD arm, B/D from the factor
    ->Args({1, 1, 10, 500, 6})   // dryer, B/D from the factor
    ->ArgNames({"m", "p", "s", "N", "stage"})
    ->Unit(benchmark::kMillisecond);

// The SVD of the subspace step alone, on the MOESP-weighted matrix `L32 L22^+ L22` of the shapes above:
// Args: m, p, s, N, svd (0 the two-sided Jacobi SVD `detail::svd(g, svd_u)`, 1 `detail::left_svd` +
// `refine_leading_svd`, which the step used before, 2 `detail::gram_spectrum` + `leading_left_svd`, what it
// uses now). All in one run, so their ratios are the speed-ups; the check requires the same leading singular
// values (relative 1e-12).
void BM_Subspace_StepSvd(benchmark::State& state) {
  const Eigen::Index m = state.range(0), p = state.range(1), s = state.range(2), samples = state.range(3);
  const Eigen::Index n = std::min<Eigen::Index>(6, p * (s - 1));
  const Shape d = synthetic(m, p, n, samples);
  const id::HankelFactor f = id::hankel_factor(d.u, d.y, s);
  namespace cd = ctrlkit::detail;
  const Eigen::Index ku = m * s, kw = (m + p) * s, ky = p * s;
  const Eigen::MatrixXd theta = cd::right_divide_lower(
      f.L.bottomLeftCorner(ky, ku + kw), f.L.topLeftCorner(ku + kw, ku + kw), !f.used_qr, 1e-10);
  const Eigen::MatrixXd g = cd::multiply(theta.rightCols(kw), f.L.block(ku, ku, kw, kw));
  const auto leading = [&] { return cd::leading_left_svd(g, cd::gram_spectrum(g), n); };
  const auto refined = [&] {
    cd::LeftSvd x = cd::left_svd(g);
    cd::refine_leading_svd(x, n);
    return x;
  };
  const long kind = state.range(4);
  for (auto _ : state) {
    if (kind == 2)
      benchmark::DoNotOptimize(leading().U.data());
    else if (kind == 1)
      benchmark::DoNotOptimize(refined().U.data());
    else
      benchmark::DoNotOptimize(cd::svd(g, cd::svd_u).U.data());
  }
  const Eigen::VectorXd got = kind == 2 ? leading().values : refined().values;
  const Eigen::VectorXd ref = cd::svd(g).values;
  for (Eigen::Index i = 0; i < n; ++i)
    if (!(std::abs(got(i) - ref(i)) <= 1e-12 * ref(i))) state.SkipWithError("singular values differ");
}
BENCHMARK(BM_Subspace_StepSvd)
    ->ArgsProduct({{2}, {6}, {15}, {1000}, {0, 1, 2}})
    ->ArgsProduct({{2}, {6}, {10}, {4000}, {0, 1, 2}})
    ->ArgsProduct({{2}, {2}, {15}, {1024}, {0, 1, 2}})
    ->ArgsProduct({{1}, {1}, {10}, {500}, {0, 1, 2}})
    ->ArgNames({"m", "p", "s", "N", "svd"})
    ->Unit(benchmark::kMillisecond);

// Data-driven simulation (behavioral::simulate_data_driven): a second-order SISO system, 1000 samples of
// white-noise input, T_ini = 10, τ = 20 / 50 / 100, outputs exact or with noise (0.05, a few % of the
// output's standard deviation). Baseline of the same run: one rank decision of H_L(u_d, y_d) (a pivoted
// QR), which a call needs at least once; the diagnostics used to take one per depth 1..L + 1. Checked
// first: the noise-free prediction equals the system's own future output (relative 1e-8).
struct DataDrivenRecord {
  Eigen::MatrixXd ud, y_exact, y_noisy;
};
const DataDrivenRecord& data_driven_record() {
  static const DataDrivenRecord r = [] {
    DataDrivenRecord d;
    const Eigen::Index T = 1000;
    d.ud.resize(T, 1);
    d.y_exact.resize(T, 1);
    d.y_noisy.resize(T, 1);
    std::uint64_t seed = 1;
    const auto uniform = [&seed] {  // a fixed LCG: the same record on every machine
      seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
      return double(seed >> 11) * 0x1.0p-53 - 0.5;
    };
    double x1 = 0.0, x2 = 0.0;  // y_k = x1, x1' = 1.5 x1 - 0.7 x2 + u, x2' = x1
    for (Eigen::Index k = 0; k < T; ++k) {
      d.ud(k, 0) = uniform();
      d.y_exact(k, 0) = x1;
      d.y_noisy(k, 0) = x1 + 0.1 * uniform();
      const double next = 1.5 * x1 - 0.7 * x2 + d.ud(k, 0);
      x2 = x1;
      x1 = next;
    }
    return d;
  }();
  return r;
}

void BM_DataDriven_Simulate(benchmark::State& state) {
  namespace bh = ctrlkit::identification::behavioral;
  const DataDrivenRecord& d = data_driven_record();
  const Eigen::Index tini = 10, tau = state.range(0), start = 500;
  const Eigen::MatrixXd& y = state.range(1) ? d.y_noisy : d.y_exact;
  const auto call = [&] {
    return bh::simulate_data_driven(d.ud, y, d.ud.middleRows(start, tini), y.middleRows(start, tini),
                                    d.ud.middleRows(start + tini, tau));
  };
  const bh::DataDrivenResult check = call();
  const Eigen::MatrixXd truth = d.y_exact.middleRows(start + tini, tau);
  if (!state.range(1) && !((check.y - truth).norm() <= 1e-8 * truth.norm()))
    state.SkipWithError("the noise-free prediction is off");
  for (auto _ : state) benchmark::DoNotOptimize(call().y.data());
  state.counters["estimated_lag"] = double(check.estimated_lag);
}
BENCHMARK(BM_DataDriven_Simulate)
    ->ArgsProduct({{20, 50, 100}, {0, 1}})
    ->ArgNames({"tau", "noisy"})
    ->Unit(benchmark::kMillisecond);

void BM_DataDriven_BaselineOneRank(benchmark::State& state) {
  namespace bh = ctrlkit::identification::behavioral;
  const DataDrivenRecord& d = data_driven_record();
  const Eigen::Index depth = 10 + state.range(0);
  const Eigen::MatrixXd& y = state.range(1) ? d.y_noisy : d.y_exact;
  for (auto _ : state) benchmark::DoNotOptimize(bh::numerical_rank(bh::trajectory_hankel(d.ud, y, depth)));
}
BENCHMARK(BM_DataDriven_BaselineOneRank)
    ->ArgsProduct({{20, 50, 100}, {0, 1}})
    ->ArgNames({"tau", "noisy"})
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) { return ctrlkit::bench::run(argc, argv); }
