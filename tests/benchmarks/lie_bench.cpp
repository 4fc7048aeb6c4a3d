// SPDX-License-Identifier: BSD-3-Clause
// Decoupling matrix A(x) and b(x) (ctrlkit::ad::decoupling, the controller's hot path) against
// hand-written closed forms of the same quantities, measured in the same run.
//
// Models: Spong's flexible joint (n = 4, r = 4), and the five-link biped as models::FirstOrder<Biped5>
// (n = 10, m = p = 5, r = (2, ..., 2)): x = [q; q'], y = q, q'' = D(q)^-1 (u - H(q, q') - G(q)).
// Run: build/release/tests/benchmarks/lie_bench --benchmark_repetitions=5
// --benchmark_report_aggregates_only=true

// g++ 12 with -O3 -march=native (AVX-512) reports a false -Wmaybe-uninitialized inside Eigen's GEMM
// packing kernels (avx512fintrin.h), reached here through LDLT solves with a matrix right-hand side.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <algorithm>
#include <cmath>

#include <benchmark/benchmark.h>
#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <benchmarks/fail_on_error_main.hpp>
#include <ctrlkit/autodiff.hpp>
#include <ctrlkit/control.hpp>
#include <ctrlkit/models.hpp>

namespace {

using ctrlkit::Matrix;
using ctrlkit::Vector;

// The five-link biped as a first-order system: x = [q; q'], y = q, r = (2, ..., 2).
using BipedModel = ctrlkit::models::FirstOrder<ctrlkit::models::Biped5>;

// Hand-written closed form (the computed-torque path): y = q, so L_f h = q', A = D^-1 B and
// b = L_f^2 h = -D^-1 (H + G), from one evaluation of D(q), H + G (the closed-form biped model) and one
// LDLT factorisation.
struct ClosedForm {
  Eigen::Matrix<double, 5, 5> A;
  Eigen::Matrix<double, 5, 1> b, lf;
};
ClosedForm biped_closed_form(const ctrlkit::models::Biped5& m, const Vector<double, 10>& x) {
  const Vector<double, 5> q = x.head<5>(), qd = x.tail<5>();
  const Eigen::LDLT<Matrix<double, 5, 5>> ldlt(m.mass_matrix(q));
  ClosedForm r;
  r.A = ldlt.solve(Matrix<double, 5, 5>(m.input_map()));
  r.b = -ldlt.solve(m.bias_forces(q, qd));
  r.lf = qd;
  return r;
}

Vector<double, 10> biped_state() {
  Vector<double, 10> x;
  x << 0.3, -0.2, 0.5, 0.1, -0.4, 0.7, -0.3, 0.2, 0.9, -0.6;
  return x;
}

void BM_Decoupling_Biped10(benchmark::State& state) {
  const BipedModel m;
  Vector<double, 10> x = biped_state();
  {  // sanity check before timing: AD against the closed form
    const auto d = ctrlkit::ad::decoupling<2>(m, x);
    const ClosedForm c = biped_closed_form(m.model(), x);
    const double err = std::max((d.A - c.A).cwiseAbs().maxCoeff(), (d.b - c.b).cwiseAbs().maxCoeff());
    if (!d.A.allFinite() || !d.b.allFinite() || !(err <= 1e-9 * (1.0 + c.b.cwiseAbs().maxCoeff()))) {
      state.SkipWithError("decoupling disagrees with the closed form (or is not finite)");
      return;
    }
  }
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.data());
    auto d = ctrlkit::ad::decoupling<2>(m, x);
    benchmark::DoNotOptimize(d.A.data());
    benchmark::DoNotOptimize(d.b.data());
  }
}
BENCHMARK(BM_Decoupling_Biped10);

void BM_ClosedForm_Biped10(benchmark::State& state) {
  const BipedModel m;
  Vector<double, 10> x = biped_state();
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.data());
    auto d = biped_closed_form(m.model(), x);
    benchmark::DoNotOptimize(d.A.data());
    benchmark::DoNotOptimize(d.b.data());
  }
}
BENCHMARK(BM_ClosedForm_Biped10);

// Baseline of the model itself: one drift and one input_matrix evaluation in double.
void BM_ModelEval_Biped10(benchmark::State& state) {
  const BipedModel m;
  Vector<double, 10> x = biped_state();
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.data());
    auto f = m.drift(x);
    auto g = m.input_matrix(x);
    benchmark::DoNotOptimize(f.data());
    benchmark::DoNotOptimize(g.data());
  }
}
BENCHMARK(BM_ModelEval_Biped10);

// All L_f^k h, k <= 2, plus L_g h and L_g L_f h by dual seeding along g (the general, slower path).
void BM_InputLieDerivatives_Biped10(benchmark::State& state) {
  const BipedModel m;
  Vector<double, 10> x = biped_state();
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.data());
    auto d = ctrlkit::ad::input_lie_derivatives<1>(m, x);
    benchmark::DoNotOptimize(d.along[1].data());
  }
}
BENCHMARK(BM_InputLieDerivatives_Biped10);

void BM_Decoupling_FlexibleJoint(benchmark::State& state) {
  const ctrlkit::models::FlexibleJoint robot;
  Vector<double, 4> x(0.6, -0.4, 0.2, 1.1);
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.data());
    auto d = ctrlkit::ad::decoupling<4>(robot, x);
    benchmark::DoNotOptimize(d.A.data());
    benchmark::DoNotOptimize(d.b.data());
  }
}
BENCHMARK(BM_Decoupling_FlexibleJoint);

void BM_ClosedForm_FlexibleJoint(benchmark::State& state) {
  const ctrlkit::models::FlexibleJoint robot;
  Vector<double, 4> x(0.6, -0.4, 0.2, 1.1);
  const auto& p = robot.params();
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.data());
    const double a = p.mass * p.gravity * p.com_distance / p.link_inertia;
    const double b = p.stiffness / p.link_inertia, c = p.stiffness / p.rotor_inertia;
    const double s1 = std::sin(x(0)), c1 = std::cos(x(0));
    const double l2 = -a * s1 - b * (x(0) - x(2));
    const double lf[4] = {x(0), x(1), l2, -a * c1 * x(1) - b * (x(1) - x(3))};
    double bb = a * s1 * x(1) * x(1) - (a * c1 + b) * l2 + b * c * (x(0) - x(2));
    double A = p.stiffness / (p.link_inertia * p.rotor_inertia);
    benchmark::DoNotOptimize(lf);
    benchmark::DoNotOptimize(bb);
    benchmark::DoNotOptimize(A);
  }
}
BENCHMARK(BM_ClosedForm_FlexibleJoint);

}  // namespace

int main(int argc, char** argv) { return ctrlkit::bench::run(argc, argv); }
