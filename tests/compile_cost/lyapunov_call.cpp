// Compile cost: one call of solve_lyapunov, checked against the closed form.
#include <cmath>

#include <ctrlkit/analysis/lyapunov.hpp>

#include "expect.hpp"

int main() {
  // A^T X + X A + I = 0 for A = [0 1; -2 -3] has X = [5/4 1/4; 1/4 1/4] (solve the three linear
  // equations in x11, x12, x22 by hand).
  const Eigen::Matrix2d A{{0.0, 1.0}, {-2.0, -3.0}};
  const Eigen::Matrix2d expected{{1.25, 0.25}, {0.25, 0.25}};
  const auto r = ctrlkit::analysis::solve_lyapunov(A, Eigen::Matrix2d::Identity());
  if (r.status != ctrlkit::Status::success)
    return compile_cost::assert_fail("solve_lyapunov", "status is not success");
  const double error = (r.X - expected).cwiseAbs().maxCoeff();
  // A 2x2 Schur solve: a few ulps.
  return compile_cost::assert_within("solve_lyapunov, max |X - closed form|", error, 1e-13);
}
