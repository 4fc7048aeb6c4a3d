// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// The eps-scaled feedback-linearizing tracking controller of the paper, (82)-(87), for any square
/// input-affine model with a well-defined vector relative degree.

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include <Eigen/Dense>

#include <ctrlkit/autodiff/lie_derivative.hpp>
#include <ctrlkit/control/reference.hpp>
#include <ctrlkit/control/tracking_gains.hpp>
#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/status.hpp>
#include <ctrlkit/core/types.hpp>

namespace ctrlkit::detail {
/// A⁻¹ from the partial-pivoting LU factorisation P A = L U, by substitution loops on the identity
/// (for the small fixed sizes of a decoupling matrix much cheaper than Eigen's iterative condition
/// estimate, and exact). Returns false, `inv` unspecified, if U has a zero pivot.
template <int M>
[[nodiscard]] bool lu_inverse(const Eigen::PartialPivLU<Matrix<double, M, M>>& lu,
                              Matrix<double, M, M>& inv) {
  const Matrix<double, M, M>& LU = lu.matrixLU();
  const int n = static_cast<int>(LU.rows());
  inv = lu.permutationP() * Matrix<double, M, M>::Identity(n, n);
  for (int i = 0; i < n; ++i)  // L Y = P, L unit lower triangular
    for (int k = 0; k < i; ++k)
      for (int c = 0; c < n; ++c) inv(i, c) -= LU(i, k) * inv(k, c);
  for (int i = n - 1; i >= 0; --i) {  // U X = Y
    if (LU(i, i) == 0.0) return false;
    for (int k = i + 1; k < n; ++k)
      for (int c = 0; c < n; ++c) inv(i, c) -= LU(i, k) * inv(k, c);
    const double d = 1.0 / LU(i, i);
    for (int c = 0; c < n; ++c) inv(i, c) *= d;
  }
  return true;
}

/// x = A⁻¹ b for an AD scalar `S` (a `Dual` of any nesting depth, or `double`), given only a solver of
/// the value matrix, `solve0(c) = A₀⁻¹ c` in `double`: forward-mode differentiation of the solve,
/// A₀ x_k = b_k − A_k x₀ for each derivative part k, applied level by level. No factorisation runs in
/// AD arithmetic, so no Eigen decomposition is instantiated at an AD scalar type.
template <class S, int M, class Solve0>
[[nodiscard]] Vector<S, M> solve_by_value_factor(const Matrix<S, M, M>& A, const Vector<S, M>& b,
                                                 const Solve0& solve0) {
  if constexpr (std::is_same_v<S, double>) {
    return solve0(b);
  } else {
    using T = typename S::value_type;
    const Eigen::Index n = b.size();
    const Matrix<T, M, M> A0 = A.unaryExpr([](const S& a) { return a.value(); });
    Vector<T, M> bk(n);
    for (Eigen::Index i = 0; i < n; ++i) bk(i) = b(i).value();
    const Vector<T, M> x0 = solve_by_value_factor(A0, bk, solve0);
    Vector<S, M> x(n);
    for (Eigen::Index i = 0; i < n; ++i) x(i) = S(x0(i));
    for (int k = 0; k < S::directions; ++k) {
      for (Eigen::Index i = 0; i < n; ++i) {
        T r = b(i).derivative(k);
        for (Eigen::Index j = 0; j < n; ++j) r -= A(i, j).derivative(k) * x0(j);
        bk(i) = r;
      }
      const Vector<T, M> xk = solve_by_value_factor(A0, bk, solve0);
      for (Eigen::Index i = 0; i < n; ++i) x(i).derivative(k) = xk(i);
    }
    return x;
  }
}
}  // namespace ctrlkit::detail

