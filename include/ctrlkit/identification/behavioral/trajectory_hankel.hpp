// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Block Hankel matrix of an input/output trajectory, w_k = [u_k; y_k] (the slides' H_τ(w)).

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/on_use.hpp>
#include <ctrlkit/identification/subspace/block_hankel.hpp>

namespace ctrlkit::identification::behavioral {

/// Depth-L block Hankel matrix of the trajectory w_k = [u_k; y_k]: (L (m + p)) x (N - L + 1), block (i, k) =
/// w_{i+k}. \param u N x m, \param y N x p (samples as rows), \param depth L >= 1. \throws
/// ctrlkit::invalid_argument on mismatched lengths, no signal at all, or N < L.
template <class CompiledOnUse = void>
[[nodiscard]] on_use_t<Eigen::MatrixXd, CompiledOnUse> trajectory_hankel(
    Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>> u,
    Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>> y, Eigen::Index depth) {
  constexpr const char* fn = "ctrlkit::identification::behavioral::trajectory_hankel";
  CTRLKIT_REQUIRE(u.rows() == y.rows(), fn, "u and y: expected the same number of samples, got ", u.rows(),
                  " and ", y.rows());
  CTRLKIT_REQUIRE(u.cols() + y.cols() >= 1, fn, "u, y: expected at least one signal (column), got none");
  on_use_t<Eigen::MatrixXd, CompiledOnUse> w(u.rows(), u.cols() + y.cols());
  w << u, y;
  return subspace::block_hankel<CompiledOnUse>(w, depth);
}

}  // namespace ctrlkit::identification::behavioral
