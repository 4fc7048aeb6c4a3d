// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// `block_hankel`: the block Hankel matrix of a multivariable signal (samples as rows), the data matrix of
/// subspace identification and of the behavioral toolbox.

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>

namespace ctrlkit::identification::subspace {

/// Block Hankel matrix of a signal stored with **samples as rows** (`w` is N x d, row k is w_k).
///
/// Returns the (rows d) x cols matrix whose block (i, k) is w_{i+k} as a column:
/// ```
///   [ w_0        w_1      ...  w_{cols-1}        ]
///   [ w_1        w_2      ...  w_{cols}          ]
///   [ ...                                        ]
///   [ w_{rows-1}          ...  w_{rows+cols-2}   ]
/// ```
/// \param w     N x d signal, samples as rows.
/// \param rows  number of block rows (>= 1).
/// \param cols  number of columns; -1 (default) uses all N - rows + 1.
/// \throws ctrlkit::invalid_argument if rows < 1, w has no column, the signal is too short or cols is too
/// large.
template <class CompiledOnUse = void>
[[nodiscard]] Eigen::MatrixXd block_hankel(Eigen::Ref<const Eigen::MatrixXd> w, Eigen::Index rows,
                                           Eigen::Index cols = -1) {
  constexpr const char* fn = "ctrlkit::identification::subspace::block_hankel";
  CTRLKIT_REQUIRE(rows >= 1, fn, "rows: expected >= 1, got ", rows);
  const Eigen::Index n = w.rows(), d = w.cols();
  CTRLKIT_REQUIRE(d >= 1, fn, "w: expected at least one signal (column), got none");
  CTRLKIT_REQUIRE(n >= rows, fn, "w: expected at least ", rows, " samples (rows), got ", n);
  const Eigen::Index max_cols = n - rows + 1;
  if (cols < 0) cols = max_cols;
  CTRLKIT_REQUIRE(cols >= 1 && cols <= max_cols, fn, "cols: expected 1..", max_cols, ", got ", cols);
  Eigen::MatrixXd h(rows * d, cols);
  for (Eigen::Index k = 0; k < cols; ++k)
    for (Eigen::Index i = 0; i < rows; ++i) h.block(i * d, k, d, 1) = w.row(i + k).transpose();
  return h;
}

}  // namespace ctrlkit::identification::subspace
