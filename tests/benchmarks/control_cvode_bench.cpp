// SPDX-License-Identifier: BSD-3-Clause
// The paper's biped closed loop (feedback linearization, eps = 0.1, alpha1 = alpha2 = 1000, 0.1 sin t on
// th1'', th_i(0) = 0.2 rad) over 10 s with CVODE BDF at the paper's tolerances (rtol 1e-3, atol 1e-6)
// and at rtol 1e-10 (atol 1e-12), with steps, RHS evaluations and the final-state error against the
// analytic solution as counters; and one controller evaluation: the generic Lie-derivative path
// (FeedbackLinearization) against the computed-torque path (tau = D v + H + G), in the same run.
// Run: build/release/tests/benchmarks/control_cvode_bench --benchmark_repetitions=5
// --benchmark_report_aggregates_only=true

// g++ 12 with -O3 -march=native may report a false -Wmaybe-uninitialized inside Eigen's small fixed-size
// kernels reached through the LU solves of the controller (as in lie_bench).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <algorithm>
#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Core>

#include <benchmarks/fail_on_error_main.hpp>
#include <ctrlkit/control/computed_torque.hpp>
#include <ctrlkit/control/feedback_linearization.hpp>
#include <ctrlkit/control/reference.hpp>
#include <ctrlkit/models/additive_disturbance.hpp>
#include <ctrlkit/models/biped5.hpp>
#include <ctrlkit/models/first_order.hpp>
#include <ctrlkit/simulation/closed_loop.hpp>