namespace ctrlkit::control {

/// What the controller does where the decoupling matrix A(x) is singular or too ill-conditioned.
enum class SingularPolicy {
  report,                ///< u = 0 and status `singular_decoupling` with x and cond(A) in the result
  damped_least_squares,  ///< u = A^T (A A^T + lambda^2 I)^-1 (v - b): bounded, approximate tracking
};

/// Options of `FeedbackLinearization`.
struct FeedbackLinearizationOptions {
  /// A(x) counts as singular when its 1-norm condition number |A|_1 |A^-1|_1 exceeds this.
  double max_condition = 1e12;
  SingularPolicy singular_policy = SingularPolicy::report;  ///< see SingularPolicy
  double damping = 1e-6;  ///< lambda of the damped least-squares policy (relative to |A|_1; finite, > 0)
  /// Actuator limits |u_j| <= u_max(j), one per input; empty (the default) means unlimited.
  Eigen::VectorXd u_max;
};

/// One evaluation of the controller.
template <class S, int M, int N>
struct FeedbackLinearizationStep {
  Vector<S, M> u;              ///< the command sent to the plant (after saturation)
  Vector<S, M> u_unsaturated;  ///< A(x)^-1 (-b(x) + v) before the actuator limits
  Vector<S, M> v;              ///< the virtual input (87)
  /// `success` (u finite), or `singular_decoupling`: A(x) singular or too ill-conditioned, or the
  /// decoupling terms or the command not finite at x (`non_finite`).
  Status status = Status::success;
  double condition = 1.0;  ///< 1-norm condition number |A|_1 |A^-1|_1 of A(x) (inf if singular)
  /// A(x), b(x), an L_f^k h_i(x) or the computed command was not finite (the model overflowed at x, or
  /// the solve did): u = u_unsaturated = 0 whatever the policy, status `singular_decoupling`.
  bool non_finite = false;
  bool saturated = false;  ///< true if any entry was clipped
  double clipped = 0.0;    ///< max_j |u_unsaturated(j) - u(j)|
  Vector<double, N> x;     ///< the state of this evaluation (diagnostics)
};

/// u = A(x)^-1 (-b(x) + v), v_i = y_d,i^(r_i) - sum_j eps^(j-1-r_i) alpha_j^i (L_f^(j-1) h_i - y_d,i^(j-1)):
/// the paper's (82)-(87). A, b and the L_f^k h come from `ad::decoupling` (automatic differentiation of
/// the model). A(x) is factorised by partial-pivoting LU (never inverted).
/// \tparam K the largest relative degree (K = 2 for mechanical models with position outputs).
template <int K, ad::LieSystem Model, ReferenceSignal<Model::output_dim> Reference>
class FeedbackLinearization {
 public:
  static constexpr int state_dim = Model::state_dim;  ///< n
  static constexpr int input_dim = Model::input_dim;  ///< m
  /// Columns per AD evaluation when a simulator differentiates this controller (the CVODE Jacobian of a
  /// closed loop, `simulation::JacobianDual`): one. The controller differentiates the model itself (A, b
  /// in `Dual<S, m + 1>`), so the Jacobian's dual nests inside the model's own AD; at one direction the
  /// nested types stay narrow, which costs a few more evaluations per Jacobian but far less code.
  static constexpr int jacobian_directions = 1;
  static_assert(Model::input_dim == Model::output_dim,
                "ctrlkit::control::FeedbackLinearization needs as many outputs as inputs (a square A(x))");
  static_assert(K >= 1 && K <= max_reference_order,
                "ctrlkit::control::FeedbackLinearization: K out of range");

