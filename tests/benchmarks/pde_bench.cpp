// SPDX-License-Identifier: BSD-3-Clause
// PDE-FIND benchmarks and the Table 1 reproduction of docs/pde-find.md.
//
// Benchmarks (`pde_bench`): the strong form on a KdV field of the paper's size, 512 x 201 on
// x in [-30, 30), t in [0, 20] (the exact two-soliton solution u = 2 (log F)_xx, F = 1 + e^a + e^b +
// ((k1 - k2) / (k1 + k2))^2 e^(a + b), a = k1 x - k1^3 t + a0: generated here, so the program needs no
// data file): finite-difference derivatives + library (degree 2, derivatives to 3: 12 terms), then
// TrainSTRidge; the result is checked (terms u u_x, u_xxx, coefficients within 5 %: measured 0.8 % and
// 3.0 %, the finite-difference truncation error of the narrower soliton) before timing.
// The same on Table 1's Kuramoto-Sivashinsky set (simulated once, 1024 x 251; degree 5 x derivatives to 4,
// 30 terms), by the formed system and by the streamed `identify(field, spec, optimizer)`, and the weak
// form on both sets. `pde_bench --memory formed|streamed|weak` prints the peak memory of one KS fit.
//
// Table 1 (`pde_bench --table1 DIR [--seeds N] [--method weak]`, DIR = the folder of the paper's burgers /
// kdv / schrodinger CSVs, ../shared/reference/pdefind/): identifies each data set on its full grid with no
// noise and with 1 % Gaussian noise (N seeds, default 10) and prints the Markdown rows.
// `pde_bench --simulate [--seeds N] [--1d | --2d | --rd]`: the rows from ctrlkit's solvers (NLS, KS, then
// reaction-diffusion on 256^2 and Navier-Stokes); --1d the 1-D rows alone, --2d the 2-D rows, --rd
// reaction-diffusion alone.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 -O3 -march=native, inside Eigen
// GCC 12 at -O3 reports false -Wrestrict warnings inside std::string (GCC bug 105329) for string
// concatenations and assignments of literals, here from the feature and field names.
#pragma GCC diagnostic ignored "-Wrestrict"

#include <cmath>
#include <complex>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <numbers>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Core>
#include <unsupported/Eigen/FFT>

#include <benchmarks/fail_on_error_main.hpp>
#include <ctrlkit/identification/pde.hpp>
#include <ctrlkit/identification/pde/solvers.hpp>
#include <ctrlkit/identification/pde/solvers_2d.hpp>

namespace {

namespace pde = ctrlkit::identification::pde;
using Truth = std::vector<std::pair<std::string, std::complex<double>>>;

// Linux: the peak resident memory (VmHWM) in MB, and its reset to the current resident memory
// (`/proc/self/clear_refs` "5"), which the function returns (VmRSS). -1 where unavailable.
double proc_status_mb(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key, 0) == 0) return std::stod(line.substr(std::strlen(key))) / 1024.0;  // kB
  return -1.0;
}
double peak_memory_mb() { return proc_status_mb("VmHWM:"); }
double reset_peak_memory_mb() {
  std::ofstream("/proc/self/clear_refs") << "5";
  return proc_status_mb("VmRSS:");
}

// Peak memory of one call of f beyond the memory in use before it (MB), by `reset_peak_memory_mb`.
template <class F>
double peak_memory_of(F&& f) {
  const double rss0 = reset_peak_memory_mb();
  f();
  return peak_memory_mb() - rss0;
}

// The KdV two-soliton (u_t = -6 u u_x - u_xxx) on 512 x 201 nodes.
pde::FieldData kdv_two_soliton() {
  const Eigen::Index nx = 512, nt = 201;
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(nx, -30.0, -30.0 + 60.0 * double(nx - 1) / double(nx));
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(nt, 0.0, 20.0);
  const double k1 = 1.0, k2 = 1.4, a12 = std::pow((k1 - k2) / (k1 + k2), 2);
  Eigen::MatrixXd u(nx, nt);
  for (Eigen::Index j = 0; j < nt; ++j)
    for (Eigen::Index i = 0; i < nx; ++i) {
      const double ea = std::exp(k1 * (x(i) + 20.0) - k1 * k1 * k1 * t(j));
      const double eb = std::exp(k2 * (x(i) + 24.0) - k2 * k2 * k2 * t(j)), eab = a12 * ea * eb;
      const double f = 1.0 + ea + eb + eab, fx = k1 * ea + k2 * eb + (k1 + k2) * eab;
      const double fxx = k1 * k1 * ea + k2 * k2 * eb + (k1 + k2) * (k1 + k2) * eab;
      u(i, j) = 2.0 * (f * fxx - fx * fx) / (f * f);
    }
  return pde::FieldData(x, t, {u});
}

bool kdv_correct(const pde::PdeModel& m) {
  if (m.active_terms() != 2) return false;
  const std::vector<double> e = pde::relative_errors(m, {{"u u_x", -6.0}, {"u_xxx", -1.0}});
  return e[0] < 0.05 && e[1] < 0.05;  // measured 0.8 % and 3.0 %: the FD truncation error at k2 = 1.4
}

void BM_PdeFind_KdvDerivativesAndLibrary(benchmark::State& state) {
  const pde::FieldData u = kdv_two_soliton();
  for (auto _ : state) {
    pde::LinearSystem s = pde::build_linear_system(u, pde::LibrarySpec{});
    benchmark::DoNotOptimize(s.theta.data());
  }
}

void BM_PdeFind_KdvTrainStRidge(benchmark::State& state) {
  const pde::FieldData u = kdv_two_soliton();
  const pde::LinearSystem s = pde::build_linear_system(u, pde::LibrarySpec{});
  if (!kdv_correct(pde::identify(s, pde::TrainStRidge{}))) state.SkipWithError("KdV not identified");
  for (auto _ : state) {
    pde::TrainStRidge::Result r = pde::TrainStRidge{}(s);
    benchmark::DoNotOptimize(r.fit.coefficients.data());
  }
}

