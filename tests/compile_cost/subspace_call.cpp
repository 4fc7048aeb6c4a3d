// Compile cost: one call of identify_subspace, checked against the system that made the data.
#include <cmath>

#include <ctrlkit/identification/subspace/identify.hpp>

#include "expect.hpp"

int main() {
  // y_k = x_k, x_{k+1} = 0.9 x_k + u_k, noise-free, with a random (persistently exciting) input: the
  // identified model must be first order with its pole at 0.9.
  Eigen::MatrixXd u = Eigen::MatrixXd::Random(400, 1), y(400, 1);
  double x = 0.0;
  for (Eigen::Index k = 0; k < u.rows(); ++k) {
    y(k, 0) = x;
    x = 0.9 * x + u(k, 0);
  }
  const auto r = ctrlkit::identification::subspace::identify_subspace(u, y);
  if (r.model.states() != 1) return compile_cost::assert_fail("identify_subspace", "order is not 1");
  const double pole = r.model.A(0, 0);
  // Exact data: rounding in the SVDs only.
  return compile_cost::assert_within("identify_subspace, |pole - 0.9|", std::abs(pole - 0.9), 1e-8);
}
