// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Vector and matrix aliases used throughout ctrlkit.

#include <Eigen/Core>

namespace ctrlkit {

/// Column vector of `N` entries of scalar `S` (`N` may be `Eigen::Dynamic`).
template <class S, int N>
using Vector = Eigen::Matrix<S, N, 1>;

/// `R` x `C` matrix of scalar `S` (either dimension may be `Eigen::Dynamic`).
template <class S, int R, int C>
using Matrix = Eigen::Matrix<S, R, C>;

/// Marker for a size known only at run time.
inline constexpr int dynamic = Eigen::Dynamic;

}  // namespace ctrlkit