void BM_PdeFind_KdvStrongForm(benchmark::State& state) {
  const pde::FieldData u = kdv_two_soliton();
  if (!kdv_correct(pde::identify(pde::build_linear_system(u, pde::LibrarySpec{}), pde::TrainStRidge{})))
    state.SkipWithError("KdV not identified");
  for (auto _ : state) {
    pde::PdeModel m = pde::identify(pde::build_linear_system(u, pde::LibrarySpec{}), pde::TrainStRidge{});
    benchmark::DoNotOptimize(m.coefficients.data());
  }
}

// The same fit without forming Theta (rows evaluated block by block and added to the statistics).
void BM_PdeFind_KdvStrongFormStreamed(benchmark::State& state) {
  const pde::FieldData u = kdv_two_soliton();
  if (!kdv_correct(pde::identify(u, pde::LibrarySpec{}, pde::TrainStRidge{})))
    state.SkipWithError("KdV not identified");
  for (auto _ : state) {
    pde::PdeModel m = pde::identify(u, pde::LibrarySpec{}, pde::TrainStRidge{});
    benchmark::DoNotOptimize(m.coefficients.data());
  }
}

// The weak form (defaults: 1000 windows of 41 x 21 points, p = 8, q = 4) on the same field: the
// weak library (9 terms), its window integrals, then TrainSTRidge.
void BM_PdeFind_KdvWeakForm(benchmark::State& state) {
  const pde::FieldData u = kdv_two_soliton();
  if (!kdv_correct(pde::identify(pde::build_weak_system(u, pde::LibrarySpec{}), pde::TrainStRidge{})))
    state.SkipWithError("KdV not identified by the weak form");
  for (auto _ : state) {
    pde::PdeModel m = pde::identify(pde::build_weak_system(u, pde::LibrarySpec{}), pde::TrainStRidge{});
    benchmark::DoNotOptimize(m.coefficients.data());
  }
}

BENCHMARK(BM_PdeFind_KdvDerivativesAndLibrary)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PdeFind_KdvTrainStRidge)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PdeFind_KdvStrongForm)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PdeFind_KdvStrongFormStreamed)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PdeFind_KdvWeakForm)->Unit(benchmark::kMillisecond);

// ---- The solvers: Table 1's NLS and Kuramoto-Sivashinsky data ----

// NLS u_t = i (0.5 u_xx + |u|^2 u) on Table 1's grid: 512 points of [-5, 5), 501 times of [0, pi]. The
// table gives no initial data; u0 = 2 sech x (the N = 2 soliton, a breather of period pi / 2, so the
// samples cover two periods). Step pi / 5000 (10 per sample): Strang's O(h^2) error is ~1e-5 of |u|.
pde::Simulation nls_table_data() {
  const pde::PeriodicDomain d{-5.0, 10.0, 512};
  const Eigen::VectorXd x = d.nodes();
  Eigen::VectorXcd u0(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) u0(i) = 2.0 / std::cosh(x(i));
  return pde::simulate_nls(d, u0, Eigen::VectorXd::LinSpaced(501, 0.0, std::numbers::pi),
                           std::numbers::pi / 5000.0);
}

// Kuramoto-Sivashinsky u_t = -u u_x - u_xx - u_xxxx on Table 1's grid: 1024 points of [0, 32 pi)
// (the table's "[0, 100]"), 251 times of [0, 100], from Kassam & Trefethen's u0 = cos(x/16)
// (1 + sin(x/16)) (the data of PDE-FIND's kuramoto_sivishinky.mat). Step 0.025 (16 per sample).
pde::Simulation ks_table_data() {
  const pde::PeriodicDomain d{0.0, 32.0 * std::numbers::pi, 1024};
  const Eigen::VectorXd x = d.nodes();
  const Eigen::VectorXd u0 = (x.array() / 16.0).cos() * (1.0 + (x.array() / 16.0).sin());
  return pde::simulate_kuramoto_sivashinsky(d, u0, Eigen::VectorXd::LinSpaced(251, 0.0, 100.0), 0.025);
}

void BM_PdeSolver_NlsSplitStep(benchmark::State& state) {  // 5000 steps of 2 complex FFTs, 512 points
  for (auto _ : state) {
    pde::Simulation s = nls_table_data();
    if (s.status != ctrlkit::Status::success) state.SkipWithError("NLS simulation failed");
    benchmark::DoNotOptimize(s.steps);
  }
}

void BM_PdeSolver_KsEtdrk4(benchmark::State& state) {  // 4000 steps of 4 real FFT pairs, 1024 points
  for (auto _ : state) {
    pde::Simulation s = ks_table_data();
    if (s.status != ctrlkit::Status::success) state.SkipWithError("KS simulation failed");
    benchmark::DoNotOptimize(s.steps);
  }
}

// Baselines of the same run: the FFTs alone that the solvers need (5000 complex 512-point forward +
// inverse pairs for NLS; 4000 steps x 4 nonlinear evaluations = 16 000 real 1024-point pairs for KS).
void BM_PdeSolver_NlsFftFloor(benchmark::State& state) {
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> u(512, 1.0), spec;
  for (auto _ : state) {
    for (int k = 0; k < 5000; ++k) {
      fft.fwd(spec, u);
      fft.inv(u, spec);
    }
    benchmark::DoNotOptimize(u.data());
  }
  // The round trips are the identity (to rounding): otherwise the floor timed something else.
  if (std::abs(u[7] - 1.0) > 1e-9) state.SkipWithError("complex FFT round trip is not the identity");
}

void BM_PdeSolver_KsFftFloor(benchmark::State& state) {
  Eigen::FFT<double> fft;
  fft.SetFlag(Eigen::FFT<double>::HalfSpectrum);
  std::vector<double> u(1024, 1.0);
  std::vector<std::complex<double>> spec;
  for (auto _ : state) {
    for (int k = 0; k < 16000; ++k) {
      fft.fwd(spec, u);
      fft.inv(u, spec, 1024);
    }
    benchmark::DoNotOptimize(u.data());
  }
  if (std::abs(u[7] - 1.0) > 1e-9) state.SkipWithError("real FFT round trip is not the identity");
}

