// Compile cost: one QP solve, checked against the closed form of a box QP with diagonal P.
#include <algorithm>
#include <cmath>

#include <ctrlkit/optimization/qp_solver.hpp>

#include "expect.hpp"

int main() {
  namespace opt = ctrlkit::optimization;
  // min 1/2 sum p_i z_i^2 + q_i z_i subject to -1 <= z_i <= 1: z_i = clip(-q_i / p_i, -1, 1).
  const int n = 6;
  Eigen::VectorXd p(n), q(n);
  for (int i = 0; i < n; ++i) {
    p(i) = 1.0 + i;
    q(i) = 3.0 * std::sin(1.0 + i);
  }
  const Eigen::MatrixXd P = p.asDiagonal();
  const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(n, n);
  const opt::QpResult r =
      opt::solve_qp(P, q, A, Eigen::VectorXd::Constant(n, -1.0), Eigen::VectorXd::Ones(n));
  if (r.status != opt::QpStatus::solved) return compile_cost::assert_fail("solve_qp", "status is not solved");
  double error = 0.0;
  for (int i = 0; i < n; ++i) error = std::max(error, std::abs(r.x(i) - std::clamp(-q(i) / p(i), -1.0, 1.0)));
  // An exact active-set solve: only rounding of a 6x6 diagonal system.
  return compile_cost::assert_within("solve_qp, max |z - closed form|", error, 1e-12);
}
