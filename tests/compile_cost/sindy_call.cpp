// Compile cost: one SINDy fit with a polynomial library.
#include <cmath>
#include <cstdio>

#include <ctrlkit/identification/sindy/fit.hpp>
#include <ctrlkit/identification/sindy/polynomial_library.hpp>

int main() {
  const int n = 200;
  Eigen::MatrixXd z(n, 1), dx(n, 1);
  for (int k = 0; k < n; ++k) {
    z(k, 0) = std::exp(-0.01 * k);
    dx(k, 0) = -2.0 * z(k, 0);
  }
  const auto r = ctrlkit::identification::sindy::fit(ctrlkit::identification::sindy::polynomial_library(1), z, dx);
  std::printf("%s\n", ctrlkit::to_string(r.optimizer.status).data());
  return r.optimizer.status == ctrlkit::Status::success ? 0 : 1;
}
