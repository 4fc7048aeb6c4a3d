// Compile cost: one call of identify_subspace.
#include <cstdio>

#include <ctrlkit/identification/subspace/identify.hpp>

int main() {
  Eigen::MatrixXd u = Eigen::MatrixXd::Random(400, 1), y(400, 1);
  double x = 0.0;
  for (Eigen::Index k = 0; k < u.rows(); ++k) {
    y(k, 0) = x;
    x = 0.9 * x + u(k, 0);
  }
  const auto r = ctrlkit::identification::identify_subspace(u, y);
  std::printf("n = %ld\n", static_cast<long>(r.model.states()));
  return r.model.states() == 1 ? 0 : 1;
}