BENCHMARK(BM_PdeSolver_NlsSplitStep)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PdeSolver_NlsFftFloor)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PdeSolver_KsEtdrk4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PdeSolver_KsFftFloor)->Unit(benchmark::kMillisecond);

// ---- The strong and weak form on Table 1's KS data (1024 x 251) ----

// The KS field of `ks_table_data`, simulated once for all KS benchmarks (0.5 s).
const pde::FieldData& ks_field() {
  static const pde::FieldData f = [] {
    pde::Simulation s = ks_table_data();
    if (s.status != ctrlkit::Status::success) throw std::runtime_error("KS simulation failed");
    return *s.field;
  }();
  return f;
}

// Table 1's KS library: degree 5 times derivatives to order 4 (30 terms).
pde::LibrarySpec ks_spec() {
  pde::LibrarySpec spec;
  spec.degree = 5;
  spec.derivative_order = 4;
  return spec;
}

pde::TrainStRidge ks_optimizer() {
  pde::TrainStRidge o;
  o.tolerance_step = 5.0;  // PDE-FIND's d_tol for KS (as the Table 1 row)
  return o;
}

bool ks_correct(const pde::PdeModel& m, double bound) {
  if (m.active_terms() != 3) return false;
  const std::vector<double> e = pde::relative_errors(m, {{"u u_x", -1.0}, {"u_xx", -1.0}, {"u_xxxx", -1.0}});
  for (double v : e)
    if (!(v < bound)) return false;
  return true;
}

// Bytes of a system's arrays (Theta, u_t and the point indices), beyond the field.
double system_bytes(const pde::LinearSystem& s) {
  return double(sizeof(double)) * double(s.theta.size() + s.rhs.size()) +
         double(sizeof(Eigen::Index)) * double(s.x_index.size() + s.t_index.size() + s.y_index.size());
}

void BM_PdeFind_KsDerivativesAndLibrary(benchmark::State& state) {
  const pde::FieldData& u = ks_field();
  double bytes = 0.0;
  for (auto _ : state) {
    pde::LinearSystem s = pde::build_linear_system(u, ks_spec());
    bytes = system_bytes(s);
    benchmark::DoNotOptimize(s.theta.data());
  }
  state.counters["system_MB"] = bytes / 1e6;
}

void BM_PdeFind_KsTrainStRidge(benchmark::State& state) {
  const pde::LinearSystem s = pde::build_linear_system(ks_field(), ks_spec());
  // Measured 0.40-0.79 % (u_xxxx, u_xx, u u_x: the finite-difference truncation error); 2 % bounds them.
  if (!ks_correct(pde::identify(s, ks_optimizer()), 0.02)) state.SkipWithError("KS not identified");
  for (auto _ : state) {
    pde::TrainStRidge::Result r = ks_optimizer()(s);
    benchmark::DoNotOptimize(r.fit.coefficients.data());
  }
}

void BM_PdeFind_KsStrongForm(benchmark::State& state) {
  const pde::FieldData& u = ks_field();
  const pde::LinearSystem s0 = pde::build_linear_system(u, ks_spec());
  if (!ks_correct(pde::identify(s0, ks_optimizer()), 0.02)) state.SkipWithError("KS not identified");
  state.counters["system_MB"] = system_bytes(s0) / 1e6;
  for (auto _ : state) {
    pde::PdeModel m = pde::identify(pde::build_linear_system(u, ks_spec()), ks_optimizer());
    benchmark::DoNotOptimize(m.coefficients.data());
  }
}

// The same fit without forming Theta (`identify(field, spec, optimizer)`: rows evaluated block by block
// of times and added to the training and test statistics at once).
void BM_PdeFind_KsStrongFormStreamed(benchmark::State& state) {
  const pde::FieldData& u = ks_field();
  if (!ks_correct(pde::identify(u, ks_spec(), ks_optimizer()), 0.02))
    state.SkipWithError("KS not identified");
  for (auto _ : state) {
    pde::PdeModel m = pde::identify(u, ks_spec(), ks_optimizer());
    benchmark::DoNotOptimize(m.coefficients.data());
  }
}

// The weak form (default windows: 1000 of 41 x 21 points, p = 8 > 4, q = 4) with the same library.
void BM_PdeFind_KsWeakForm(benchmark::State& state) {
  const pde::FieldData& u = ks_field();
  const pde::LinearSystem s0 = pde::build_weak_system(u, ks_spec());
  if (!ks_correct(pde::identify(s0, ks_optimizer()), 0.02)) state.SkipWithError("KS not identified (weak)");
  state.counters["system_MB"] = system_bytes(s0) / 1e6;
  for (auto _ : state) {
    pde::PdeModel m = pde::identify(pde::build_weak_system(u, ks_spec()), ks_optimizer());
    benchmark::DoNotOptimize(m.coefficients.data());
  }
}

BENCHMARK(BM_PdeFind_KsDerivativesAndLibrary)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PdeFind_KsTrainStRidge)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PdeFind_KsStrongForm)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PdeFind_KsStrongFormStreamed)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PdeFind_KsWeakForm)->Unit(benchmark::kMillisecond);

// ---- Table 1 ----

Eigen::MatrixXd read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::vector<std::vector<double>> rows;
  std::string line, cell;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    rows.emplace_back();
    while (std::getline(ss, cell, ',')) rows.back().push_back(std::stod(cell));
  }
  Eigen::MatrixXd m(Eigen::Index(rows.size()), Eigen::Index(rows[0].size()));
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < rows[i].size(); ++j) m(Eigen::Index(i), Eigen::Index(j)) = rows[i][j];
  return m;
}

struct Row {
  std::string name, form;
  bool complex_field = false;
  pde::LibrarySpec spec;
  Truth truth;
  pde::SystemOptions noisy;  // derivative schemes at 1 % noise (noiseless: finite differences)
  std::string paper;         // the table's errors
  pde::TrainStRidge optimizer{};
  // Complex noise as PDE-FIND's NLS notebook: level / sqrt(2) std(Re u) on Re u, level / sqrt(2) std(Im u)
  // on Im u (complex rms ~ level std); otherwise level times the complex std on each part.
  bool per_part_noise = false;
};

