// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// In-place LDLᵀ without pivoting of the leading block of a preallocated matrix (for quasi-definite
/// KKT matrices [H Aᵀ; A −δI], which every symmetric permutation factorises), and small Cholesky
/// helpers on leading blocks. Nothing here allocates.

#include <cmath>

#include <Eigen/Core>

namespace ctrlkit::detail {

/// Factorises the leading s x s block of `K` (lower triangle read) in place: unit-lower L below the
/// diagonal, D on it. Returns false if a pivot is zero or not finite.
template <class CompiledOnUse = void>
bool ldlt_in_place(Eigen::MatrixXd& K, Eigen::Index s) {
  for (Eigen::Index j = 0; j < s; ++j) {
    const double d = K(j, j);
    if (!(std::abs(d) > 1e-300) || !std::isfinite(d)) return false;
    const Eigen::Index r = s - j - 1;
    if (r > 0) {
      K.block(j + 1, j + 1, r, r)
          .selfadjointView<Eigen::Lower>()
          .rankUpdate(K.col(j).segment(j + 1, r), -1.0 / d);
      K.col(j).segment(j + 1, r) /= d;
    }
  }
  return true;
}

/// Solves (L D Lᵀ) v = b in place with the factor left by `ldlt_in_place` (leading s x s block).
template <class CompiledOnUse = void, class Vec>
void ldlt_solve_in_place(const Eigen::MatrixXd& K, Eigen::Index s, Vec&& v) {
  const auto L = K.topLeftCorner(s, s);
  L.template triangularView<Eigen::UnitLower>().solveInPlace(v);
  v.array() /= L.diagonal().array();
  L.template triangularView<Eigen::UnitLower>().transpose().solveInPlace(v);
}

/// Recomputes rows `first` .. s-1 of the Cholesky factor R (lower) of the leading s x s block of G,
/// row by row (rows above `first` are kept). Returns false if a pivot is not positive.
template <class CompiledOnUse = void>
bool cholesky_rows(const Eigen::MatrixXd& G, Eigen::MatrixXd& R, Eigen::Index first, Eigen::Index s) {
  for (Eigen::Index a = first; a < s; ++a) {
    for (Eigen::Index b = 0; b <= a; ++b) {
      const double sum = G(a, b) - R.row(a).head(b).dot(R.row(b).head(b));
      if (a == b) {
        if (!(sum > 0.0)) return false;
        R(a, a) = std::sqrt(sum);
      } else {
        R(a, b) = sum / R(b, b);
      }
    }
  }
  return true;
}

}  // namespace ctrlkit::detail
