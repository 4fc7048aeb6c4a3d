// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Small models for the Lie-calculus tests, each with hand-derived Lie derivatives in its comment.

#include <ctrlkit/core/math.hpp>
#include <ctrlkit/core/types.hpp>

namespace ctrlkit::testing {

// MIMO model with vector relative degree (1, 2) everywhere:
//   f = (x2, -sin x1 + x3^2, -x3),  g1 = (0, x3, 1),  g2 = (0, 1 + x1^2, 0),  y = (x3, x1).
//   y1: L_g h1 = (1, 0), L_f h1 = -x3.
//   y2: L_g h2 = 0, L_f h2 = x2, L_g L_f h2 = (x3, 1 + x1^2), L_f^2 h2 = -sin x1 + x3^2.
struct MimoOneTwo {
  static constexpr int state_dim = 3, input_dim = 2, output_dim = 2;
  template <class S>
  Vector<S, 3> drift(const Vector<S, 3>& x) const {
    using ctrlkit::math::sin;
    return Vector<S, 3>(x(1), -sin(x(0)) + x(2) * x(2), -x(2));
  }
  template <class S>
  Matrix<S, 3, 2> input_matrix(const Vector<S, 3>& x) const {
    Matrix<S, 3, 2> g;
    g << S(0), S(0), x(2), 1.0 + x(0) * x(0), S(1), S(0);
    return g;
  }
  template <class S>
  Vector<S, 2> output(const Vector<S, 3>& x) const {
    return Vector<S, 2>(x(2), x(0));
  }
};

// L_g h = x1: relative degree 1 where x1 != 0, undefined on x1 = 0.
//   f = (x2, -x1), g = (x1, 1), h = x1.
struct VanishingGain {
  static constexpr int state_dim = 2, input_dim = 1, output_dim = 1;
  template <class S>
  Vector<S, 2> drift(const Vector<S, 2>& x) const {
    return Vector<S, 2>(x(1), -x(0));
  }
  template <class S>
  Matrix<S, 2, 1> input_matrix(const Vector<S, 2>& x) const {
    return Matrix<S, 2, 1>(x(0), S(1));
  }
  template <class S>
  Vector<S, 1> output(const Vector<S, 2>& x) const {
    Vector<S, 1> y;
    y(0) = x(0);
    return y;
  }
};

// L_g h = x1 with f = (0, -x2), g = (x1, 0), h = x1: x1' = x1 u keeps x1 = 0 where it starts there, so on
// that axis the decoupling matrix A(x) = x1 vanishes along the whole trajectory and feedback
// linearization has no command (u = 0 under the `report` policy); x2 = x2(0) e^{-t}.
struct GainVanishesOnAxis {
  static constexpr int state_dim = 2, input_dim = 1, output_dim = 1;
  template <class S>
  Vector<S, 2> drift(const Vector<S, 2>& x) const {
    return Vector<S, 2>(S(0), -x(1));
  }
  template <class S>
  Matrix<S, 2, 1> input_matrix(const Vector<S, 2>& x) const {
    return Matrix<S, 2, 1>(x(0), S(0));
  }
  template <class S>
  Vector<S, 1> output(const Vector<S, 2>& x) const {
    return Vector<S, 1>(x(0));
  }
};

// Two outputs that both see only u1 (each has relative degree 1, A = [1 0; 1 0] is singular).
struct SingularDecoupling {
  static constexpr int state_dim = 2, input_dim = 2, output_dim = 2;
  template <class S>
  Vector<S, 2> drift(const Vector<S, 2>& x) const {
    return Vector<S, 2>(x(1), S(0));
  }
  template <class S>
  Matrix<S, 2, 2> input_matrix(const Vector<S, 2>& /*x*/) const {
    Matrix<S, 2, 2> g;
    g << S(1), S(0), S(1), S(0);
    return g;
  }
  template <class S>
  Vector<S, 2> output(const Vector<S, 2>& x) const {
    return Vector<S, 2>(x(0), x(1));
  }
};

// A smooth model with random coefficients (fixed at construction from a seed): used for AD against
// central finite differences and for cross-checks between the Lie-derivative code paths.
//   f_i = sum_j a_ij sin(b_ij x_j + c_i) + d_i x_{i+1 mod 3}^2 / 2,  g_ij = e_ij + 0.3 cos(x_i + j),
//   h_1 = exp(0.3 x1) x2 + x3,  h_2 = atan(x1 x3) + 0.2 x2^3.
struct RandomSmooth {
  static constexpr int state_dim = 3, input_dim = 2, output_dim = 2;
  Eigen::Matrix3d a, b;
  Eigen::Vector3d c, d;
  Eigen::Matrix<double, 3, 2> e;
  template <class S>
  Vector<S, 3> drift(const Vector<S, 3>& x) const {
    using ctrlkit::math::sin;
    Vector<S, 3> f;
    for (int i = 0; i < 3; ++i) {
      S s = 0.5 * d(i) * x((i + 1) % 3) * x((i + 1) % 3);
      for (int j = 0; j < 3; ++j) s += a(i, j) * sin(b(i, j) * x(j) + c(i));
      f(i) = s;
    }
    return f;
  }
  template <class S>
  Matrix<S, 3, 2> input_matrix(const Vector<S, 3>& x) const {
    using ctrlkit::math::cos;
    Matrix<S, 3, 2> g;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 2; ++j) g(i, j) = e(i, j) + 0.3 * cos(x(i) + double(j));
    return g;
  }
  template <class S>
  Vector<S, 2> output(const Vector<S, 3>& x) const {
    using ctrlkit::math::atan, ctrlkit::math::exp;
    return Vector<S, 2>(exp(0.3 * x(0)) * x(1) + x(2), atan(x(0) * x(2)) + 0.2 * x(1) * x(1) * x(1));
  }
};

}  // namespace ctrlkit::testing
