// Compile cost: one call of solve_lyapunov.
#include <cstdio>

#include <ctrlkit/analysis/lyapunov.hpp>

int main() {
  const Eigen::Matrix2d A{{0.0, 1.0}, {-2.0, -3.0}};
  const auto r = ctrlkit::analysis::solve_lyapunov(A, Eigen::Matrix2d::Identity());
  std::printf("%s\n", ctrlkit::to_string(r.status).data());
  return r.status == ctrlkit::Status::success ? 0 : 1;
}