// Gaussian noise of standard deviation level * std(u) (for complex u: the complex std, on each of
// the real and imaginary parts; with `per_part`, level / sqrt(2) times each part's own std).
pde::FieldData with_noise(const Eigen::VectorXd& x, const Eigen::VectorXd& t,
                          const std::vector<Eigen::MatrixXd>& parts, bool complex_field, double level,
                          std::uint64_t seed, bool per_part = false) {
  std::vector<double> var;
  double total = 0.0;
  for (const Eigen::MatrixXd& p : parts) {
    var.push_back((p.array() - p.mean()).square().mean());
    total += var.back();
  }
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> normal;
  std::vector<Eigen::MatrixXd> noisy = parts;
  for (std::size_t c = 0; c < noisy.size(); ++c) {
    const double sigma = per_part ? level / std::sqrt(2.0) * std::sqrt(var[c]) : level * std::sqrt(total);
    for (Eigen::Index k = 0; k < noisy[c].size(); ++k) noisy[c].data()[k] += sigma * normal(gen);
  }
  if (complex_field) return pde::FieldData::complex(x, t, {noisy[0]}, {noisy[1]});
  return pde::FieldData(x, t, {noisy[0]});
}

std::string mean_std(const std::vector<double>& v) {
  const double m = std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
  double s = 0.0;
  for (double e : v) s += (e - m) * (e - m);
  s = v.size() > 1 ? std::sqrt(s / double(v.size() - 1)) : 0.0;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g ± %.2g %%", 100.0 * m, 100.0 * s);
  return buf;
}

void print_table_header(int seeds) {
  std::printf(
      "| PDE | identified (no noise) | error, no noise | error, 1 %% noise (%d seeds) | correct terms | "
      "paper | grid | CPU time per fit (no noise, noise) |\n|---|---|---|---|---|---|---|---|\n",
      seeds);
}

// One row: the fit of the clean field (finite differences) and of `seeds` noisy copies.
void table_row(const Row& row, const Eigen::VectorXd& x, const Eigen::VectorXd& t,
               const std::vector<Eigen::MatrixXd>& parts, int seeds) {
  const auto fit = [&](const pde::FieldData& u, const pde::SystemOptions& opt, double& seconds) {
    const std::clock_t c0 = std::clock();  // CPU time: the reference machine is shared
    pde::PdeModel m = pde::identify(u, row.spec, row.optimizer, opt);  // streamed: no Theta formed
    seconds = double(std::clock() - c0) / CLOCKS_PER_SEC;
    return m;
  };
  double sec0 = 0.0, sec1 = 0.0, s = 0.0;
  const pde::FieldData clean = row.complex_field ? pde::FieldData::complex(x, t, {parts[0]}, {parts[1]})
                                                 : pde::FieldData(x, t, {parts[0]});
  const pde::PdeModel m0 = fit(clean, pde::SystemOptions{}, sec0);
  const std::vector<double> e0 = pde::relative_errors(m0, row.truth);
  std::vector<double> e1;
  int correct = 0;
  for (int k = 0; k < seeds; ++k) {
    const pde::PdeModel m =
        fit(with_noise(x, t, parts, row.complex_field, 0.01, std::uint64_t(k + 1), row.per_part_noise),
            row.noisy, s);
    sec1 += s / double(seeds);
    bool right = m.active_terms() == int(row.truth.size());
    for (const auto& term : row.truth) right = right && m.coefficient(term.first) != 0.0;
    if (right) ++correct;
    for (double e : pde::relative_errors(m, row.truth)) e1.push_back(e);
    std::fprintf(stderr, "%s seed %d: %s\n", row.name.c_str(), k + 1, m.equation(0, 4).c_str());
  }
  std::string equation;  // a '|' (of |u|^2) would end the Markdown table's cell
  for (const char ch : m0.equation(0, 4)) equation += ch == '|' ? std::string("\\|") : std::string(1, ch);
  std::printf("| %s | `%s` | %s | %s | %d / %d | %s | %lld x %lld | %.0f ms, %.0f ms |\n", row.name.c_str(),
              equation.c_str(), mean_std(e0).c_str(), mean_std(e1).c_str(), correct, seeds, row.paper.c_str(),
              static_cast<long long>(x.size()), static_cast<long long>(t.size()), 1e3 * sec0, 1e3 * sec1);
  std::fflush(stdout);
}

int table1(const std::string& dir, int seeds) {
  std::vector<Row> rows(3);
  rows[0] = {"KdV", "u_t = -6 u u_x - u_xxx", false, {}, {{"u u_x", -6.0}, {"u_xxx", -1.0}},
             {},    "1 ± 0.2 %, 7 ± 5 %"};
  rows[0].noisy.space = {pde::DerivativeMethod::polynomial, false, 5, 20};
  rows[0].noisy.time = {pde::DerivativeMethod::polynomial, false, 4, 10};
  rows[1] = {"Burgers", "u_t = -u u_x + 0.1 u_xx",   false, {}, {{"u u_x", -1.0}, {"u_xx", 0.1}},
             {},        "0.15 ± 0.06 %, 0.8 ± 0.6 %"};
  rows[1].noisy.space = {pde::DerivativeMethod::polynomial, false, 6, 12};
  rows[1].noisy.time = {pde::DerivativeMethod::polynomial, false, 6, 10};
  rows[2] = {"Schrödinger",
             "u_t = 0.5 i u_xx - i V u, V = x^2/2",
             true,
             {},
             {{"u_xx", {0.0, 0.5}}, {"V u", {0.0, -1.0}}},
             {},
             "0.25 ± 0.01 %, 10 ± 7 %"};
  rows[2].spec.derivative_order = 2;
  rows[2].noisy.space = {pde::DerivativeMethod::polynomial, false, 5, 20};
  rows[2].noisy.time = {pde::DerivativeMethod::polynomial, false, 4, 10};
  const char* files[3] = {"kdv", "burgers", "schrodinger"};
  print_table_header(seeds);
  for (int r = 0; r < 3; ++r) {
    Row& row = rows[std::size_t(r)];
    const std::string base = dir + "/" + files[r];
    const Eigen::VectorXd x = read_csv(base + "_x.csv").col(0), t = read_csv(base + "_t.csv").col(0);
    std::vector<Eigen::MatrixXd> parts;
    if (row.complex_field) {
      parts = {read_csv(base + "_u_re.csv"), read_csv(base + "_u_im.csv")};
      Eigen::VectorXd v = 0.5 * x.array().square().matrix();
      row.spec.known.push_back({"V", v});
    } else {
      parts = {read_csv(base + "_u.csv")};
    }
    table_row(row, x, t, parts, seeds);
  }
  return 0;
}

