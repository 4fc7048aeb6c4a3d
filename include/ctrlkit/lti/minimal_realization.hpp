// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Minimal realization of an LTI model (continuous or discrete): its reachable and observable part, by
/// orthogonal projections.

#include <Eigen/Core>
#include <Eigen/SVD>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/lti/detail/linalg.hpp>
#include <ctrlkit/lti/state_space.hpp>

namespace ctrlkit::lti {

/// A minimal realization (A_m, B_m, C_m, D) with the same transfer function (and Markov parameters)
/// as the model: the reachable-and-observable part of its Kalman decomposition.
///
/// Computed in two orthogonal steps, without the (possibly ill-conditioned) Kalman transformation:
/// restrict to an orthonormal basis V_r of the reachable subspace (`A_r = V_rᵀ A V_r`, `B_r = V_rᵀ B`,
/// `C_r = C V_r`), then project onto an orthonormal basis V_o of the observable subspace of
/// (A_r, C_r), the orthogonal complement of its A_r-invariant unobservable subspace.
/// \param model A, B, C, D (K, covariances and x0 are dropped: the result describes the input-output
/// map from a zero initial state); the sample time is kept.
/// \param rank_tolerance relative threshold of the rank decisions (default √ε, as MATLAB's `minreal`).
/// \return the minimal model; its order is `states()` (0 for a pure feedthrough).
/// \throws ctrlkit::invalid_argument on inconsistent sizes, NaN/Inf or a tolerance outside (0, 1).
template <class CompiledOnUse = void>
[[nodiscard]] StateSpaceModel minimal_realization(const StateSpaceModel& model,
                                                  double rank_tolerance = 1.5e-8) {
  constexpr const char* fn = "ctrlkit::lti::minimal_realization";
  detail::check_realization_input(model, rank_tolerance, fn);
  const Eigen::MatrixXd vr = detail::krylov_basis(model.A, model.B, rank_tolerance);
  const Eigen::MatrixXd ar = vr.transpose() * model.A * vr;
  const Eigen::MatrixXd br = vr.transpose() * model.B;
  const Eigen::MatrixXd cr = model.C * vr;
  const Eigen::MatrixXd vo = detail::krylov_basis(ar.transpose(), cr.transpose(), rank_tolerance);
  StateSpaceModel out;
  out.A = vo.transpose() * ar * vo;
  out.B = vo.transpose() * br;
  out.C = cr * vo;
  out.D = model.D;
  out.sample_time = model.sample_time;
  out.x0 = Eigen::VectorXd::Zero(vo.cols());
  return out;
}

}  // namespace ctrlkit::lti
