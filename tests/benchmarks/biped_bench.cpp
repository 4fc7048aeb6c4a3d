// SPDX-License-Identifier: BSD-3-Clause
// Forward dynamics of the five-link biped: the closed form (Biped5) against the generic AD
// derivation from its energies (LagrangianSystem<Biped5Energies>), and the pieces of each.
// Run: build/release/tests/benchmarks/biped_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <array>
#include <random>

#include <benchmark/benchmark.h>

#include <ctrlkit/autodiff/dual.hpp>
#include <ctrlkit/models/biped5.hpp>
#include <ctrlkit/models/biped5_kinematics.hpp>
#include <ctrlkit/models/first_order.hpp>
#include <ctrlkit/models/lagrangian.hpp>

namespace {

using ctrlkit::Vector;
using Vec5 = Vector<double, 5>;

// A ring of 64 random states, so that branch predictors and caches see varying inputs.
struct States {
  std::array<Vec5, 64> q, qd, tau;
  States() {
    std::mt19937_64 gen(20220101);
    std::uniform_real_distribution<double> a(-0.6, 0.6), v(-2, 2), t(-50, 50);
    for (std::size_t k = 0; k < q.size(); ++k)
      for (int i = 0; i < 5; ++i) q[k](i) = a(gen), qd[k](i) = v(gen), tau[k](i) = t(gen);
  }
};
const States& states() {
  static const States s;
  return s;
}

template <class Model>
void forward_dynamics(benchmark::State& state) {
  const Model model;
  const States& s = states();
  std::size_t k = 0;
  for (auto _ : state) {
    Vec5 qdd = ctrlkit::models::forward_dynamics(model, s.q[k], s.qd[k], s.tau[k]);
    benchmark::DoNotOptimize(qdd);
    k = (k + 1) & 63;
  }
}

template <class Model>
void mass_matrix(benchmark::State& state) {
  const Model model;
  const States& s = states();
  std::size_t k = 0;
  for (auto _ : state) {
    ctrlkit::Matrix<double, 5, 5> M = model.mass_matrix(s.q[k]);
    benchmark::DoNotOptimize(M);
    k = (k + 1) & 63;
  }
}

template <class Model>
void bias_forces(benchmark::State& state) {
  const Model model;
  const States& s = states();
  std::size_t k = 0;
  for (auto _ : state) {
    Vec5 b = model.bias_forces(s.q[k], s.qd[k]);
    benchmark::DoNotOptimize(b);
    k = (k + 1) & 63;
  }
}

// The drift of the first-order form with S = Dual<double, 10> (what a Lie-derivative computation
// evaluates): value and full 10x10 Jacobian in one pass.
template <class Model>
void drift_jacobian(benchmark::State& state) {
  const ctrlkit::models::FirstOrder<Model> sys;
  const States& s = states();
  using D = ctrlkit::ad::Dual<double, 10>;
  std::size_t k = 0;
  for (auto _ : state) {
    Vector<D, 10> x;
    for (int i = 0; i < 5; ++i) x(i) = D(s.q[k](i), i), x(5 + i) = D(s.qd[k](i), 5 + i);
    Vector<D, 10> f = sys.drift(x);
    benchmark::DoNotOptimize(f);
    k = (k + 1) & 63;
  }
}

using Closed = ctrlkit::models::Biped5;
using Generic = ctrlkit::models::LagrangianSystem<ctrlkit::models::Biped5Energies>;

void BM_Biped5_ForwardDynamics(benchmark::State& s) { forward_dynamics<Closed>(s); }
void BM_LagrangianBiped5_ForwardDynamics(benchmark::State& s) { forward_dynamics<Generic>(s); }
void BM_Biped5_MassMatrix(benchmark::State& s) { mass_matrix<Closed>(s); }
void BM_LagrangianBiped5_MassMatrix(benchmark::State& s) { mass_matrix<Generic>(s); }
void BM_Biped5_BiasForces(benchmark::State& s) { bias_forces<Closed>(s); }
void BM_LagrangianBiped5_BiasForces(benchmark::State& s) { bias_forces<Generic>(s); }
void BM_Biped5_DriftJacobian(benchmark::State& s) { drift_jacobian<Closed>(s); }
void BM_LagrangianBiped5_DriftJacobian(benchmark::State& s) { drift_jacobian<Generic>(s); }

BENCHMARK(BM_Biped5_ForwardDynamics);
BENCHMARK(BM_LagrangianBiped5_ForwardDynamics);
BENCHMARK(BM_Biped5_MassMatrix);
BENCHMARK(BM_LagrangianBiped5_MassMatrix);
BENCHMARK(BM_Biped5_BiasForces);
BENCHMARK(BM_LagrangianBiped5_BiasForces);
BENCHMARK(BM_Biped5_DriftJacobian);
BENCHMARK(BM_LagrangianBiped5_DriftJacobian);

}  // namespace

BENCHMARK_MAIN();
