// SPDX-License-Identifier: BSD-3-Clause
// CVODE on the stiff linear stand-in for the paper's closed loop: 5 decoupled copies of
//   e'' + 1000/eps e' + 1000/eps^2 e = 0.1 sin t,  eps = 0.1  (poles about -10 and -9990),
// 10 states, e(0) = 0.2, e'(0) = 0, over 10 s. BDF vs Adams, AD vs difference-quotient Jacobian,
// at the paper's tolerances (rtol 1e-3, atol 1e-6) and at rtol 1e-10 (atol 1e-12).
// Counters: internal steps, RHS evaluations (integrator + Jacobian difference quotients),
// Jacobian evaluations and the max-norm final-state error against the exact solution.

#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Core>
#include <unsupported/Eigen/MatrixFunctions>

#include <ctrlkit/simulation.hpp>

namespace {

namespace sim = ctrlkit::simulation;
using ctrlkit::Vector;

constexpr double eps = 0.1;
constexpr double c1 = 1000.0 / eps, c0 = 1000.0 / (eps * eps);

struct StiffLinear {
  template <class S>
  Vector<S, 10> operator()(double t, const Vector<S, 10>& x) const {
    using std::sin;
    Vector<S, 10> d;
    for (int i = 0; i < 5; ++i) {
      d(2 * i) = x(2 * i + 1);
      d(2 * i + 1) = 0.1 * sin(t) - c1 * x(2 * i + 1) - c0 * x(2 * i);
    }
    return d;
  }
};

Vector<double, 10> initial_state() {
  Vector<double, 10> x0 = Vector<double, 10>::Zero();
  for (int i = 0; i < 5; ++i) x0(2 * i) = 0.2;
  return x0;
}

// Exact final state: [e, e', s, c] with s = sin t, c = cos t is linear, so it is exp(Z 10) z0.
Vector<double, 10> exact_final_state() {
  Eigen::Matrix4d Z = Eigen::Matrix4d::Zero();
  Z(0, 1) = 1.0;
  Z(1, 0) = -c0;
  Z(1, 1) = -c1;
  Z(1, 2) = 0.1;
  Z(2, 3) = 1.0;
  Z(3, 2) = -1.0;
  const Eigen::Vector4d z = (Z * 10.0).exp() * Eigen::Vector4d(0.2, 0.0, 0.0, 1.0);
  Vector<double, 10> x;
  for (int i = 0; i < 5; ++i) x.segment<2>(2 * i) = z.head<2>();
  return x;
}

void run(benchmark::State& state, sim::Method method, sim::Jacobian jacobian, double rtol, double atol) {
  sim::Options o;
  o.method = method;
  o.jacobian = jacobian;
  o.rtol = rtol;
  o.atol = atol;
  o.max_steps = 1000000;
  const std::vector<double> grid{0.0, 10.0};
  const Vector<double, 10> x0 = initial_state();
  const Vector<double, 10> exact = exact_final_state();
  sim::Trajectory<10> r;
  for (auto _ : state) {
    r = sim::integrate(StiffLinear{}, x0, grid, o);
    benchmark::DoNotOptimize(r.x.back().data());
  }
  if (!r.ok()) state.SkipWithError(r.message.c_str());
  state.counters["steps"] = static_cast<double>(r.stats.steps);
  state.counters["rhs"] = static_cast<double>(r.stats.rhs_evals + r.stats.rhs_evals_jacobian);
  state.counters["jac"] = static_cast<double>(r.stats.jacobian_evals);
  state.counters["err"] = (r.x.back() - exact).cwiseAbs().maxCoeff();
}

void BM_Cvode_StiffLinear(benchmark::State& state, sim::Method m, sim::Jacobian j, double rtol, double atol) {
  run(state, m, j, rtol, atol);
}

using M = sim::Method;
using J = sim::Jacobian;
BENCHMARK_CAPTURE(BM_Cvode_StiffLinear, bdf_ad_rtol1e - 3, M::bdf, J::automatic, 1e-3, 1e-6)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Cvode_StiffLinear, bdf_fd_rtol1e - 3, M::bdf, J::finite_difference, 1e-3, 1e-6)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Cvode_StiffLinear, adams_ad_rtol1e - 3, M::adams, J::automatic, 1e-3, 1e-6)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Cvode_StiffLinear, adams_fd_rtol1e - 3, M::adams, J::finite_difference, 1e-3, 1e-6)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Cvode_StiffLinear, bdf_ad_rtol1e - 10, M::bdf, J::automatic, 1e-10, 1e-12)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Cvode_StiffLinear, bdf_fd_rtol1e - 10, M::bdf, J::finite_difference, 1e-10, 1e-12)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Cvode_StiffLinear, adams_ad_rtol1e - 10, M::adams, J::automatic, 1e-10, 1e-12)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Cvode_StiffLinear, adams_fd_rtol1e - 10, M::adams, J::finite_difference, 1e-10, 1e-12)
    ->Unit(benchmark::kMicrosecond);

