// SPDX-License-Identifier: BSD-3-Clause
//
// Lie derivatives of Spong's single-link flexible-joint robot, by automatic differentiation.
//
// Model (ctrlkit/models/flexible_joint.hpp): x = (q1, q1', q2, q2'), u = motor torque, y = q1,
//   I q1'' + M g L sin q1 + k (q1 - q2) = 0,   J q2'' - k (q1 - q2) = u.
// With a = MgL/I, b = k/I, c = k/J the hand-derived Lie derivatives are
//   L_f h = x2,  L_f^2 h = -a sin x1 - b (x1 - x3),  L_f^3 h = -a cos x1 x2 - b (x2 - x4),
//   L_f^4 h = a sin x1 x2^2 - (a cos x1 + b) L_f^2 h + b c (x1 - x3),  L_g L_f^3 h = k / (I J),
// so the relative degree is 4 = n and T(x) = (h, L_f h, L_f^2 h, L_f^3 h) linearises the robot
// exactly: y'''' = b(x) + A(x) u.
//
// The program prints L_f^k h (k <= 4), the relative degree, A(x), b(x) and T(x) at one state, and
// returns 1 if any differs from the closed forms by more than 1e-12 (relative to max(1, |value|)).
// Expected output: relative degree 4 (success), A = 57500, and "all checks passed".

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <ctrlkit/autodiff.hpp>
#include <ctrlkit/control.hpp>
#include <ctrlkit/models.hpp>

int main() {
  using namespace ctrlkit;
  const models::FlexibleJoint robot;  // default parameters (SI)
  const Vector<double, 4> x(0.6, -0.4, 0.2, 1.1);

  const auto L = ad::lie_derivatives<4>(robot, x);           // L(0, k) = L_f^k h(x)
  const auto rd = control::relative_degree(robot, x);        // vector relative degree at x
  const auto dec = ad::decoupling<4>(robot, x, rd.degrees);  // A(x), b(x), L_f^k h (k < r)
  const Eigen::VectorXd T = control::normal_form(dec);       // normal-form coordinates

  // Hand-derived closed forms.
  const auto& p = robot.params();
  const double a = p.mass * p.gravity * p.com_distance / p.link_inertia;
  const double b = p.stiffness / p.link_inertia, c = p.stiffness / p.rotor_inertia;
  const double l2 = -a * std::sin(x(0)) - b * (x(0) - x(2));
  const double expected[5] = {
      x(0), x(1), l2, -a * std::cos(x(0)) * x(1) - b * (x(1) - x(3)),
      a * std::sin(x(0)) * x(1) * x(1) - (a * std::cos(x(0)) + b) * l2 + b * c * (x(0) - x(2))};
  const double gain = p.stiffness / (p.link_inertia * p.rotor_inertia);

  int failures = 0;
  const auto check = [&failures](const char* what, double got, double want) {
    const bool ok = std::abs(got - want) <= 1e-12 * std::max(1.0, std::abs(want));
    std::printf("  %-14s = %+.15e   closed form %+.15e  %s\n", what, got, want, ok ? "ok" : "MISMATCH");
    failures += ok ? 0 : 1;
  };
  std::printf("Flexible joint at x = (%g, %g, %g, %g)\n", x(0), x(1), x(2), x(3));
  const char* names[5] = {"h", "L_f h", "L_f^2 h", "L_f^3 h", "L_f^4 h"};
  for (int k = 0; k <= 4; ++k) check(names[k], L(0, k), expected[k]);
  std::printf("relative degree: %d (%s)\n", rd.degrees(0), std::string(to_string(rd.status)).c_str());
  if (rd.status != Status::success || rd.degrees(0) != 4) ++failures;
  check("A = L_g L_f^3 h", dec.A(0, 0), gain);
  check("b = L_f^4 h", dec.b(0), expected[4]);
  for (int k = 0; k < 4; ++k)
    check(k == 0 ? "T_1" : k == 1 ? "T_2" : k == 2 ? "T_3" : "T_4", T(k), expected[k]);
  std::printf("%s\n", failures == 0 ? "all checks passed" : "CHECKS FAILED");
  return failures == 0 ? 0 : 1;
}
