// SPDX-License-Identifier: BSD-3-Clause
#include <cmath>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/autodiff/dual.hpp>
#include <ctrlkit/autodiff/hessian_dual.hpp>
#include <ctrlkit/core/concepts.hpp>
#include <ctrlkit/core/types.hpp>

#include "support/test_support.hpp"

namespace {

using ctrlkit::ad::Dual;
using ctrlkit::ad::HessianDual;
namespace tol = ctrlkit::testing::tol;

static_assert(ctrlkit::Scalar<HessianDual<double, 3>>);
static_assert(ctrlkit::Scalar<HessianDual<Dual<double, 2>, 3>>);
static_assert(HessianDual<double, 5>::hessian_entries == 15);

// Every elementary function and operation HessianDual provides, mixed with constants of both kinds.
template <class S>
S composite(const ctrlkit::Vector<S, 3>& v) {
  using std::atan, std::cos, std::exp, std::log, std::pow, std::sin, std::sqrt;
  const S& x = v(0);
  const S& y = v(1);
  const S& z = v(2);
  S r = x * x * y + sin(x * z) - cos(y) / (1.0 + z * z) + exp(0.3 * y) * log(x + 2.0);
  r += sqrt(x + y + z) * atan(z - x) + pow(y, 2.5) / x - 3.0;
  r -= 2.0 / (y + z);
  r *= 0.5;
  r /= 1.5;
  return -r + (1.0 - x) * z;
}

const ctrlkit::Vector<double, 3> point{0.7, 1.3, -0.4};

// The value, gradient and Hessian of `composite` by nested duals: an independent second-order derivation
// (other propagation rules, the full Hessian with both mixed partials computed separately).
struct NestedReference {
  double value;
  ctrlkit::Vector<double, 3> gradient;
  ctrlkit::Matrix<double, 3, 3> hessian;
};
NestedReference nested_reference() {
  using In = Dual<double, 3>;
  using Out = Dual<In, 3>;
  ctrlkit::Vector<Out, 3> v;
  for (int i = 0; i < 3; ++i) v(i) = Out(In(point(i), i), i);
  const Out f = composite(v);
  NestedReference r{f.value().value(), {}, {}};
  for (int i = 0; i < 3; ++i) {
    r.gradient(i) = f.value().derivative(i);
    for (int j = 0; j < 3; ++j) r.hessian(i, j) = f.derivative(i).derivative(j);
  }
  return r;
}

TEST(HessianDual, CompositeFunctionAgreesWithNestedDuals) {
  using H = HessianDual<double, 3>;
  ctrlkit::Vector<H, 3> v;
  for (int i = 0; i < 3; ++i) v(i) = H(point(i), i);
  const H f = composite(v);
  const NestedReference ref = nested_reference();
  // Same derivatives, other rounding order: a few ulps of O(10) entries, hence tol::exact.
  EXPECT_NEAR(f.value(), ref.value, tol::exact);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(f.derivative(i), ref.gradient(i), tol::exact) << i;
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(f.second_derivative(i, j), ref.hessian(i, j), tol::exact) << i << j;
  }
}

TEST(HessianDual, PolynomialAndQuotientMatchClosedForms) {
  using H = HessianDual<double, 2>;
  const double a = 1.7, b = -0.6;
  const H x(a, 0), y(b, 1);
  const H p = x * x * y;  // ∇ = (2ab, a²), H = [[2b, 2a], [2a, 0]]
  EXPECT_DOUBLE_EQ(p.value(), a * a * b);
  EXPECT_DOUBLE_EQ(p.derivative(0), 2 * a * b);
  EXPECT_DOUBLE_EQ(p.derivative(1), a * a);
  EXPECT_DOUBLE_EQ(p.second_derivative(0, 0), 2 * b);
  EXPECT_DOUBLE_EQ(p.second_derivative(0, 1), 2 * a);
  EXPECT_DOUBLE_EQ(p.second_derivative(1, 0), 2 * a);
  EXPECT_DOUBLE_EQ(p.second_derivative(1, 1), 0.0);
  const H q = y / x;  // ∂²/∂x² = 2 b / a³, ∂²/∂x∂y = −1 / a², ∂²/∂y² = 0
  EXPECT_NEAR(q.second_derivative(0, 0), 2 * b / (a * a * a), tol::exact);
  EXPECT_NEAR(q.second_derivative(0, 1), -1 / (a * a), tol::exact);
  EXPECT_NEAR(q.second_derivative(1, 1), 0.0, tol::exact);
}

TEST(HessianDual, SelfProductIsTheSquare) {
  using H = HessianDual<double, 3>;
  ctrlkit::Vector<H, 3> v;
  for (int i = 0; i < 3; ++i) v(i) = H(point(i), i);
  H s = composite(v);
  const H square = H(s) * H(s);  // two distinct operands
  s *= s;                        // the operand aliases the result
  EXPECT_EQ(s.value(), square.value());
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(s.derivative(i), square.derivative(i));
    for (int j = 0; j < 3; ++j) EXPECT_EQ(s.second_derivative(i, j), square.second_derivative(i, j));
  }
}

TEST(HessianDual, FinitenessLooksAtEveryComponent) {
  using H = HessianDual<double, 2>;
  const H x(0.0, 0);
  EXPECT_TRUE(isfinite(x * x));
  EXPECT_FALSE(isfinite(sqrt(x)));  // value 0, infinite first and second derivatives
}

}  // namespace
