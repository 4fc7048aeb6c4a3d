// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// The paper's two-state example (177): `x1' = atan(x2) + d(t)`, `x2' = u`, `y = x1`.

#include <ctrlkit/core/concepts.hpp>
#include <ctrlkit/core/math.hpp>
#include <ctrlkit/core/types.hpp>

namespace ctrlkit::models {

/// The system (177) of the biped paper (Sec. 5), used there to contrast the proposed design with the
/// singular-perturbation approach: `x' = f(x) + g u + q d`, with `f = (atan(x2), 0)`, `g = (0, 1)`,
/// `q = (1, 0)` and `y = x1`. It has relative degree 2 everywhere: `L_f h = atan(x2)`,
/// `L_g L_f h = 1 / (1 + x2^2)`, `L_f^2 h = 0`. The disturbance enters at the output's own level
/// (`L_q h = 1`). States and input are dimensionless.
class AtanSystem {
 public:
  static constexpr int state_dim = 2;        ///< x = (x1, x2)
  static constexpr int input_dim = 1;        ///< u
  static constexpr int output_dim = 1;       ///< y = x1
  static constexpr int disturbance_dim = 1;  ///< d(t), e.g. 0.8 sin(2t) in (178)

  /// Drift `f(x) = (atan(x2), 0)`.
  template <Scalar S>
  [[nodiscard]] Vector<S, 2> drift(const Vector<S, 2>& x) const {
    using ctrlkit::math::atan;
    return Vector<S, 2>(atan(x(1)), S(0));
  }
  /// Input matrix `g(x) = (0, 1)`.
  template <Scalar S>
  [[nodiscard]] Matrix<S, 2, 1> input_matrix(const Vector<S, 2>& /*x*/) const {
    return Matrix<S, 2, 1>(S(0), S(1));
  }
  /// Disturbance matrix `q(x) = (1, 0)`.
  template <Scalar S>
  [[nodiscard]] Matrix<S, 2, 1> disturbance_matrix(const Vector<S, 2>& /*x*/) const {
    return Matrix<S, 2, 1>(S(1), S(0));
  }
  /// Output `h(x) = x1`.
  template <Scalar S>
  [[nodiscard]] Vector<S, 1> output(const Vector<S, 2>& x) const {
    Vector<S, 1> y;
    y(0) = x(0);
    return y;
  }
};

}  // namespace ctrlkit::models