  /// \param model the model (f, g, h), used for A(x), b(x) and the L_f^k h.
  /// \param relative_degree r_i of each output (find it with `control::relative_degree`).
  /// \param gains alpha^i of length r_i for each output, and eps.
  /// \param reference y_d and its derivatives.
  /// \param options singular-decoupling policy and actuator limits.
  /// \throws invalid_argument if sizes disagree, some r_i is outside 1..K, or a gain vector has length !=
  /// r_i.
  FeedbackLinearization(Model model, const Eigen::Matrix<int, Model::output_dim, 1>& relative_degree,
                        TrackingGains gains, Reference reference, FeedbackLinearizationOptions options = {})
      : model_(std::move(model)),
        r_(relative_degree),
        gains_(std::move(gains)),
        reference_(std::move(reference)),
        options_(std::move(options)) {
    const char* f = "ctrlkit::control::FeedbackLinearization";
    CTRLKIT_REQUIRE(gains_.outputs() == r_.size(), f, "gains: expected ", r_.size(), " outputs, got ",
                    gains_.outputs());
    for (int i = 0; i < r_.size(); ++i) {
      CTRLKIT_REQUIRE(r_(i) >= 1 && r_(i) <= K, f, "relative_degree(", i, "): expected 1..", K, ", got ",
                      r_(i));
      CTRLKIT_REQUIRE(gains_.order(i) == r_(i), f, "gains for output ", i, ": expected ", r_(i),
                      " coefficients (the relative degree), got ", gains_.order(i));
    }
    CTRLKIT_REQUIRE(options_.u_max.size() == 0 || options_.u_max.size() == r_.size(), f,
                    "u_max: expected 0 or ", r_.size(), " entries, got ", options_.u_max.size());
    CTRLKIT_REQUIRE(options_.u_max.size() == 0 || (options_.u_max.array() > 0).all(), f,
                    "u_max: expected positive limits");
    CTRLKIT_REQUIRE(options_.max_condition >= 1, f, "max_condition: expected >= 1, got ",
                    options_.max_condition);
    // A negative or NaN damping would reach the damped solve (lambda^2 of any sign, or NaN).
    CTRLKIT_REQUIRE(options_.damping > 0 && std::isfinite(options_.damping), f,
                    "damping: expected finite and > 0, got ", options_.damping);
  }

  /// The controller at time t and state x, with its diagnostics. Never returns NaN for finite x:
  /// a singular A(x) gives `status == singular_decoupling` and the policy's command; decoupling terms
  /// or a command that are not finite give `singular_decoupling`, `non_finite` and u = 0.
  /// \throws invalid_argument for a state of the wrong size or with non-finite entries, or a reference
  /// whose values or derivatives at t are not finite.
  template <class S>
  [[nodiscard]] FeedbackLinearizationStep<S, input_dim, state_dim> evaluate(
      double t, const Vector<S, state_dim>& x) const {
    ad::detail::require_state(model_, x, "ctrlkit::control::FeedbackLinearization::evaluate");
    const ad::Decoupling<S, Model::output_dim, input_dim, K> d = ad::decoupling<K>(model_, x, r_);
    const ReferenceDerivatives<Model::output_dim> ref = reference_.derivatives(t, r_.maxCoeff());
    CTRLKIT_REQUIRE_FINITE(ref, "ctrlkit::control::FeedbackLinearization::evaluate", "reference at t = ", t);
    FeedbackLinearizationStep<S, input_dim, state_dim> step;
    step.x = x.unaryExpr([](const S& s) { return ad::scalar_value(s); });
    const int p = static_cast<int>(r_.size());
    step.v.resize(p);
    for (int i = 0; i < p; ++i) step.v(i) = gains_.template virtual_input<S>(i, d.lie.row(i), ref);
    const Vector<S, input_dim> rhs = step.v - d.b;

    const Matrix<double, input_dim, input_dim> A_value =
        d.A.unaryExpr([](const S& s) { return ad::scalar_value(s); });
    const auto value_finite = [](const auto& m) {
      for (Eigen::Index i = 0; i < m.rows(); ++i)
        for (Eigen::Index j = 0; j < m.cols(); ++j)
          if (!std::isfinite(ad::scalar_value(m(i, j)))) return false;
      return true;
    };
    const Eigen::PartialPivLU<Matrix<double, input_dim, input_dim>> lu_value(A_value);
    Matrix<double, input_dim, input_dim> A_inv;
    step.condition = std::numeric_limits<double>::infinity();
    if (ctrlkit::detail::lu_inverse(lu_value, A_inv)) {
      const double c =
          A_value.cwiseAbs().colwise().sum().maxCoeff() * A_inv.cwiseAbs().colwise().sum().maxCoeff();
      if (std::isfinite(c)) step.condition = c;
    }
    if (!value_finite(A_value) || !value_finite(rhs)) return zero_command(step, p);
    if (!(step.condition <= options_.max_condition)) {
      step.status = Status::singular_decoupling;
      if (options_.singular_policy == SingularPolicy::report) {
        step.u_unsaturated = Vector<S, input_dim>::Zero(p);
        step.u = step.u_unsaturated;
        return step;
      }
      const double lambda = options_.damping * A_value.cwiseAbs().colwise().sum().maxCoeff();
      Matrix<S, input_dim, input_dim> AAt = d.A * d.A.transpose();
      for (int i = 0; i < p; ++i) AAt(i, i) += lambda * lambda;
      const Matrix<double, input_dim, input_dim> AAt_value =
          AAt.unaryExpr([](const S& s) { return ad::scalar_value(s); });
      const Eigen::LDLT<Matrix<double, input_dim, input_dim>> ldlt_value(AAt_value);
      step.u_unsaturated =
          d.A.transpose() *
          ctrlkit::detail::solve_by_value_factor(
              AAt, rhs, [&](const Vector<double, input_dim>& c) -> Vector<double, input_dim> {
                return ldlt_value.solve(c);
              });
    } else {
      // In AD arithmetic the derivative parts follow from the value factor (no LU in S).
      step.u_unsaturated = ctrlkit::detail::solve_by_value_factor(
          d.A, rhs,
          [&](const Vector<double, input_dim>& c) -> Vector<double, input_dim> { return lu_value.solve(c); });
    }
    // Finite A, b and condition can still give an overflowing solve.
    if (!value_finite(step.u_unsaturated)) return zero_command(step, p);
    saturate(step);
    return step;
  }

