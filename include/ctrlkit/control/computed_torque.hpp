// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Computed-torque tracking of joint positions: the feedback-linearizing controller specialised to a
/// fully actuated Lagrangian model with outputs y = q.

#include <Eigen/Dense>

#include <ctrlkit/control/reference.hpp>
#include <ctrlkit/control/tracking_gains.hpp>
#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/types.hpp>
#include <ctrlkit/models/concepts.hpp>

namespace ctrlkit::control {

/// For D(q) q'' + H(q, q') + G(q) = B u with square invertible B and outputs y = q (relative degree 2
/// in every joint), the feedback-linearizing law u = A(x)^-1 (-b(x) + v) reduces to
///   u = B^-1 (D(q) v + H(q, q') + G(q)),
/// with v from the eps-scaled gains (87). No Lie derivative is needed: A = D^-1 B, b = -D^-1 (H + G).
template <LagrangianModel Model, ReferenceSignal<Model::dof> Reference>
class ComputedTorque {
 public:
  static constexpr int dof = Model::dof;  ///< Number of joints (and outputs).

  /// \throws invalid_argument if the gains are not of order 2 for each of the `dof` joints, or B is not
  ///         square and invertible.
  ComputedTorque(Model model, TrackingGains gains, Reference reference)
      : model_(std::move(model)), gains_(std::move(gains)), reference_(std::move(reference)) {
    const char* f = "ctrlkit::control::ComputedTorque";
    CTRLKIT_REQUIRE(gains_.outputs() == dof, f, "gains: expected ", dof, " outputs, got ", gains_.outputs());
    for (int i = 0; i < dof; ++i)
      CTRLKIT_REQUIRE(gains_.order(i) == 2, f,
                      "gains: expected order 2 (y = q has relative degree 2) for joint ", i, ", got ",
                      gains_.order(i));
    const auto B = model_.input_map();
    CTRLKIT_REQUIRE(B.rows() == B.cols(), f, "input_map: expected square, got ", B.rows(), "x", B.cols());
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(B);
    CTRLKIT_REQUIRE(lu.isInvertible(), f, "input_map: expected invertible");
    // B is constant: factor it once here, so each call is one small product.
    input_inverse_ = lu.solve(Eigen::MatrixXd::Identity(dof, dof));
  }

  /// The torque u at time t for joint positions q and velocities qd.
  template <class S>
  [[nodiscard]] Vector<S, dof> torque(double t, const Vector<S, dof>& q, const Vector<S, dof>& qd) const {
    const ReferenceDerivatives<dof> ref = reference_.derivatives(t, 2);
    Vector<S, dof> v;
    for (int i = 0; i < dof; ++i) {
      const Eigen::Matrix<S, 2, 1> lie(q(i), qd(i));
      v(i) = gains_.template virtual_input<S>(i, lie, ref);
    }
    const Vector<S, dof> generalized = model_.mass_matrix(q) * v + model_.bias_forces(q, qd);
    return (input_inverse_ * generalized).eval();
  }

  /// The model.
  [[nodiscard]] const Model& model() const { return model_; }
  /// The gains.
  [[nodiscard]] const TrackingGains& gains() const { return gains_; }

 private:
  Model model_;
  TrackingGains gains_;
  Reference reference_;
  Matrix<double, dof, dof> input_inverse_;
};

}  // namespace ctrlkit::control
