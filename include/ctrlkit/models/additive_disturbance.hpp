// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Adds constant disturbance directions to a model: x' = f(x) + g(x) u + Q w.

#include <utility>

#include <ctrlkit/core/concepts.hpp>
#include <ctrlkit/core/types.hpp>
#include <ctrlkit/models/concepts.hpp>

namespace ctrlkit::models {

/// `Model` with the constant disturbance matrix `Q` (state_dim x W): x' = f(x) + g(x) u + Q w(t), so
/// that it satisfies `DisturbedModel`. The paper's biped design uses one column,
/// q_noise_1 = (0, 0.1, 0, ..., 0) in the interleaved state (50): 0.1 sin t entering th1''.
template <ControlAffineSystem Model, int W>
class AdditiveDisturbance {
 public:
  static constexpr int state_dim = Model::state_dim;    ///< n, as the wrapped model
  static constexpr int input_dim = Model::input_dim;    ///< m, as the wrapped model
  static constexpr int output_dim = Model::output_dim;  ///< p, as the wrapped model
  static constexpr int disturbance_dim = W;             ///< number of disturbance inputs

  /// \param model the undisturbed model. \param Q its disturbance directions, one column per input w_j.
  AdditiveDisturbance(Model model, const Matrix<double, state_dim, W>& Q) : model_(std::move(model)), Q_(Q) {}

  /// The wrapped model.
  [[nodiscard]] const Model& model() const { return model_; }
  /// The constant disturbance matrix Q.
  [[nodiscard]] const Matrix<double, state_dim, W>& disturbance_directions() const { return Q_; }

  /// f(x) of the wrapped model.
  template <Scalar S>
  [[nodiscard]] Vector<S, state_dim> drift(const Vector<S, state_dim>& x) const {
    return model_.drift(x);
  }
  /// g(x) of the wrapped model.
  template <Scalar S>
  [[nodiscard]] Matrix<S, state_dim, input_dim> input_matrix(const Vector<S, state_dim>& x) const {
    return model_.input_matrix(x);
  }
  /// h(x) of the wrapped model.
  template <Scalar S>
  [[nodiscard]] Vector<S, output_dim> output(const Vector<S, state_dim>& x) const {
    return model_.output(x);
  }
  /// q(x) = Q, constant.
  template <Scalar S>
  [[nodiscard]] Matrix<S, state_dim, W> disturbance_matrix(const Vector<S, state_dim>& /*x*/) const {
    return Q_.template cast<S>();
  }

 private:
  Model model_;
  Matrix<double, state_dim, W> Q_;
};

}  // namespace ctrlkit::models
