// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// The data of a constrained linear MPC problem (`LinearMpc`): cost weights, constraints and settings.
/// See docs/predictive-control.md.

#include <Eigen/Core>

#include <ctrlkit/optimization/qp_result.hpp>

namespace ctrlkit::control {

/// Weights of the MPC cost over the horizon N (k = 0..N−1)
///   J = Σ_k ‖y_k − r‖²_Q + ‖u_k − u_s‖²_R + ‖Δu_k‖²_S  +  ‖x_N − x_s‖²_P,
/// with Δu_k = u_k − u_{k−1} (u_{−1} the input applied at the previous step) and (x_s, u_s) the steady
/// state that gives y = r (u_s = 0 when `MpcSettings::input_target` is off).
struct MpcWeights {
  Eigen::MatrixXd Q;  ///< ny x ny, symmetric positive semidefinite: weight on y_k − r.
  Eigen::MatrixXd R;  ///< nu x nu, symmetric positive definite: weight on u_k − u_s.
  Eigen::MatrixXd S;  ///< nu x nu, symmetric positive semidefinite, or empty (none): weight on Δu_k.
  /// nx x nx, symmetric positive semidefinite terminal weight, or empty: the stabilising solution of the
  /// DARE with state weight CᵀQC, cross weight CᵀQD and input weight R + DᵀQD (the infinite-horizon
  /// cost of the unconstrained LQR; then the unconstrained MPC input is the LQR input for every N).
  Eigen::MatrixXd P;
};

/// Constraints of the MPC problem. Every member is optional (empty = absent); bounds may hold ±∞.
/// Input constraints act on u_0..u_{N−1} and are always hard; state and output constraints act on
/// x_1..x_N and y_1..y_N (y_k = C x_k + D u_k, with u_N := u_{N−1}); they are hard unless `soft_state`
/// / `soft_output` make them soft (exact ℓ1 penalty, `MpcSettings::soft_penalty`).
struct MpcConstraints {
  Eigen::VectorXd u_min;   ///< nu: u_min ≤ u_k.
  Eigen::VectorXd u_max;   ///< nu: u_k ≤ u_max.
  Eigen::VectorXd du_min;  ///< nu: du_min ≤ u_k − u_{k−1} (k = 0 uses the last input).
  Eigen::VectorXd du_max;  ///< nu: u_k − u_{k−1} ≤ du_max.
  Eigen::VectorXd x_min;   ///< nx: x_min ≤ x_k.
  Eigen::VectorXd x_max;   ///< nx: x_k ≤ x_max.
  Eigen::VectorXd y_min;   ///< ny: y_min ≤ y_k.
  Eigen::VectorXd y_max;   ///< ny: y_k ≤ y_max.
  Eigen::MatrixXd Fu;      ///< pu x nu with `fu`: the polytope Fu u_k ≤ fu.
  Eigen::VectorXd fu;      ///< pu.
  /// pu, or empty (−∞): a lower side, fu_min ≤ Fu u_k ≤ fu (one row per side pair). Fu and the bounds
  /// can be replaced per stage after construction (`LinearMpc::set_input_polytope`).
  Eigen::VectorXd fu_min;
  Eigen::MatrixXd Fx;        ///< px x nx with `fx`: Fx x_k ≤ fx.
  Eigen::VectorXd fx;        ///< px.
  Eigen::MatrixXd Fy;        ///< py x ny with `fy`: Fy y_k ≤ fy.
  Eigen::VectorXd fy;        ///< py.
  bool soft_state = false;   ///< The state box and Fx rows are soft.
  bool soft_output = false;  ///< The output box and Fy rows are soft.
};

/// What `LinearMpc::step` does when the QP has no solution (infeasible, or the solver failed).
enum class MpcFallback {
  /// Solve the problem again with every state and output constraint soft (the same exact ℓ1
  /// penalty): the smallest violation the inputs allow; status `MpcStatus::relaxed`. If that also fails
  /// (conflicting input constraints), the shifted previous plan is used.
  soften,
  /// Apply the next input of the previous plan (its step k+1); status `MpcStatus::shifted_plan`.
  shifted_plan,
};

/// Where each QP solve starts from.
enum class MpcWarmStart {
  shifted,   ///< The previous plan and multipliers shifted by one step (the receding-horizon guess).
  previous,  ///< The previous QP solution as it is (the solver's own warm start).
  cold,      ///< No warm start (with soft constraints: every slack starts at its bound ε = 0).
};

/// Settings of `LinearMpc`.
struct MpcSettings {
  int horizon = 10;  ///< N ≥ 1.
  /// Offset-free tracking: estimate a constant state disturbance d (x⁺ = Ax + Bu + d) from the one-step
  /// prediction error, d ← d + α (x_k − A x_{k−1} − B u_{k−1} − d), and use it in the predictions and
  /// the steady-state target; a constant unmeasured disturbance then leaves no steady-state error.
  bool offset_free = false;
  double disturbance_gain = 1.0;  ///< α in (0, 1] (1: the last prediction error; smaller: filtered).
  /// R weighs u − u_s with u_s the steady-state input for y = r (needed for zero offset with R ≻ 0);
  /// off: R weighs u itself.
  bool input_target = true;
  double soft_penalty = 1e5;  ///< ρ₁ > 0: exact ℓ1 weight of the slacks (above the largest multiplier).
  double soft_quadratic = 1.0;  ///< ρ₂ > 0: quadratic weight of the slacks (keeps the Hessian definite).
  MpcFallback fallback = MpcFallback::soften;       ///< See MpcFallback.
  MpcWarmStart warm_start = MpcWarmStart::shifted;  ///< See MpcWarmStart.
  optimization::QpSettings qp{};                    ///< Settings of the QP solver.
};

}  // namespace ctrlkit::control