int table1_2d(int seeds, bool rd_only = false);

// The NLS and KS rows from ctrlkit's own simulations (`--simulate`), then the 2-D rows.
int table1_simulated(int seeds, bool only_1d) {
  std::vector<Row> rows(2);
  rows[0] = {"NLS", "u_t = 0.5 i u_xx + i |u|^2 u", true, {}, {{"u_xx", {0.0, 0.5}}, {"|u|^2 u", {0.0, 1.0}}},
             {},    "0.05 ± 0.01 %, 3 ± 1 %"};
  // PDE-FIND's NLS library: monomials in u, |u| of degree <= 3 times 1, u_x, u_xx, u_xxx.
  rows[0].spec.degree = 3;
  rows[0].noisy.space = {pde::DerivativeMethod::polynomial, false, 4, 10};  // PDE-FIND's deg 4, width 10
  rows[0].noisy.time = {pde::DerivativeMethod::polynomial, false, 4, 10};
  rows[0].optimizer.tolerance_step = 500.0;  // PDE-FIND's d_tol for NLS
  rows[0].per_part_noise = true;             // PDE-FIND's NLS noise
  rows[1] = {
      "KS", "u_t = -u u_x - u_xx - u_xxxx", false, {}, {{"u u_x", -1.0}, {"u_xx", -1.0}, {"u_xxxx", -1.0}},
      {},   "1.3 ± 1.3 %, 52 ± 1.4 %"};
  rows[1].spec.degree = 5;            // PDE-FIND: P = 5
  rows[1].spec.derivative_order = 4;  // PDE-FIND: D = 5; ctrlkit's derivatives stop at 4
  // PDE-FIND's deg 6, width 20 (both axes) finds a spurious u u_xxx in 8 seeds of 10 here (46 %); a
  // wider, higher-degree x window (12, 40) finds the three terms in all 10 (docs/pde-find.md).
  rows[1].noisy.space = {pde::DerivativeMethod::polynomial, false, 12, 40};
  rows[1].noisy.time = {pde::DerivativeMethod::polynomial, false, 3, 4};
  rows[1].optimizer.tolerance_step = 5.0;  // PDE-FIND's d_tol for KS
  print_table_header(seeds);
  for (int r = 0; r < 2; ++r) {
    const std::clock_t c0 = std::clock();
    const pde::Simulation sim = r == 0 ? nls_table_data() : ks_table_data();
    std::fprintf(stderr, "%s: simulation %s, %lld steps, %.0f ms CPU\n", rows[std::size_t(r)].name.c_str(),
                 std::string(ctrlkit::to_string(sim.status)).c_str(), static_cast<long long>(sim.steps),
                 1e3 * double(std::clock() - c0) / CLOCKS_PER_SEC);
    if (sim.status != ctrlkit::Status::success) return 1;
    const pde::FieldData& f = *sim.field;
    const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(f.x().size, f.x()[0], f.x()[f.x().size - 1]);
    const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(f.t().size, f.t()[0], f.t()[f.t().size - 1]);
    std::vector<Eigen::MatrixXd> parts{f.real(0)};
    if (f.is_complex()) parts.push_back(f.imag(0));
    table_row(rows[std::size_t(r)], x, t, parts, seeds);
  }
  return only_1d ? 0 : table1_2d(seeds);
}

// ---- Table 1, the two 2-D rows (`--simulate`) ----

// The lambda-omega spiral of PDE-FIND's data script: u = tanh(r cos(phi - r)), v = tanh(r sin(phi - r)),
// r, phi the polar coordinates of (x, y), on the periodic box [-10, 10)^2, t in [0, 10].
pde::Simulation2d rd_table_data(Eigen::Index n, Eigen::Index nt) {
  const pde::PeriodicDomain d{-10.0, 20.0, n};
  const Eigen::VectorXd x = d.nodes();
  Eigen::VectorXd u0(n * n), v0(n * n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) {
      const double r = std::hypot(x(i), x(j)), phi = std::atan2(x(j), x(i));
      u0(i + n * j) = std::tanh(r * std::cos(phi - r));
      v0(i + n * j) = std::tanh(r * std::sin(phi - r));
    }
  return pde::simulate_reaction_diffusion(d, d, u0, v0, Eigen::VectorXd::LinSpaced(nt, 0.0, 10.0), 0.025);
}

// Decaying 2-D turbulence at nu = 0.01 on [0, 2 pi)^2 from a smooth random vorticity (modes |k| <= 4,
// amplitude 0.5 / |k|, seed 3), t in [0, 30].
pde::Simulation2d ns_table_data(Eigen::Index n, Eigen::Index nt) {
  const pde::PeriodicDomain d{0.0, 2.0 * std::numbers::pi, n};
  const Eigen::VectorXd x = d.nodes();
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * std::numbers::pi);
  Eigen::VectorXd w0 = Eigen::VectorXd::Zero(n * n);
  for (int kx = -4; kx <= 4; ++kx)
    for (int ky = 0; ky <= 4; ++ky) {
      if ((ky == 0 && kx <= 0) || kx * kx + ky * ky > 16) continue;
      const double a = 0.5 / std::hypot(kx, ky), ph = phase(gen);
      for (Eigen::Index j = 0; j < n; ++j)
        for (Eigen::Index i = 0; i < n; ++i) w0(i + n * j) += a * std::cos(kx * x(i) + ky * x(j) + ph);
    }
  return pde::simulate_vorticity(d, d, 0.01, w0, Eigen::VectorXd::LinSpaced(nt, 0.0, 30.0), 0.025);
}

