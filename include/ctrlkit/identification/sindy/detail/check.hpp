// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Input checks shared by the SINDy functions.

#include <cmath>
#include <string>

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>

namespace ctrlkit::detail {

/// Throws `ctrlkit::invalid_argument` naming `func` and `what` if `m` has a NaN or Inf entry.
template <class CompiledOnUse = void>
void require_finite(const Eigen::Ref<const Eigen::MatrixXd>& m, const char* func, const char* what) {
  if (m.allFinite()) return;
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      CTRLKIT_REQUIRE(std::isfinite(m(i, j)), func, what, ": non-finite entry at (", i, ",", j, ")");
}

/// Throws unless `t` is strictly increasing and has `n` entries.
template <class CompiledOnUse = void>
void require_time(const Eigen::Ref<const Eigen::VectorXd>& t, Eigen::Index n, const char* func) {
  CTRLKIT_REQUIRE(t.size() == n, func, "t: expected ", n, " time points (one per sample), got ", t.size());
  require_finite(t, func, "t");
  for (Eigen::Index i = 1; i < n; ++i)
    CTRLKIT_REQUIRE(t(i) > t(i - 1), func, "t must be strictly increasing; t(", i, ") = ", t(i), " <= t(",
                    i - 1, ") = ", t(i - 1));
}

}  // namespace ctrlkit::detail
