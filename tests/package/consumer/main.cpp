// A user's smallest program: differentiate a function through ctrlkit's AD scalar.
#include <cmath>
#include <cstdio>

#include <ctrlkit/autodiff.hpp>
#include <ctrlkit/core.hpp>

int main() {
  using ctrlkit::ad::Dual;
  const Dual<double> x(0.5, 0);
  const Dual<double> y = sin(x) * x;  // d/dx = cos x * x + sin x
  const double expected = std::cos(0.5) * 0.5 + std::sin(0.5);
  std::printf("d/dx (x sin x) at 0.5 = %.15f (expected %.15f)\n", y.derivative(0), expected);
  return std::abs(y.derivative(0) - expected) < 1e-14 ? 0 : 1;
}
