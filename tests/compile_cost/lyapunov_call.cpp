// Compile cost: one call of solve_lyapunov, checked against the closed form.
#include <cmath>
#include <cstdio>

#include <ctrlkit/analysis/lyapunov.hpp>

int main() {
  // A^T X + X A + I = 0 for A = [0 1; -2 -3] has X = [5/4 1/4; 1/4 1/4] (solve the three linear
  // equations in x11, x12, x22 by hand).
  const Eigen::Matrix2d A{{0.0, 1.0}, {-2.0, -3.0}};
  const Eigen::Matrix2d expected{{1.25, 0.25}, {0.25, 0.25}};
  const auto r = ctrlkit::analysis::solve_lyapunov(A, Eigen::Matrix2d::Identity());
  if (r.status != ctrlkit::Status::success) return 1;
  const double error = (r.X - expected).cwiseAbs().maxCoeff();
  std::printf("solve_lyapunov: max |X - closed form| = %.1e\n", error);
  return error < 1e-13 ? 0 : 1;  // a 2x2 Schur solve: a few ulps
}
