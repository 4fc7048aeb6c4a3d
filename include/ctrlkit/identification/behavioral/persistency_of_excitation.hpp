// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Persistency of excitation: u is persistently exciting of order L when its depth-L block Hankel
/// matrix has full row rank L m.

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/on_use.hpp>
#include <ctrlkit/identification/behavioral/detail/pivoted_qr.hpp>
#include <ctrlkit/identification/subspace/block_hankel.hpp>

namespace ctrlkit::identification::behavioral {

/// Numerical rank of a matrix: pivots of a column-pivoted QR of its transpose above `rtol * max pivot`.
/// \param a any matrix, \param rtol relative threshold in (0, 1).
template <class CompiledOnUse = void>
[[nodiscard]] Eigen::Index numerical_rank(Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>> a,
                                          double rtol = 1e-10) {
  const on_use_t<Eigen::MatrixXd, CompiledOnUse> at = a.transpose();
  return ctrlkit::detail::pivoted_qr_rank<CompiledOnUse>(at, rtol);
}

/// Whether `u` (N x m, samples as rows) is persistently exciting of order `order`: rank H_order(u) = order m.
/// \throws ctrlkit::invalid_argument if order < 1, u has no column, or N < order.
template <class CompiledOnUse = void>
[[nodiscard]] bool is_persistently_exciting(Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>> u,
                                            Eigen::Index order, double rtol = 1e-10) {
  constexpr const char* fn = "ctrlkit::identification::behavioral::is_persistently_exciting";
  CTRLKIT_REQUIRE(order >= 1, fn, "order: expected >= 1, got ", order);
  CTRLKIT_REQUIRE(u.cols() >= 1, fn, "u: expected at least one input (column), got none");
  CTRLKIT_REQUIRE(u.rows() >= order, fn, "u: expected at least ", order, " samples, got ", u.rows());
  CTRLKIT_REQUIRE_FINITE(u, fn, "u");
  const Eigen::Index cols = u.rows() - order + 1;
  if (cols < order * u.cols()) return false;  // too few columns for full row rank
  return numerical_rank<CompiledOnUse>(subspace::block_hankel<CompiledOnUse>(u, order), rtol) ==
         order * u.cols();
}

/// The largest L <= max_order for which `u` is persistently exciting of order L (0 if not even of order 1).
/// \param u N x m (samples as rows), \param max_order upper limit of the search (>= 1).
template <class CompiledOnUse = void>
[[nodiscard]] Eigen::Index excitation_order(Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>> u,
                                            Eigen::Index max_order, double rtol = 1e-10) {
  CTRLKIT_REQUIRE(max_order >= 1, "ctrlkit::identification::behavioral::excitation_order",
                  "max_order: expected >= 1, got ", max_order);
  Eigen::Index lo = 0, hi = std::min<Eigen::Index>(max_order, u.rows());
  // Excitation of order L implies order L - 1: bisect.
  while (lo < hi) {
    const Eigen::Index mid = (lo + hi + 1) / 2;
    if (is_persistently_exciting<CompiledOnUse>(u, mid, rtol))
      lo = mid;
    else
      hi = mid - 1;
  }
  return lo;
}

}  // namespace ctrlkit::identification::behavioral
