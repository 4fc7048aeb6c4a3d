// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// The Lorenz system, optionally forced through one input: the standard test of SINDy.

#include <Eigen/Core>

#include <ctrlkit/core/concepts.hpp>
#include <ctrlkit/core/types.hpp>

namespace ctrlkit::models {

/// Parameters of the Lorenz system (dimensionless). Defaults: the chaotic regime.
struct LorenzParams {
  double sigma = 10.0;                                             ///< Prandtl number
  double rho = 28.0;                                               ///< Rayleigh number
  double beta = 8.0 / 3.0;                                         ///< geometric factor
  Vector<double, 3> input_direction = Vector<double, 3>::UnitX();  ///< g for the forced variant
};

/// Lorenz system x' = sigma (y - x), y' = x (rho - z) - y, z' = x y - beta z, plus g u when
/// `Inputs == 1` (x' = f(x) + g u with constant g = `input_direction`). Output y = x (full state).
/// `Lorenz` (no input) and `ForcedLorenz` (one input) are the two instances.
template <int Inputs>
class BasicLorenz {
  static_assert(Inputs == 0 || Inputs == 1, "BasicLorenz has zero or one input");

 public:
  static constexpr int state_dim = 3;       ///< (x, y, z)
  static constexpr int input_dim = Inputs;  ///< 0 or 1
  static constexpr int output_dim = 3;      ///< the full state

  /// A Lorenz system with parameters `p`.
  explicit BasicLorenz(const LorenzParams& p = {}) : p_(p) {}

  /// The parameters.
  [[nodiscard]] const LorenzParams& params() const noexcept { return p_; }

  /// Drift f(x).
  template <Scalar S>
  [[nodiscard]] Vector<S, 3> drift(const Vector<S, 3>& x) const {
    Vector<S, 3> f;
    f(0) = p_.sigma * (x(1) - x(0));
    f(1) = x(0) * (p_.rho - x(2)) - x(1);
    f(2) = x(0) * x(1) - p_.beta * x(2);
    return f;
  }

  /// Input matrix g(x) (3 x Inputs, constant).
  template <Scalar S>
  [[nodiscard]] Matrix<S, 3, Inputs> input_matrix(const Vector<S, 3>& /*x*/) const {
    Matrix<S, 3, Inputs> g;
    if constexpr (Inputs == 1)
      for (int i = 0; i < 3; ++i) g(i, 0) = S(p_.input_direction(i));
    return g;
  }

  /// Output h(x) = x.
  template <Scalar S>
  [[nodiscard]] Vector<S, 3> output(const Vector<S, 3>& x) const {
    return x;
  }

  /// The true SINDy coefficients on `polynomial_library(3, {.degree = 2})` (10 x 3, PySINDy order
  /// 1, x, y, z, x^2, x y, x z, y^2, y z, z^2), for tests and examples.
  [[nodiscard]] Eigen::MatrixXd polynomial_coefficients() const {
    Eigen::MatrixXd xi = Eigen::MatrixXd::Zero(10, 3);
    xi(1, 0) = -p_.sigma;
    xi(2, 0) = p_.sigma;
    xi(1, 1) = p_.rho;
    xi(2, 1) = -1.0;
    xi(6, 1) = -1.0;
    xi(3, 2) = -p_.beta;
    xi(5, 2) = 1.0;
    return xi;
  }

 private:
  LorenzParams p_;
};

/// The autonomous Lorenz system.
using Lorenz = BasicLorenz<0>;
/// The Lorenz system forced by one input along `LorenzParams::input_direction`.
using ForcedLorenz = BasicLorenz<1>;

}  // namespace ctrlkit::models
