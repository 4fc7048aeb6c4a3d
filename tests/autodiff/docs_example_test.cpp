// SPDX-License-Identifier: BSD-3-Clause
// The example of docs/lie-derivatives.md, compiled and checked here (keep the two in step).
#include <cmath>

#include <gtest/gtest.h>

// [docs-example-begin]
#include <ctrlkit/autodiff.hpp>
#include <ctrlkit/control.hpp>

// A damped pendulum driven by a motor: x = (theta, omega), y = theta,
// theta'' = -(g/l) sin(theta) - c omega + u / (m l^2).
struct Pendulum {
  static constexpr int state_dim = 2, input_dim = 1, output_dim = 1;
  double g_over_l = 9.81, damping = 0.1, inv_ml2 = 2.0;
  template <class S>
  ctrlkit::Vector<S, 2> drift(const ctrlkit::Vector<S, 2>& x) const {
    using ctrlkit::math::sin;  // sin(x) then finds the AD overloads too
    return ctrlkit::Vector<S, 2>(x(1), -g_over_l * sin(x(0)) - damping * x(1));
  }
  template <class S>
  ctrlkit::Matrix<S, 2, 1> input_matrix(const ctrlkit::Vector<S, 2>&) const {
    return ctrlkit::Matrix<S, 2, 1>(S(0), S(inv_ml2));
  }
  template <class S>
  ctrlkit::Vector<S, 1> output(const ctrlkit::Vector<S, 2>& x) const {
    return x.template head<1>();
  }
};

void pendulum_lie_calculus(const ctrlkit::Vector<double, 2>& x) {
  const Pendulum p;
  const auto L = ctrlkit::ad::lie_derivatives<3>(p, x);        // L(0, k) = L_f^k h(x), k <= 3
  const auto r = ctrlkit::control::relative_degree(p, x);      // r.degrees(0) == 2, r.status == success
  const auto d = ctrlkit::ad::decoupling<2>(p, x, r.degrees);  // y'' = d.b + d.A u
  // [docs-example-end]
  const double th = x(0), om = x(1);
  EXPECT_EQ(r.status, ctrlkit::Status::success);
  EXPECT_EQ(r.degrees(0), 2);
  // L_f^2 h = -(g/l) sin th - c om; L_f^3 h = -(g/l) cos th om - c L_f^2 h; A = 1/(m l^2).
  const double l2 = -9.81 * std::sin(th) - 0.1 * om;
  EXPECT_NEAR(L(0, 1), om, 1e-13);
  EXPECT_NEAR(L(0, 2), l2, 1e-13);
  EXPECT_NEAR(L(0, 3), -9.81 * std::cos(th) * om - 0.1 * l2, 1e-13);
  EXPECT_NEAR(d.A(0, 0), 2.0, 1e-13);
  EXPECT_NEAR(d.b(0), l2, 1e-13);
}

TEST(DocsExample, PendulumLieCalculusMatchesClosedForms) { pendulum_lie_calculus({0.5, -1.0}); }