// The velocity (psi_y, -psi_x), lap psi = -omega, of each sampled vorticity (spectral).
std::pair<Eigen::MatrixXd, Eigen::MatrixXd> velocity(const Eigen::MatrixXd& w, Eigen::Index n,
                                                     double length) {
  Eigen::FFT<double> fft;
  Eigen::MatrixXd u(w.rows(), w.cols()), v(w.rows(), w.cols());
  const auto k = [&](Eigen::Index m) {
    return m == n / 2 ? 0.0 : 2.0 * std::numbers::pi / length * double(m < n / 2 ? m : m - n);
  };
  std::vector<std::complex<double>> line, out;
  for (Eigen::Index c = 0; c < w.cols(); ++c) {
    Eigen::MatrixXcd h =
        Eigen::Map<const Eigen::MatrixXd>(w.col(c).data(), n, n).cast<std::complex<double>>();
    for (int pass = 0; pass < 2; ++pass)  // columns, then rows
      for (Eigen::Index a = 0; a < n; ++a) {
        line.resize(std::size_t(n));
        for (Eigen::Index b = 0; b < n; ++b) line[std::size_t(b)] = pass == 0 ? h(b, a) : h(a, b);
        fft.fwd(out, line);
        for (Eigen::Index b = 0; b < n; ++b) (pass == 0 ? h(b, a) : h(a, b)) = out[std::size_t(b)];
      }
    Eigen::MatrixXcd hu(n, n), hv(n, n);
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i < n; ++i) {
        const double kx = k(i), ky = k(j), k2 = kx * kx + ky * ky;
        const std::complex<double> psi = k2 > 0.0 ? h(i, j) / k2 : 0.0;
        hu(i, j) = std::complex<double>(0.0, ky) * psi;
        hv(i, j) = -std::complex<double>(0.0, kx) * psi;
      }
    for (Eigen::MatrixXcd* g : {&hu, &hv}) {
      for (int pass = 0; pass < 2; ++pass)
        for (Eigen::Index a = 0; a < n; ++a) {
          line.resize(std::size_t(n));
          for (Eigen::Index b = 0; b < n; ++b) line[std::size_t(b)] = pass == 0 ? (*g)(b, a) : (*g)(a, b);
          fft.inv(out, line);
          for (Eigen::Index b = 0; b < n; ++b) (pass == 0 ? (*g)(b, a) : (*g)(a, b)) = out[std::size_t(b)];
        }
    }
    u.col(c) = Eigen::Map<const Eigen::VectorXd>(Eigen::MatrixXd(hu.real()).data(), n * n);
    v.col(c) = Eigen::Map<const Eigen::VectorXd>(Eigen::MatrixXd(hv.real()).data(), n * n);
  }
  return {u, v};
}

// Copies of `parts` with Gaussian noise of level * std of each part (seed).
std::vector<Eigen::MatrixXd> noisy_parts(std::vector<Eigen::MatrixXd> parts, double level,
                                         std::uint64_t seed) {
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> normal;
  for (Eigen::MatrixXd& p : parts) {
    const double sigma = level * std::sqrt((p.array() - p.mean()).square().mean());
    for (Eigen::Index k = 0; k < p.size(); ++k) p.data()[k] += sigma * normal(gen);
  }
  return parts;
}

struct Row2d {
  std::string name, paper, grid;
  pde::LibrarySpec2d spec;
  std::vector<Truth> truth;  // per target
  Eigen::Index samples = 0;
  pde::SystemOptions clean, noisy;
  pde::TrainStRidge optimizer{};
  double level = 0.01;
};

// One 2-D row: `fields` are regressed, `known` (named) enter the library; noise on both.
void table_row_2d(const Row2d& row, const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                  const Eigen::VectorXd& t, const std::vector<Eigen::MatrixXd>& fields,
                  const std::vector<std::string>& names, const std::vector<Eigen::MatrixXd>& known,
                  const std::vector<std::string>& known_names, int seeds) {
  const auto fit = [&](const std::vector<Eigen::MatrixXd>& f, const std::vector<Eigen::MatrixXd>& k,
                       pde::SystemOptions opt, std::uint64_t seed, double& seconds) {
    const std::clock_t c0 = std::clock();
    pde::LibrarySpec2d spec = row.spec;
    for (std::size_t q = 0; q < k.size(); ++q) spec.known.push_back({known_names[q], k[q]});
    opt.samples = row.samples;
    opt.seed = seed;
    const pde::FieldData2d data(x, y, t, f, names);
    const double rss0 = reset_peak_memory_mb();
    pde::PdeModel m = pde::identify(pde::build_linear_system_2d(data, spec, opt), row.optimizer);
    seconds = double(std::clock() - c0) / CLOCKS_PER_SEC;
    std::fprintf(stderr, "%s: fit peak memory beyond the data %.1f MB\n", row.name.c_str(),
                 peak_memory_mb() - rss0);
    return m;
  };
  const auto errors = [&](const pde::PdeModel& m, std::vector<double>& e, bool& right) {
    right = true;
    for (std::size_t c = 0; c < row.truth.size(); ++c) {
      right = right && m.active_terms(int(c)) == int(row.truth[c].size());
      for (const auto& term : row.truth[c]) right = right && m.coefficient(term.first, int(c)) != 0.0;
      for (double v : pde::relative_errors(m, row.truth[c], int(c))) e.push_back(v);
    }
  };
  double sec0 = 0.0, sec1 = 0.0, s = 0.0;
  const pde::PdeModel m0 = fit(fields, known, row.clean, 1, sec0);
  std::vector<double> e0, e1;
  bool right0 = false;
  errors(m0, e0, right0);
  int correct = 0;
  for (int k = 0; k < seeds; ++k) {
    std::vector<Eigen::MatrixXd> all = fields;
    all.insert(all.end(), known.begin(), known.end());
    all = noisy_parts(std::move(all), row.level, std::uint64_t(k + 1));
    const std::vector<Eigen::MatrixXd> f(all.begin(), all.begin() + std::ptrdiff_t(fields.size()));
    const std::vector<Eigen::MatrixXd> kn(all.begin() + std::ptrdiff_t(fields.size()), all.end());
    const pde::PdeModel m = fit(f, kn, row.noisy, std::uint64_t(k + 1), s);
    sec1 += s / double(seeds);
    bool right = false;
    errors(m, e1, right);
    if (right) ++correct;
    for (std::size_t c = 0; c < row.truth.size(); ++c)
      std::fprintf(stderr, "%s seed %d: %s\n", row.name.c_str(), k + 1, m.equation(int(c), 4).c_str());
  }
  std::string equation;
  for (std::size_t c = 0; c < row.truth.size(); ++c) equation += (c ? "`, `" : "") + m0.equation(int(c), 4);
  std::printf("| %s | `%s` | %s%s | %s | %d / %d | %s | %s | %.0f ms, %.0f ms |\n", row.name.c_str(),
              equation.c_str(), mean_std(e0).c_str(), right0 ? "" : " (wrong terms)", mean_std(e1).c_str(),
              correct, seeds, row.paper.c_str(), row.grid.c_str(), 1e3 * sec0, 1e3 * sec1);
  std::fflush(stdout);
}