namespace {

using namespace ctrlkit;
using Nominal = models::FirstOrder<models::Biped5, models::StateLayout::interleaved>;
using Plant = models::AdditiveDisturbance<Nominal, 1>;
using Reference = control::ConstantReference<5>;
using Controller = control::FeedbackLinearization<2, Nominal, Reference>;

constexpr double alpha1 = 1000, alpha2 = 1000, eps = 0.1, theta0 = 0.2, tf = 10;

/// e(t) of e'' + a e' + b e = c sin t, e(0) = e0, e'(0) = 0 (overdamped), and e'(t).
void exact(double t, double e0, double a, double b, double c, double& e, double& ed) {
  const double det = (b - 1) * (b - 1) + a * a;
  const double P = c * (b - 1) / det, R = -c * a / det;
  const double disc = std::sqrt(a * a - 4 * b);
  const double l1 = (-a + disc) / 2, l2 = (-a - disc) / 2;
  const double C1 = (-P - l2 * (e0 - R)) / (l1 - l2), C2 = (e0 - R) - C1;
  e = P * std::sin(t) + R * std::cos(t) + C1 * std::exp(l1 * t) + C2 * std::exp(l2 * t);
  ed = P * std::cos(t) - R * std::sin(t) + C1 * l1 * std::exp(l1 * t) + C2 * l2 * std::exp(l2 * t);
}

Plant plant() {
  Matrix<double, 10, 1> Q = Matrix<double, 10, 1>::Zero();
  Q(1) = 0.1;
  return Plant(Nominal{}, Q);
}

Controller controller() {
  return Controller(Nominal{}, Eigen::Matrix<int, 5, 1>::Constant(2),
                    control::TrackingGains::uniform(5, Eigen::Vector2d(alpha1, alpha2), eps),
                    Reference(Vector<double, 5>::Zero()));
}

struct SinT {
  Vector<double, 1> operator()(double t) const { return Vector<double, 1>(std::sin(t)); }
};

void closed_loop(benchmark::State& state, double rtol, double atol) {
  const Plant p = plant();
  const Controller u = controller();
  const Vector<double, 10> x0 = Nominal::state(Vector<double, 5>(Vector<double, 5>::Constant(theta0)),
                                               Vector<double, 5>(Vector<double, 5>::Zero()));
  const std::vector<double> ends{0.0, tf};
  simulation::Options o;
  o.rtol = rtol;
  o.atol = atol;
  simulation::ClosedLoopTrajectory<10, 5> r;
  for (auto _ : state) {
    r = simulation::simulate_closed_loop(p, u, SinT{}, x0, ends, o);
    benchmark::DoNotOptimize(r.x.back().data());
  }
  double err = 0;
  for (int i = 0; i < 5; ++i) {
    double e = 0, ed = 0;
    exact(tf, theta0, alpha2 / eps, alpha1 / (eps * eps), i == 0 ? 0.1 : 0.0, e, ed);
    err = std::max({err, std::abs(r.x.back()(2 * i) - e), std::abs(r.x.back()(2 * i + 1) - ed)});
  }
  state.counters["steps"] = static_cast<double>(r.stats.steps);
  state.counters["rhs"] = static_cast<double>(r.stats.rhs_evals);
  state.counters["jac"] = static_cast<double>(r.stats.jacobian_evals);
  state.counters["final_err"] = err;
  if (!r.ok()) state.SkipWithError("integration failed");
}

void BM_BipedClosedLoop10s_Rtol1e3(benchmark::State& state) { closed_loop(state, 1e-3, 1e-6); }
BENCHMARK(BM_BipedClosedLoop10s_Rtol1e3)->Unit(benchmark::kMicrosecond);

void BM_BipedClosedLoop10s_Rtol1e10(benchmark::State& state) { closed_loop(state, 1e-10, 1e-12); }
BENCHMARK(BM_BipedClosedLoop10s_Rtol1e10)->Unit(benchmark::kMicrosecond);

Vector<double, 10> test_state() {
  Vector<double, 10> x;
  x << 0.3, 0.7, -0.2, -0.3, 0.5, 0.2, 0.1, 0.9, -0.4, -0.6;
  return x;
}

control::ComputedTorque<models::Biped5, Reference> computed_torque() {
  return control::ComputedTorque<models::Biped5, Reference>(
      models::Biped5{}, control::TrackingGains::uniform(5, Eigen::Vector2d(alpha1, alpha2), eps),
      Reference(Vector<double, 5>::Zero()));
}

// The two paths compute the same torque (u = A^-1 (v - b) = D v + H + G); checked before timing so
// that neither benchmark can silently time wrong code.
bool paths_agree(benchmark::State& state) {
  const Vector<double, 10> x = test_state();
  Vector<double, 5> q, qd;
  for (int i = 0; i < 5; ++i) q(i) = x(2 * i), qd(i) = x(2 * i + 1);
  const Vector<double, 5> generic = controller()(0.0, x), closed = computed_torque().torque(0.0, q, qd);
  const double err = (generic - closed).cwiseAbs().maxCoeff();
  if (!generic.allFinite() || !(err <= 1e-9 * (1.0 + closed.cwiseAbs().maxCoeff()))) {
    state.SkipWithError("generic and computed-torque controllers disagree (or a result is not finite)");
    return false;
  }
  return true;
}

// One controller evaluation through the generic path: A(x), b(x) by nested AD, LU solve.
void BM_Controller_GenericLie(benchmark::State& state) {
  if (!paths_agree(state)) return;
  const Controller u = controller();
  Vector<double, 10> x = test_state();
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.data());
    const Vector<double, 5> tau = u(0.0, x);
    benchmark::DoNotOptimize(tau.data());
  }
}
BENCHMARK(BM_Controller_GenericLie);

// The same torque through the computed-torque path: tau = D(q) v + H + G.
void BM_Controller_ComputedTorque(benchmark::State& state) {
  if (!paths_agree(state)) return;
  const control::ComputedTorque<models::Biped5, Reference> u = computed_torque();
  const Vector<double, 10> x = test_state();
  Vector<double, 5> q, qd;
  for (int i = 0; i < 5; ++i) q(i) = x(2 * i), qd(i) = x(2 * i + 1);
  for (auto _ : state) {
    benchmark::DoNotOptimize(q.data());
    benchmark::DoNotOptimize(qd.data());
    const Vector<double, 5> tau = u.torque(0.0, q, qd);
    benchmark::DoNotOptimize(tau.data());
  }
}
BENCHMARK(BM_Controller_ComputedTorque);

}  // namespace

int main(int argc, char** argv) { return ctrlkit::bench::run(argc, argv); }
