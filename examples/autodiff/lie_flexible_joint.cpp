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
//
// Options, output and exit statuses follow docs/examples.md: --help, --json, --out DIR, --no-plot
// (accepted; this example draws no plot). --state x1,x2,x3,x4 picks the state. Writes
// lie_flexible_joint.csv (quantity index k, AD value, closed form, relative difference).

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <ctrlkit/autodiff.hpp>
#include <ctrlkit/control.hpp>
#include <ctrlkit/models.hpp>

#include "common/cli.hpp"
#include "common/output.hpp"

namespace {

using namespace ctrlkit;

struct Check {
  std::string what;
  double got = 0, want = 0;
  [[nodiscard]] double difference() const { return std::abs(got - want) / std::max(1.0, std::abs(want)); }
  [[nodiscard]] bool ok() const { return difference() <= 1e-12; }
};

int run(int argc, char** argv) {
  std::vector<double> state = {0.6, -0.4, 0.2, 1.1};
  example::App app("lie_flexible_joint",
                   "Lie derivatives of Spong's flexible-joint robot by automatic differentiation, checked "
                   "against their closed forms.");
  app.numbers("--state", state, "the state x = (q1, q1', q2, q2') [rad, rad/s]",
              example::Range::between(-1e3, 1e3));
  if (const auto code = app.parse(argc, argv)) return *code;
  if (state.size() != 4) {
    std::cerr << "lie_flexible_joint: bad value for --state: expected 4 numbers, got " << state.size()
              << " (see --help)\n";
    return example::exit_usage;
  }
  const example::OutputDir out(app.out_dir());

  const models::FlexibleJoint robot;  // default parameters (SI)
  const Vector<double, 4> x(state[0], state[1], state[2], state[3]);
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

  std::vector<Check> checks;
  const char* names[5] = {"h", "L_f h", "L_f^2 h", "L_f^3 h", "L_f^4 h"};
  for (int k = 0; k <= 4; ++k) checks.push_back({names[k], L(0, k), expected[k]});
  const bool degree_ok = rd.status == Status::success && rd.degrees(0) == 4;
  if (degree_ok) {
    checks.push_back({"A = L_g L_f^3 h", dec.A(0, 0), gain});
    checks.push_back({"b = L_f^4 h", dec.b(0), expected[4]});
    for (int k = 0; k < 4; ++k) checks.push_back({fmt::format("T_{}", k + 1), T(k), expected[k]});
  }
  const bool ok =
      degree_ok && std::all_of(checks.begin(), checks.end(), [](const Check& ch) { return ch.ok(); });

  example::Csv csv({"k", "ad_value", "closed_form", "relative_difference"});
  for (std::size_t k = 0; k < checks.size(); ++k)
    csv.row({static_cast<double>(k), checks[k].got, checks[k].want, checks[k].difference()});
  csv.save(out, "lie_flexible_joint.csv", app.log());

  if (app.json()) {
    example::JsonValue items = example::JsonValue::array();
    for (const Check& ch : checks)
      items.push_back({{"quantity", ch.what}, {"ad", ch.got}, {"closed_form", ch.want}, {"ok", ch.ok()}});
    example::print_json({{"program", "lie_flexible_joint"},
                         {"state", state},
                         {"relative_degree", rd.degrees(0)},
                         {"relative_degree_status", std::string(to_string(rd.status))},
                         {"checks", items},
                         {"tolerance", 1e-12},
                         {"ok", ok}});
  } else {
    fmt::print("Flexible joint at x = ({}, {}, {}, {})\n", x(0), x(1), x(2), x(3));
    for (const Check& ch : checks)
      fmt::print("  {:<16} = {:+.15e}   closed form {:+.15e}  {}\n", ch.what, ch.got, ch.want,
                 ch.ok() ? "ok" : "MISMATCH");
    fmt::print("relative degree: {} ({})\n", rd.degrees(0), to_string(rd.status));
    fmt::print("{}\n", ok ? "all checks passed" : "CHECKS FAILED");
  }
  return ok ? example::exit_ok : example::exit_check_failed;
}

}  // namespace

int main(int argc, char** argv) {
  return example::guarded_main("lie_flexible_joint", [&] { return run(argc, argv); });
}