int table1_2d(int seeds, bool rd_only) {
  const Eigen::Index n_rd = 256, nt_rd = 201, n_ns = 128, nt_ns = 151;
  {
    Row2d row;
    row.name = "Reaction-diffusion";
    row.paper = "0.02 ± 0.01 %, 3.8 ± 2.4 % (0.5 % noise)";
    row.spec.degree = 3;
    row.spec.derivative_order = 2;
    row.truth = {{{"u_xx", 0.1},
                  {"u_yy", 0.1},
                  {"u", 1.0},
                  {"u^3", -1.0},
                  {"u v^2", -1.0},
                  {"u^2 v", 1.0},
                  {"v^3", 1.0}},
                 {{"v_xx", 0.1},
                  {"v_yy", 0.1},
                  {"v", 1.0},
                  {"u^2 v", -1.0},
                  {"v^3", -1.0},
                  {"u^3", -1.0},
                  {"u v^2", -1.0}}};
    row.samples = 20000;
    row.clean.space.method = pde::DerivativeMethod::spectral;
    row.clean.time = {pde::DerivativeMethod::polynomial, false, 6, 6};
    // Chosen on seed 1 among x, y polynomials (4, 8), (6, 10), (8, 12), (8, 16), (10, 16): 11, 7.7, 5.2,
    // 10, 6.8 % (wider windows bias the diffusion up, the reaction down).
    row.noisy.space = {pde::DerivativeMethod::polynomial, false, 8, 12};
    row.noisy.time = {pde::DerivativeMethod::polynomial, false, 4, 5};
    row.level = 0.005;  // the table's reaction-diffusion noise
    const std::clock_t c0 = std::clock();
    const pde::Simulation2d sim = rd_table_data(n_rd, nt_rd);
    std::fprintf(stderr, "RD: simulation %s, %lld steps, %.0f ms CPU\n",
                 std::string(ctrlkit::to_string(sim.status)).c_str(), static_cast<long long>(sim.steps),
                 1e3 * double(std::clock() - c0) / CLOCKS_PER_SEC);
    if (sim.status != ctrlkit::Status::success) return 1;
    char grid[160];
    std::snprintf(grid, sizeof grid, "%lld^2 x %lld on [-10, 10)^2 x [0, 10], %lld points",
                  static_cast<long long>(n_rd), static_cast<long long>(nt_rd),
                  static_cast<long long>(row.samples));
    row.grid = grid;
    table_row_2d(row, sim.x, sim.y, sim.t, sim.components, {"u", "v"}, {}, {}, seeds);
  }
  if (rd_only) return 0;
  {
    Row2d row;
    row.name = "Navier-Stokes (periodic)";
    row.paper = "1 ± 0.2 %, 7 ± 6 % (cylinder wake)";
    row.spec.degree = 2;
    row.spec.derivative_order = 2;
    row.truth = {{{"u w_x", -1.0}, {"v w_y", -1.0}, {"w_xx", 0.01}, {"w_yy", 0.01}}};
    row.samples = 20000;
    row.clean.space.method = pde::DerivativeMethod::spectral;
    row.clean.time = {pde::DerivativeMethod::polynomial, false, 6, 6};
    // Chosen on seeds 1-2: x, y (5, 10) with t (5, 10) drops w_yy (44 %); (6, 10) with t (4, 5) 3.9 %,
    // with t (5, 8) 2.8 %.
    row.noisy.space = {pde::DerivativeMethod::polynomial, false, 6, 10};
    row.noisy.time = {pde::DerivativeMethod::polynomial, false, 5, 8};
    const std::clock_t c0 = std::clock();
    const pde::Simulation2d sim = ns_table_data(n_ns, nt_ns);
    std::fprintf(stderr, "NS: simulation %s, %lld steps, %.0f ms CPU\n",
                 std::string(ctrlkit::to_string(sim.status)).c_str(), static_cast<long long>(sim.steps),
                 1e3 * double(std::clock() - c0) / CLOCKS_PER_SEC);
    if (sim.status != ctrlkit::Status::success) return 1;
    const auto [u, v] = velocity(sim.components[0], n_ns, 2.0 * std::numbers::pi);
    char grid[160];
    std::snprintf(grid, sizeof grid, "%lld^2 x %lld on [0, 2 pi)^2 x [0, 30], %lld points",
                  static_cast<long long>(n_ns), static_cast<long long>(nt_ns),
                  static_cast<long long>(row.samples));
    row.grid = grid;
    table_row_2d(row, sim.x, sim.y, sim.t, sim.components, {"w"}, {u, v}, {"u", "v"}, seeds);
  }
  return 0;
}

