// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Test data of the subspace tests: the sys4 records under tests/data/subspace (see its README).

#include <string>

#include <Eigen/Core>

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

}  // namespace ctrlkit::testing