// The same system through the closed-loop API: e'' = u + 0.1 sin t with u = -c0 e - c1 e' (the
// structure of the paper's loop: plant, controller, disturbance), BDF + AD at the paper's tolerances.
struct DoubleIntegrators {
  static constexpr int state_dim = 10, input_dim = 5, disturbance_dim = 1;
  template <class S>
  Vector<S, 10> drift(const Vector<S, 10>& x) const {
    Vector<S, 10> d;
    for (int i = 0; i < 5; ++i) {
      d(2 * i) = x(2 * i + 1);
      d(2 * i + 1) = S(0.0);
    }
    return d;
  }
  template <class S>
  ctrlkit::Matrix<S, 10, 5> input_matrix(const Vector<S, 10>& /*x*/) const {
    ctrlkit::Matrix<S, 10, 5> g = ctrlkit::Matrix<S, 10, 5>::Zero();
    for (int i = 0; i < 5; ++i) g(2 * i + 1, i) = S(1.0);
    return g;
  }
  template <class S>
  ctrlkit::Matrix<S, 10, 1> disturbance_matrix(const Vector<S, 10>& /*x*/) const {
    ctrlkit::Matrix<S, 10, 1> q = ctrlkit::Matrix<S, 10, 1>::Zero();
    for (int i = 0; i < 5; ++i) q(2 * i + 1) = S(0.1);
    return q;
  }
};

struct PdController {
  template <class S>
  Vector<S, 5> operator()(double /*t*/, const Vector<S, 10>& x) const {
    Vector<S, 5> u;
    for (int i = 0; i < 5; ++i) u(i) = -c0 * x(2 * i) - c1 * x(2 * i + 1);
    return u;
  }
};

void BM_Cvode_ClosedLoop(benchmark::State& state, double rtol, double atol) {
  sim::Options o;
  o.rtol = rtol;
  o.atol = atol;
  const auto w = [](double t) { return Vector<double, 1>(std::sin(t)); };
  const std::vector<double> grid{0.0, 10.0};
  const Vector<double, 10> exact = exact_final_state();
  sim::ClosedLoopTrajectory<10, 5> r;
  for (auto _ : state) {
    r = sim::simulate_closed_loop(DoubleIntegrators{}, PdController{}, w, initial_state(), grid, o);
    benchmark::DoNotOptimize(r.x.back().data());
  }
  if (!r.ok()) state.SkipWithError(r.message.c_str());
  state.counters["steps"] = static_cast<double>(r.stats.steps);
  state.counters["rhs"] = static_cast<double>(r.stats.rhs_evals + r.stats.rhs_evals_jacobian);
  state.counters["jac"] = static_cast<double>(r.stats.jacobian_evals);
  state.counters["err"] = (r.x.back() - exact).cwiseAbs().maxCoeff();
}
BENCHMARK_CAPTURE(BM_Cvode_ClosedLoop, bdf_ad_rtol1e - 3, 1e-3, 1e-6)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Cvode_ClosedLoop, bdf_ad_rtol1e - 10, 1e-10, 1e-12)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
