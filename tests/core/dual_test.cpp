// SPDX-License-Identifier: BSD-3-Clause
#include <cmath>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <ctrlkit/autodiff/dual.hpp>
#include <ctrlkit/core/concepts.hpp>

#include "support/test_support.hpp"

namespace {

using ctrlkit::ad::Dual;
namespace tol = ctrlkit::testing::tol;

static_assert(ctrlkit::Scalar<double>);
static_assert(ctrlkit::Scalar<Dual<double>>);
static_assert(ctrlkit::Scalar<Dual<Dual<double>, 2>>);

// A smooth function using every elementary function the Dual supports.
template <class S>
S smooth(const S& x) {
  using std::atan, std::atan2, std::cos, std::exp, std::log, std::pow, std::sin, std::sqrt, std::tan, std::tanh,
      std::abs, std::sinh, std::cosh, std::asin, std::acos;
  return sin(x) * cos(2.0 * x) + tan(0.3 * x) + atan(x) + atan2(x, S(1.5)) + exp(0.2 * x) + log(x + 2.0) +
         sqrt(x + 3.0) + pow(x + 2.0, 1.7) + tanh(x) + abs(x - 5.0) + sinh(0.1 * x) + cosh(0.1 * x) +
         asin(0.2 * x) + acos(0.1 * x) + 1.0 / (x + 4.0) - x / 3.0;
}

double central_difference(double x) {
  const double h = tol::fd_step;
  return (smooth(x + h) - smooth(x - h)) / (2 * h);
}

TEST(Dual, DerivativeOfElementaryFunctionsMatchesCentralDifferences) {
  for (double x : {-0.7, -0.1, 0.3, 1.2, 2.9}) {
    const Dual<double> d = smooth(Dual<double>(x, 0));
    EXPECT_DOUBLE_EQ(d.value(), smooth(x));
    // Central differences at h = 1e-6: truncation ~h^2 f''' ~ 1e-11, rounding ~eps f / h ~ 1e-9.
    EXPECT_NEAR(d.derivative(0), central_difference(x), tol::finite_diff) << "x = " << x;
  }
}

TEST(Dual, ClosedFormDerivativesOfProductQuotientAndAtan2) {
  const double x = 0.7, y = -1.3;
  const Dual<double, 2> X(x, 0), Y(y, 1);
  const auto p = X * Y / (1.0 + X * X);
  // d/dx [xy/(1+x^2)] = y (1 - x^2) / (1 + x^2)^2, d/dy = x / (1 + x^2)
  EXPECT_NEAR(p.derivative(0), y * (1 - x * x) / std::pow(1 + x * x, 2), tol::exact);
  EXPECT_NEAR(p.derivative(1), x / (1 + x * x), tol::exact);
  const auto a = atan2(Y, X);
  EXPECT_NEAR(a.value(), std::atan2(y, x), tol::exact);
  EXPECT_NEAR(a.derivative(0), -y / (x * x + y * y), tol::exact);
  EXPECT_NEAR(a.derivative(1), x / (x * x + y * y), tol::exact);
}

TEST(Dual, NestedDualGivesSecondDerivative) {
  // f(x) = sin(x) x^3: f'' = -sin x x^3 + 6 cos x x^2 + 6 sin x x
  using D2 = Dual<Dual<double>>;
  const double x = 0.9;
  const D2 X(Dual<double>(x, 0), 0);
  const D2 f = sin(X) * X * X * X;
  const double expected = -std::sin(x) * x * x * x + 6 * std::cos(x) * x * x + 6 * std::sin(x) * x;
  EXPECT_NEAR(f.derivative(0).derivative(0), expected, tol::exact);
  EXPECT_NEAR(ctrlkit::ad::scalar_value(f), std::sin(x) * x * x * x, tol::exact);
}

TEST(Dual, WorksInsideEigenLinearAlgebra) {
  // d/dt of the solution of (A + t B) z = c at t = 0 is -A^-1 B A^-1 c.
  Eigen::Matrix3d A, B;
  A << 4, 1, 0, 1, 3, 1, 0, 1, 2;
  B << 1, 0, 2, 0, 1, 0, 2, 0, 1;
  const Eigen::Vector3d c(1, -2, 0.5);
  using D = Dual<double>;
  Eigen::Matrix<D, 3, 3> At = A.cast<D>() + D(0.0, 0) * B.cast<D>();
  const Eigen::Matrix<D, 3, 1> z = At.partialPivLu().solve(c.cast<D>());
  const Eigen::Vector3d z0 = A.partialPivLu().solve(c);
  const Eigen::Vector3d dz = -A.partialPivLu().solve(B * z0);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(z(i).value(), z0(i), tol::exact);
    EXPECT_NEAR(z(i).derivative(0), dz(i), tol::exact);
  }
  // Mixed products with double matrices keep the derivative.
  const Eigen::Matrix<D, 3, 1> w = A * z;
  EXPECT_NEAR(w(0).value(), c(0), tol::exact);
}

TEST(Dual, ComparisonsAndFinitenessLookAtValues) {
  const Dual<double> a(1.0, 0), b(2.0);
  EXPECT_LT(a, b);
  EXPECT_TRUE(a == 1.0);
  EXPECT_TRUE(isfinite(a));
  EXPECT_FALSE(isfinite(a / 0.0));
}

}  // namespace