  /// The command u(t, x) alone (for simulators). Where A(x) is singular this is the policy's command.
  template <class S>
  [[nodiscard]] Vector<S, input_dim> operator()(double t, const Vector<S, state_dim>& x) const {
    return evaluate(t, x).u;
  }

  /// The model.
  [[nodiscard]] const Model& model() const { return model_; }
  /// The relative degrees used.
  [[nodiscard]] const Eigen::Matrix<int, Model::output_dim, 1>& relative_degree() const { return r_; }
  /// The gains and eps.
  [[nodiscard]] const TrackingGains& gains() const { return gains_; }
  /// The reference.
  [[nodiscard]] const Reference& reference() const { return reference_; }
  /// The options.
  [[nodiscard]] const FeedbackLinearizationOptions& options() const { return options_; }

 private:
  /// The answer when something on the way to u is not finite: no command rather than a NaN one.
  template <class S>
  static FeedbackLinearizationStep<S, input_dim, state_dim>& zero_command(
      FeedbackLinearizationStep<S, input_dim, state_dim>& step, int p) {
    step.status = Status::singular_decoupling;
    step.non_finite = true;
    step.u_unsaturated = Vector<S, input_dim>::Zero(p);
    step.u = step.u_unsaturated;
    return step;
  }

  template <class S>
  void saturate(FeedbackLinearizationStep<S, input_dim, state_dim>& step) const {
    step.u = step.u_unsaturated;
    if (options_.u_max.size() == 0) return;
    for (int j = 0; j < step.u.size(); ++j) {
      const double limit = options_.u_max(j);
      const double value = ad::scalar_value(step.u(j));
      if (std::abs(value) > limit) {
        step.u(j) = S(value > 0 ? limit : -limit);  // clipped: the derivative of a saturated input is zero
        step.saturated = true;
        step.clipped = std::max(step.clipped, std::abs(value) - limit);
      }
    }
  }

  Model model_;
  Eigen::Matrix<int, Model::output_dim, 1> r_;
  TrackingGains gains_;
  Reference reference_;
  FeedbackLinearizationOptions options_;
};

}  // namespace ctrlkit::control