// `--table1 DIR --method weak`: the KdV, Burgers and Schrodinger rows by the weak form
// (`build_weak_system`, default windows: 1000 of 41 x 21 points, p = 8, q = 4; TrainSTRidge with
// PDE-FIND's defaults), with no noise and at 1 % noise (seeds 1..N, the strong rows' noise).
int table1_weak(const std::string& dir, int seeds) {
  struct WeakRow {
    const char *name, *file;
    bool complex_field;
    int order;
    Truth truth;
    const char* paper;
  };
  const WeakRow rows[3] = {
      {"KdV", "kdv", false, 3, {{"u u_x", -6.0}, {"u_xxx", -1.0}}, "1 ± 0.2 %, 7 ± 5 %"},
      {"Burgers", "burgers", false, 3, {{"u u_x", -1.0}, {"u_xx", 0.1}}, "0.15 ± 0.06 %, 0.8 ± 0.6 %"},
      {"Schrödinger",
       "schrodinger",
       true,
       2,
       {{"u_xx", {0.0, 0.5}}, {"V u", {0.0, -1.0}}},
       "0.25 ± 0.01 %, 10 ± 7 %"}};
  std::printf(
      "| PDE | identified (weak, 1 %% noise, seed 1) | error, no noise | error, 1 %% noise (%d seeds) | "
      "correct "
      "terms | paper | grid, windows | CPU time per fit |\n|---|---|---|---|---|---|---|---|\n",
      seeds);
  for (const WeakRow& row : rows) {
    const std::string base = dir + "/" + row.file;
    const Eigen::VectorXd x = read_csv(base + "_x.csv").col(0), t = read_csv(base + "_t.csv").col(0);
    std::vector<Eigen::MatrixXd> parts;
    pde::LibrarySpec spec;
    spec.derivative_order = row.order;
    if (row.complex_field) {
      parts = {read_csv(base + "_u_re.csv"), read_csv(base + "_u_im.csv")};
      spec.known.push_back({"V", 0.5 * x.array().square().matrix()});
    } else {
      parts = {read_csv(base + "_u.csv")};
    }
    double seconds = 0.0;
    Eigen::Index windows = 0;
    const auto fit = [&](const pde::FieldData& u) {
      const std::clock_t c0 = std::clock();
      const pde::LinearSystem s = pde::build_weak_system(u, spec);
      pde::PdeModel m = pde::identify(s, pde::TrainStRidge{});
      seconds += double(std::clock() - c0) / CLOCKS_PER_SEC;
      windows = s.points();
      return m;
    };
    const pde::PdeModel m0 = fit(with_noise(x, t, parts, row.complex_field, 0.0, 0));
    const std::vector<double> e0 = pde::relative_errors(m0, row.truth);
    std::vector<double> e1;
    std::string first;
    int correct = 0;
    for (int k = 0; k < seeds; ++k) {
      const pde::PdeModel m = fit(with_noise(x, t, parts, row.complex_field, 0.01, std::uint64_t(k + 1)));
      if (m.active_terms() == int(row.truth.size())) ++correct;
      for (double e : pde::relative_errors(m, row.truth)) e1.push_back(e);
      if (k == 0) first = m.equation(0, 4);
      std::fprintf(stderr, "%s weak seed %d: %s\n", row.name, k + 1, m.equation(0, 4).c_str());
    }
    std::printf("| %s | `%s` | %s | %s | %d / %d | %s | %lld x %lld, %lld | %.1f ms |\n", row.name,
                first.c_str(), mean_std(e0).c_str(), mean_std(e1).c_str(), correct, seeds, row.paper,
                static_cast<long long>(x.size()), static_cast<long long>(t.size()),
                static_cast<long long>(windows), 1e3 * seconds / double(seeds + 1));
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace

// `pde_bench --memory formed|streamed|weak`: the peak memory of one KS fit (Table 1's set, 1024 x 251, the
// library of the KS benchmarks) beyond what the process holds before it (the simulated field), in a fresh
// process so that the fit's allocations are new pages: identify(build_linear_system(...)),
// identify(field, spec, optimizer) or identify(build_weak_system(...)).
int memory(const std::string& mode) {
  const pde::FieldData& u = ks_field();
  pde::PdeModel m;
  const double mb = peak_memory_of([&] {
    if (mode == "formed")
      m = pde::identify(pde::build_linear_system(u, ks_spec()), ks_optimizer());
    else if (mode == "streamed")
      m = pde::identify(u, ks_spec(), ks_optimizer());
    else
      m = pde::identify(pde::build_weak_system(u, ks_spec()), ks_optimizer());
  });
  std::printf("KS %s: peak memory of the fit %.1f MB: %s\n", mode.c_str(), mb, m.equation(0, 4).c_str());
  return ks_correct(m, 0.02) ? 0 : 1;
}

int main(int argc, char** argv) {
  if (argc >= 3 && std::strcmp(argv[1], "--memory") == 0) return memory(argv[2]);
  if (argc >= 3 && std::strcmp(argv[1], "--table1") == 0) {
    int seeds = 10;
    bool weak = false;
    for (int a = 3; a + 1 < argc; ++a) {
      if (std::strcmp(argv[a], "--seeds") == 0) seeds = std::atoi(argv[a + 1]);
      if (std::strcmp(argv[a], "--method") == 0) weak = std::strcmp(argv[a + 1], "weak") == 0;
    }
    return weak ? table1_weak(argv[2], seeds) : table1(argv[2], seeds);
  }
  if (argc >= 2 && std::strcmp(argv[1], "--simulate") == 0) {
    const int seeds = argc >= 4 && std::strcmp(argv[2], "--seeds") == 0 ? std::atoi(argv[3]) : 10;
    if (argc >= 3 && std::strcmp(argv[argc - 1], "--2d") == 0) return table1_2d(seeds);
    if (argc >= 3 && std::strcmp(argv[argc - 1], "--rd") == 0) return table1_2d(seeds, true);
    return table1_simulated(seeds, argc >= 3 && std::strcmp(argv[argc - 1], "--1d") == 0);
  }
  return ctrlkit::bench::run(argc, argv);
}
