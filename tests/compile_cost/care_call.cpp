// Compile cost: one continuous algebraic Riccati equation, checked against the scalar closed form.
#include <cmath>

#include <ctrlkit/analysis/riccati.hpp>

#include "expect.hpp"

int main() {
  // a x + x a - x b^2 x / r + q = 0 with a = 1, b = 1, q = 1, r = 1: x = 1 + sqrt(2).
  const Eigen::Matrix<double, 1, 1> one = Eigen::Matrix<double, 1, 1>::Ones();
  const auto s = ctrlkit::analysis::solve_care(one, one, one, one);
  if (s.status != ctrlkit::Status::success)
    return compile_cost::assert_fail("solve_care", "status is not success");
  const double error = std::abs(s.X(0, 0) - (1.0 + std::sqrt(2.0)));
  // A 2x2 Hamiltonian's Schur form: rounding only.
  return compile_cost::assert_within("solve_care, |X - (1 + sqrt 2)|", error, 1e-12);
}
