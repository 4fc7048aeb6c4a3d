// SPDX-License-Identifier: BSD-3-Clause
// Decoupling matrix A(x) and b(x) (ctrlkit::ad::decoupling, the controller's hot path) against
// hand-written closed forms of the same quantities, measured in the same run.
//
// Models: Spong's flexible joint (n = 4, r = 4), and a benchmark-local 5-dof mechanical model of
// biped-like cost (n = 10, m = p = 5, r = (2, ..., 2)): x = [q; q'], y = q,
// q'' = D(q)^-1 (u - H(q, q') - G(q)) with a dense configuration-dependent D solved by LDLT.
// Run: build/release/tests/benchmarks/lie_bench --benchmark_repetitions=5
// --benchmark_report_aggregates_only=true

// g++ 12 with -O3 -march=native (AVX-512) reports a false -Wmaybe-uninitialized inside Eigen's GEMM
// packing kernels (avx512fintrin.h), reached here through LDLT solves with a matrix right-hand side.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <cmath>

#include <benchmark/benchmark.h>
#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <ctrlkit/autodiff.hpp>
#include <ctrlkit/control.hpp>
#include <ctrlkit/models.hpp>

namespace {

using ctrlkit::Matrix;
using ctrlkit::Vector;

// A 5-link chain: D_ij = c_ij cos(q_i - q_j) (+ rotor inertia on the diagonal), H_i = sum_j c_ij
// sin(q_i - q_j) q_j'^2, G_i = g_i sin(q_i), B = I. c is symmetric with a dominant diagonal, so D is
// positive definite for every q.
struct ChainModel {
  static constexpr int dof = 5, state_dim = 10, input_dim = 5, output_dim = 5;
  Eigen::Matrix<double, 5, 5> c;
  Eigen::Matrix<double, 5, 1> grav, rotor;
  ChainModel() {
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j) c(i, j) = 0.4 / (1.0 + std::abs(i - j)) + (i == j ? 0.6 + 0.1 * i : 0.0);
    for (int i = 0; i < 5; ++i) grav(i) = 9.81 * (2.5 - 0.4 * i), rotor(i) = 0.05;
  }
  // D(q) and H + G, shared by drift and input_matrix.
  template <class S>
  void dynamics(const Vector<S, 10>& x, Matrix<S, 5, 5>& D, Vector<S, 5>& hg) const {
    using ctrlkit::math::cos, ctrlkit::math::sin;
    Vector<S, 5> s, co;
    for (int i = 0; i < 5; ++i) s(i) = sin(x(i)), co(i) = cos(x(i));
    for (int i = 0; i < 5; ++i) {
      D(i, i) = c(i, i) + rotor(i);
      hg(i) = grav(i) * s(i);
      for (int j = 0; j < 5; ++j) {
        if (j == i) continue;
        const S cij = co(i) * co(j) + s(i) * s(j), sij = s(i) * co(j) - co(i) * s(j);
        if (j > i) D(i, j) = D(j, i) = c(i, j) * cij;
        hg(i) += c(i, j) * sij * x(5 + j) * x(5 + j);
      }
    }
  }
  template <class S>
  Vector<S, 10> drift(const Vector<S, 10>& x) const {
    Matrix<S, 5, 5> D;
    Vector<S, 5> hg;
    dynamics(x, D, hg);
    Vector<S, 10> f;
    f.template head<5>() = x.template tail<5>();
    f.template tail<5>() = -D.ldlt().solve(hg);
    return f;
  }
  template <class S>
  Matrix<S, 10, 5> input_matrix(const Vector<S, 10>& x) const {
    Matrix<S, 5, 5> D;
    Vector<S, 5> hg;
    dynamics(x, D, hg);
    Matrix<S, 10, 5> g = Matrix<S, 10, 5>::Zero();
    g.template bottomRows<5>() = D.ldlt().solve(Matrix<S, 5, 5>::Identity());
    return g;
  }
  template <class S>
  Vector<S, 5> output(const Vector<S, 10>& x) const {
    return x.template head<5>();
  }
};

// Hand-written closed form: y = q, so L_f h = q', A = D^-1 B and b = L_f^2 h = -D^-1 (H + G), from one
// evaluation of D, H + G and one LDLT factorisation.
struct ClosedForm {
  Eigen::Matrix<double, 5, 5> A;
  Eigen::Matrix<double, 5, 1> b, lf;
};
ClosedForm chain_closed_form(const ChainModel& m, const Vector<double, 10>& x) {
  Matrix<double, 5, 5> D;
  Vector<double, 5> hg;
  m.dynamics(x, D, hg);
  const Eigen::LDLT<Matrix<double, 5, 5>> ldlt(D);
  ClosedForm r;
  r.A = ldlt.solve(Matrix<double, 5, 5>::Identity());
  r.b = -ldlt.solve(hg);
  r.lf = x.tail<5>();
  return r;
}

Vector<double, 10> chain_state() {
  Vector<double, 10> x;
  x << 0.3, -0.2, 0.5, 0.1, -0.4, 0.7, -0.3, 0.2, 0.9, -0.6;
  return x;
}

void BM_Decoupling_Chain10(benchmark::State& state) {
  const ChainModel m;
  Vector<double, 10> x = chain_state();
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.data());
    auto d = ctrlkit::ad::decoupling<2>(m, x);
    benchmark::DoNotOptimize(d.A.data());
    benchmark::DoNotOptimize(d.b.data());
  }
}
BENCHMARK(BM_Decoupling_Chain10);

void BM_ClosedForm_Chain10(benchmark::State& state) {
  const ChainModel m;
  Vector<double, 10> x = chain_state();
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.data());
    auto d = chain_closed_form(m, x);
    benchmark::DoNotOptimize(d.A.data());
    benchmark::DoNotOptimize(d.b.data());
  }
}
BENCHMARK(BM_ClosedForm_Chain10);

// Baseline of the model itself: one drift and one input_matrix evaluation in double.
void BM_ModelEval_Chain10(benchmark::State& state) {
  const ChainModel m;
  Vector<double, 10> x = chain_state();
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.data());
    auto f = m.drift(x);
    auto g = m.input_matrix(x);
    benchmark::DoNotOptimize(f.data());
    benchmark::DoNotOptimize(g.data());
  }
}
BENCHMARK(BM_ModelEval_Chain10);

// All L_f^k h, k <= 2, plus L_g h and L_g L_f h by dual seeding along g (the general, slower path).
void BM_InputLieDerivatives_Chain10(benchmark::State& state) {
  const ChainModel m;
  Vector<double, 10> x = chain_state();
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.data());
    auto d = ctrlkit::ad::input_lie_derivatives<1>(m, x);
    benchmark::DoNotOptimize(d.along[1].data());
  }
}
BENCHMARK(BM_InputLieDerivatives_Chain10);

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

BENCHMARK_MAIN();
