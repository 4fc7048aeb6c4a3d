// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// A forced Duffing oscillator whose input gain depends on the state: a small nonlinear, control-affine
/// system with polynomial right-hand side, for identifying a controlled system and controlling the
/// identified model.

#include <ctrlkit/core/concepts.hpp>
#include <ctrlkit/core/types.hpp>

namespace ctrlkit::models {

/// Parameters of `Duffing`. Defaults: a hardening spring, light damping, and an input gain that
/// doubles at |x| = 1.4.
struct DuffingParams {
  double alpha = 1.0;  ///< linear stiffness
  double beta = 1.0;   ///< cubic stiffness
  double delta = 0.3;  ///< damping
  double gain = 1.0;   ///< input gain at x = 0
  double gain2 = 0.5;  ///< growth of the input gain with x^2
};

/// `x' = v`, `v' = -alpha x - beta x^3 - delta v + (gain + gain2 x^2) u`, output `y = x`: relative
/// degree 2 wherever `gain + gain2 x^2 != 0` (everywhere for the defaults).
class Duffing {
 public:
  static constexpr int state_dim = 2;   ///< (x, v)
  static constexpr int input_dim = 1;   ///< the force u
  static constexpr int output_dim = 1;  ///< the position x

  /// A Duffing oscillator with parameters `p`.
  explicit Duffing(const DuffingParams& p = {}) : p_(p) {}

  /// The parameters.
  [[nodiscard]] const DuffingParams& params() const noexcept { return p_; }

  /// Drift f(x).
  template <Scalar S>
  [[nodiscard]] Vector<S, 2> drift(const Vector<S, 2>& s) const {
    const S& x = s(0);
    return Vector<S, 2>(s(1), -p_.alpha * x - p_.beta * (x * x * x) - p_.delta * s(1));
  }

  /// Input matrix g(x) = (0, gain + gain2 x^2).
  template <Scalar S>
  [[nodiscard]] Matrix<S, 2, 1> input_matrix(const Vector<S, 2>& s) const {
    return Matrix<S, 2, 1>(S(0.0), p_.gain + p_.gain2 * (s(0) * s(0)));
  }

  /// Output h(x) = x.
  template <Scalar S>
  [[nodiscard]] Vector<S, 1> output(const Vector<S, 2>& s) const {
    return Vector<S, 1>(s(0));
  }

 private:
  DuffingParams p_;
};

}  // namespace ctrlkit::models
