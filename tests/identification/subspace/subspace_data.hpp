// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Test data of the subspace tests: the sys4 records under tests/data/subspace (see its README).

#include <algorithm>
#include <string>

#include <Eigen/Core>

#include <ctrlkit/identification/subspace/identify.hpp>
#include <ctrlkit/identification/subspace/read_table.hpp>

namespace ctrlkit::testing {

/// Columns u1, u2, y1, y2, y1_clean, y2_clean.
struct Sys4Record {
  Eigen::MatrixXd u, y, y_clean;
};

inline Sys4Record sys4_record(const std::string& file, Eigen::Index rows = -1) {
  const Eigen::MatrixXd t =
      ctrlkit::identification::subspace::read_table(std::string(CTRLKIT_TEST_DATA_DIR) + "/subspace/" + file);
  const Eigen::Index n = rows < 0 ? t.rows() : rows;
  return {t.topLeftCorner(n, 2), t.block(0, 2, n, 2), t.block(0, 4, n, 2)};
}

/// A chunk source for `identify_subspace_streamed` that reads `r` in chunks of growing, uneven length
/// (1, 4, 13, 40, ... samples) and counts its passes over the record in `passes`.
inline auto growing_chunks(const Sys4Record& r, int& passes) {
  return [&r, &passes](const ctrlkit::identification::subspace::ChunkSink& sink) {
    ++passes;
    for (Eigen::Index k = 0, len = 1; k < r.u.rows(); k += len, len = len * 3 + 1) {
      const Eigen::Index rows = std::min(len, r.u.rows() - k);
      sink(r.u.middleRows(k, rows), r.y.middleRows(k, rows));
    }
  };
}

}  // namespace ctrlkit::testing
