// SPDX-License-Identifier: BSD-3-Clause
// CVODE on the stiff linear stand-in for the paper's closed loop: 5 decoupled copies of
//   e'' + 1000/eps e' + 1000/eps^2 e = 0.1 sin t,  eps = 0.1  (poles about -10 and -9990),
// 10 states, e(0) = 0.2, e'(0) = 0, over 10 s. BDF vs Adams, AD vs difference-quotient Jacobian,
// at the paper's tolerances (rtol 1e-3, atol 1e-6) and at rtol 1e-10 (atol 1e-12).
// Counters: internal steps, RHS evaluations (integrator + Jacobian difference quotients),
// Jacobian evaluations and the max-norm final-state error against the exact (closed-form) solution.

#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Core>

#include <benchmarks/fail_on_error_main.hpp>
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

// Exact solution per copy: e = e_p + C1 exp(l1 t) + C2 exp(l2 t), with the particular solution
// e_p = a sin t + b cos t from (c0 - 1) a - c1 b = 0.1, c1 a + (c0 - 1) b = 0, and the real roots
// l1,2 of l^2 + c1 l + c0 fitted to e(0) = 0.2, e'(0) = 0.
Vector<double, 10> exact_final_state() {
  const double t = 10.0, k = c0 - 1.0;
  const double a = 0.1 * k / (k * k + c1 * c1), b = -0.1 * c1 / (k * k + c1 * c1);
  const double disc = std::sqrt(c1 * c1 - 4.0 * c0);
  const double l1 = 0.5 * (-c1 + disc), l2 = 0.5 * (-c1 - disc);
  // C1 + C2 = 0.2 - b, l1 C1 + l2 C2 = -a.
  const double C1 = (-a - l2 * (0.2 - b)) / (l1 - l2), C2 = (0.2 - b) - C1;
  const double e = a * std::sin(t) + b * std::cos(t) + C1 * std::exp(l1 * t) + C2 * std::exp(l2 * t);
  const double ed =
      a * std::cos(t) - b * std::sin(t) + C1 * l1 * std::exp(l1 * t) + C2 * l2 * std::exp(l2 * t);
  Vector<double, 10> x;
  for (int i = 0; i < 5; ++i) x.segment<2>(2 * i) = Eigen::Vector2d(e, ed);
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
BENCHMARK_CAPTURE(BM_Cvode_StiffLinear, bdf_ad_paper_tol, M::bdf, J::automatic, 1e-3, 1e-6)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Cvode_StiffLinear, bdf_fd_paper_tol, M::bdf, J::finite_difference, 1e-3, 1e-6)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Cvode_StiffLinear, adams_ad_paper_tol, M::adams, J::automatic, 1e-3, 1e-6)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Cvode_StiffLinear, adams_fd_paper_tol, M::adams, J::finite_difference, 1e-3, 1e-6)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Cvode_StiffLinear, bdf_ad_tight_tol, M::bdf, J::automatic, 1e-10, 1e-12)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Cvode_StiffLinear, bdf_fd_tight_tol, M::bdf, J::finite_difference, 1e-10, 1e-12)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Cvode_StiffLinear, adams_ad_tight_tol, M::adams, J::automatic, 1e-10, 1e-12)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Cvode_StiffLinear, adams_fd_tight_tol, M::adams, J::finite_difference, 1e-10, 1e-12)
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
BENCHMARK_CAPTURE(BM_Cvode_ClosedLoop, bdf_ad_paper_tol, 1e-3, 1e-6)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Cvode_ClosedLoop, bdf_ad_tight_tol, 1e-10, 1e-12)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) { return ctrlkit::bench::run(argc, argv); }
