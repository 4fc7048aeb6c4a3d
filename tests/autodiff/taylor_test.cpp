// SPDX-License-Identifier: BSD-3-Clause
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <ctrlkit/autodiff/dual.hpp>
#include <ctrlkit/autodiff/taylor.hpp>
#include <ctrlkit/core/concepts.hpp>

#include "support/test_support.hpp"

namespace {

using ctrlkit::ad::Dual;
using ctrlkit::ad::Taylor;
namespace tol = ctrlkit::testing::tol;

constexpr int K = 7;
using T7 = Taylor<double, K>;

static_assert(ctrlkit::Scalar<T7>);
static_assert(ctrlkit::Scalar<Taylor<Dual<double, 3>, 2>>);
static_assert(ctrlkit::Scalar<Dual<Taylor<double, 2>, 2>>);

double factorial(int k) { return k <= 1 ? 1.0 : k * factorial(k - 1); }

// t -> a0 + t: the coefficients of F(a0 + t) are F^(k)(a0) / k!.
T7 shifted(double a0) { return T7::variable(a0); }

// Expect c_k == expected(k) for k = 0..K. Series coefficients are O(1) here; the recurrences add a few
// roundings per order, so tol::exact (1e-13) holds with margin scaled by max(1, |expected|).
template <class F>
void expect_series(const T7& c, F expected, const char* what) {
  for (int k = 0; k <= K; ++k) {
    const double e = expected(k);
    EXPECT_NEAR(c[k], e, tol::exact * std::max(1.0, std::abs(e))) << what << ", coefficient " << k;
  }
}

TEST(Taylor, ArithmeticMatchesPolynomialAlgebra) {
  const T7 t = T7::variable(0.0);
  expect_series((1.0 + t) * (1.0 + t), [](int k) { return k == 0   ? 1.0
                                                          : k == 1 ? 2.0
                                                          : k == 2 ? 1.0
                                                                   : 0.0; },
                "(1+t)^2");
  expect_series(
      1.0 / (1.0 - t), [](int) { return 1.0; }, "1/(1-t)");
  expect_series((2.0 * t + 3.0) - (t - 1.0), [](int k) { return k == 0   ? 4.0
                                                                : k == 1 ? 1.0
                                                                         : 0.0; },
                "linear");
  T7 a = 1.0 + t;
  a *= a;  // self-multiplication aliases
  expect_series(
      a / (1.0 + t), [](int k) { return k <= 1 ? 1.0 : 0.0; }, "(1+t)^2/(1+t)");
  EXPECT_DOUBLE_EQ(T7::variable(0.5, 2.0).derivative(1), 2.0);
  EXPECT_DOUBLE_EQ((t * t * t).derivative(3), 6.0);
}

TEST(Taylor, SinCosExpLogMatchClosedFormSeries) {
  const double a0 = 0.7;
  const double pi = std::numbers::pi;
  expect_series(
      sin(shifted(a0)), [&](int k) { return std::sin(a0 + k * pi / 2) / factorial(k); }, "sin");
  expect_series(
      cos(shifted(a0)), [&](int k) { return std::cos(a0 + k * pi / 2) / factorial(k); }, "cos");
  expect_series(
      exp(shifted(a0)), [&](int k) { return std::exp(a0) / factorial(k); }, "exp");
  expect_series(
      log(shifted(a0)),
      [&](int k) { return k == 0 ? std::log(a0) : std::pow(-1.0, k + 1) / (k * std::pow(a0, k)); }, "log");
  expect_series(
      sinh(shifted(a0)), [&](int k) { return (k % 2 ? std::cosh(a0) : std::sinh(a0)) / factorial(k); },
      "sinh");
  expect_series(
      cosh(shifted(a0)), [&](int k) { return (k % 2 ? std::sinh(a0) : std::cosh(a0)) / factorial(k); },
      "cosh");
}

// Generalised binomial coefficient p (p-1) ... (p-k+1) / k!.
double binomial(double p, int k) {
  double r = 1.0;
  for (int j = 0; j < k; ++j) r *= (p - j) / (j + 1);
  return r;
}

TEST(Taylor, SqrtAndPowMatchTheBinomialSeries) {
  const double a0 = 1.7;
  expect_series(
      sqrt(shifted(a0)), [&](int k) { return binomial(0.5, k) * std::pow(a0, 0.5 - k); }, "sqrt");
  expect_series(
      pow(shifted(a0), 2.3), [&](int k) { return binomial(2.3, k) * std::pow(a0, 2.3 - k); }, "pow(a, 2.3)");
  expect_series(
      pow(shifted(a0), -1.5), [&](int k) { return binomial(-1.5, k) * std::pow(a0, -1.5 - k); },
      "pow(a, -1.5)");
  // Integer exponents at a_0 = 0, where the recurrence would divide by zero: t^3.
  expect_series(
      pow(shifted(0.0), 3), [](int k) { return k == 3 ? 1.0 : 0.0; }, "pow(t, 3)");
  // 2^t = exp(t ln 2); x^y with Taylor exponent: (1.5 + t)^(2 + 0 t) is the binomial series.
  expect_series(
      pow(2.0, shifted(0.0)), [](int k) { return std::pow(std::log(2.0), k) / factorial(k); }, "2^t");
  expect_series(
      pow(shifted(a0), T7(2.0)), [&](int k) { return binomial(2.0, k) * std::pow(a0, 2.0 - k); },
      "pow(a, T(2))");
}

TEST(Taylor, TanTanhAtanMatchMaclaurinSeries) {
  // tan t = t + t^3/3 + 2 t^5/15 + 17 t^7/315; tanh alternates signs; atan t = t - t^3/3 + t^5/5 - t^7/7.
  const double tan_c[] = {0, 1, 0, 1.0 / 3, 0, 2.0 / 15, 0, 17.0 / 315};
  const double tanh_c[] = {0, 1, 0, -1.0 / 3, 0, 2.0 / 15, 0, -17.0 / 315};
  const double atan_c[] = {0, 1, 0, -1.0 / 3, 0, 1.0 / 5, 0, -1.0 / 7};
  const double asin_c[] = {0, 1, 0, 1.0 / 6, 0, 3.0 / 40, 0, 5.0 / 112};
  expect_series(
      tan(shifted(0.0)), [&](int k) { return tan_c[k]; }, "tan");
  expect_series(
      tanh(shifted(0.0)), [&](int k) { return tanh_c[k]; }, "tanh");
  expect_series(
      atan(shifted(0.0)), [&](int k) { return atan_c[k]; }, "atan");
  expect_series(
      asin(shifted(0.0)), [&](int k) { return asin_c[k]; }, "asin");
  expect_series(
      acos(shifted(0.0)), [&](int k) { return k == 0 ? std::numbers::pi / 2 : -asin_c[k]; }, "acos");
}

TEST(Taylor, InverseFunctionsComposeToTheIdentityAwayFromZero) {
  // tan(atan(a)) = a, exp(log(a)) = a, sin(asin(a)) = a, tanh(a) = sinh(a)/cosh(a): identities at a_0 != 0.
  const T7 a = T7::variable(0.4, 1.3) + 0.2 * T7::variable(0.0) * T7::variable(0.0);
  const auto id = [&](const T7& c, const T7& e, const char* what) {
    expect_series(
        c, [&](int k) { return e[k]; }, what);
  };
  id(tan(atan(a)), a, "tan(atan a)");
  id(exp(log(a)), a, "exp(log a)");
  id(sin(asin(a)), a, "sin(asin a)");
  id(cos(acos(a)), a, "cos(acos a)");
  id(tanh(a), sinh(a) / cosh(a), "tanh = sinh/cosh");
  id(tan(a), sin(a) / cos(a), "tan = sin/cos");
  id(sqrt(a) * sqrt(a), a, "sqrt^2");
}

TEST(Taylor, Atan2FollowsTheAngleInEveryQuadrant) {
  // atan2(r sin(th0 + t), r cos(th0 + t)) = th0 + t exactly (th0 in (-pi, pi)).
  for (double th0 : {0.3, 2.5, -2.0, -0.6}) {
    const T7 th = T7::variable(th0);
    const T7 r = 1.7 + 0.3 * th * th;  // a varying radius must not matter
    const T7 c = atan2(r * sin(th), r * cos(th));
    expect_series(
        c, [&](int k) { return k == 0   ? th0
                               : k == 1 ? 1.0
                                        : 0.0; }, "atan2");
  }
  const T7 c = atan2(T7::variable(1.0), 2.0);  // atan2(1 + t, 2) = atan((1 + t) / 2)
  const T7 e = atan(T7::variable(0.5, 0.5));
  expect_series(
      c, [&](int k) { return e[k]; }, "atan2(y, const)");
}

TEST(Taylor, AbsFollowsTheSignOfTheValue) {
  expect_series(
      abs(shifted(-0.5)), [](int k) { return k == 0   ? 0.5
                                             : k == 1 ? -1.0
                                                      : 0.0; }, "abs(-0.5 + t)");
  expect_series(
      abs(shifted(0.5)), [](int k) { return k == 0   ? 0.5
                                            : k == 1 ? 1.0
                                                     : 0.0; }, "abs(0.5 + t)");
}

TEST(Taylor, DualCoefficientsCarryParameterDerivatives) {
  // c_k(p) = sin^(k)(p)/k! for sin(p + t); d c_k/dp = sin^(k+1)(p)/k!.
  using D = Dual<double, 1>;
  const double p = 0.9;
  const Taylor<D, 4> a = Taylor<D, 4>::variable(D(p, 0));
  const Taylor<D, 4> c = sin(a);
  for (int k = 0; k <= 4; ++k) {
    EXPECT_NEAR(c[k].value(), std::sin(p + k * std::numbers::pi / 2) / factorial(k), tol::exact);
    EXPECT_NEAR(c[k].derivative(0), std::sin(p + (k + 1) * std::numbers::pi / 2) / factorial(k), tol::exact);
  }
  EXPECT_DOUBLE_EQ(ctrlkit::ad::scalar_value(c), std::sin(p));
}

TEST(Taylor, WorksInsideEigenLinearAlgebra) {
  // (A + t B) z(t) = c  =>  z_k = (-A^-1 B)^k A^-1 c.
  Eigen::Matrix3d A, B;
  A << 4, 1, 0, 1, 3, 1, 0, 1, 2;
  B << 1, 0, 2, 0, 1, 0, 2, 0, 1;
  const Eigen::Vector3d c(1, -2, 0.5);
  using T = Taylor<double, 4>;
  const Eigen::Matrix<T, 3, 3> At = A.cast<T>() + T::variable(0.0) * B.cast<T>();
  const Eigen::Matrix<T, 3, 1> z = At.partialPivLu().solve(c.cast<T>());
  const Eigen::Matrix<T, 3, 1> z2 = At.ldlt().solve(c.cast<T>());
  const Eigen::Matrix3d M = -A.inverse() * B;
  Eigen::Vector3d zk = A.inverse() * c;
  for (int k = 0; k <= 4; ++k) {
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(z(i)[k], zk(i), tol::tight) << "LU, k = " << k;
      EXPECT_NEAR(z2(i)[k], zk(i), tol::tight) << "LDLT, k = " << k;
    }
    zk = M * zk;
  }
}

TEST(Taylor, ComparisonsAndFinitenessLookAtValues) {
  const T7 a = T7::variable(1.0), b(2.0);
  EXPECT_LT(a, b);
  EXPECT_TRUE(a == 1.0);
  EXPECT_TRUE(isfinite(a));
  EXPECT_FALSE(isfinite(a / 0.0));
  EXPECT_FALSE(isnan(a));
}

}  // namespace
