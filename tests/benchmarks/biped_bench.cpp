// SPDX-License-Identifier: BSD-3-Clause
// Forward dynamics of the five-link biped: the closed form (Biped5) against the generic AD
// derivations, from its link kinematics (LagrangianSystem<Biped5Energies>) and from its energies T
// and V alone (the route for energies not built from links), and the pieces of each.
// Run: build/release/tests/benchmarks/biped_bench --benchmark_repetitions=5
// --benchmark_report_aggregates_only=true
#include <array>
#include <random>

#include <benchmark/benchmark.h>
#include <Eigen/Core>

#include <benchmarks/fail_on_error_main.hpp>
#include <ctrlkit/autodiff/dual.hpp>
#include <ctrlkit/models/biped5.hpp>
#include <ctrlkit/models/biped5_kinematics.hpp>
#include <ctrlkit/models/first_order.hpp>
#include <ctrlkit/models/lagrangian.hpp>
#include <support/energies_only.hpp>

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

// Sanity check before timing: the result at the first state must be finite and agree with the
// closed form (so that a benchmark can never silently time wrong code).
template <class Derived, class Reference>
bool agrees(benchmark::State& state, const Eigen::MatrixBase<Derived>& value,
            const Eigen::MatrixBase<Reference>& reference) {
  const double err = (value - reference).cwiseAbs().maxCoeff();
  if (!value.allFinite() || !(err <= 1e-9 * (1.0 + reference.cwiseAbs().maxCoeff()))) {
    state.SkipWithError("result is not finite or disagrees with the closed form");
    return false;
  }
  return true;
}

template <class Model>
void forward_dynamics(benchmark::State& state) {
  const Model model;
  const States& s = states();
  if (!agrees(state, ctrlkit::models::forward_dynamics(model, s.q[0], s.qd[0], s.tau[0]),
              ctrlkit::models::forward_dynamics(ctrlkit::models::Biped5{}, s.q[0], s.qd[0], s.tau[0])))
    return;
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
  if (!agrees(state, model.mass_matrix(s.q[0]), ctrlkit::models::Biped5{}.mass_matrix(s.q[0]))) return;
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
  if (!agrees(state, model.bias_forces(s.q[0], s.qd[0]),
              ctrlkit::models::Biped5{}.bias_forces(s.q[0], s.qd[0])))
    return;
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
  const auto jacobian = [&s](const auto& model) {  // f and its Jacobian at the first state, 10 x 11
    Vector<D, 10> x;
    for (int i = 0; i < 5; ++i) x(i) = D(s.q[0](i), i), x(5 + i) = D(s.qd[0](i), 5 + i);
    const Vector<D, 10> f = model.drift(x);
    ctrlkit::Matrix<double, 10, 11> J;
    for (int i = 0; i < 10; ++i) {
      J(i, 10) = f(i).value();
      for (int j = 0; j < 10; ++j) J(i, j) = f(i).derivative(j);
    }
    return J;
  };
  if (!agrees(state, jacobian(sys), jacobian(ctrlkit::models::FirstOrder<ctrlkit::models::Biped5>{}))) return;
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
using FromEnergies =
    ctrlkit::models::LagrangianSystem<ctrlkit::testing::EnergiesOnly<ctrlkit::models::Biped5Energies>>;

void BM_Biped5_ForwardDynamics(benchmark::State& s) { forward_dynamics<Closed>(s); }
void BM_LagrangianBiped5_ForwardDynamics(benchmark::State& s) { forward_dynamics<Generic>(s); }
void BM_LagrangianBiped5FromEnergies_ForwardDynamics(benchmark::State& s) {
  forward_dynamics<FromEnergies>(s);
}
void BM_Biped5_MassMatrix(benchmark::State& s) { mass_matrix<Closed>(s); }
void BM_LagrangianBiped5_MassMatrix(benchmark::State& s) { mass_matrix<Generic>(s); }
void BM_LagrangianBiped5FromEnergies_MassMatrix(benchmark::State& s) { mass_matrix<FromEnergies>(s); }
void BM_Biped5_BiasForces(benchmark::State& s) { bias_forces<Closed>(s); }
void BM_LagrangianBiped5_BiasForces(benchmark::State& s) { bias_forces<Generic>(s); }
void BM_LagrangianBiped5FromEnergies_BiasForces(benchmark::State& s) { bias_forces<FromEnergies>(s); }
void BM_Biped5_DriftJacobian(benchmark::State& s) { drift_jacobian<Closed>(s); }
void BM_LagrangianBiped5_DriftJacobian(benchmark::State& s) { drift_jacobian<Generic>(s); }

BENCHMARK(BM_Biped5_ForwardDynamics);
BENCHMARK(BM_LagrangianBiped5_ForwardDynamics);
BENCHMARK(BM_LagrangianBiped5FromEnergies_ForwardDynamics);
BENCHMARK(BM_Biped5_MassMatrix);
BENCHMARK(BM_LagrangianBiped5_MassMatrix);
BENCHMARK(BM_LagrangianBiped5FromEnergies_MassMatrix);
BENCHMARK(BM_Biped5_BiasForces);
BENCHMARK(BM_LagrangianBiped5_BiasForces);
BENCHMARK(BM_LagrangianBiped5FromEnergies_BiasForces);
BENCHMARK(BM_Biped5_DriftJacobian);
BENCHMARK(BM_LagrangianBiped5_DriftJacobian);

}  // namespace

int main(int argc, char** argv) { return ctrlkit::bench::run(argc, argv); }
