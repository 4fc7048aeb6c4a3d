// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Helpers shared by the PDE-FIND tests: the bad-input expectation and the reference-data reader.

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/identification/pde.hpp>

#include "support/test_support.hpp"

namespace pde_test {

namespace pde = ctrlkit::identification::pde;

// A comma-separated matrix (one row a line).
inline Eigen::MatrixXd read_csv(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot open " << path;
  std::vector<std::vector<double>> rows;
  std::string line, cell;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    rows.emplace_back();
    while (std::getline(ss, cell, ',')) rows.back().push_back(std::stod(cell));
  }
  Eigen::MatrixXd m(Eigen::Index(rows.size()), rows.empty() ? 0 : Eigen::Index(rows[0].size()));
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < rows[i].size(); ++j) m(Eigen::Index(i), Eigen::Index(j)) = rows[i][j];
  return m;
}

// tests/data/pdefind/NAME_*.csv as field data (complex if NAME_u_re.csv is used).
inline pde::FieldData load_reference(const std::string& name, bool complex_field) {
  const std::string base = std::string(CTRLKIT_TEST_DATA_DIR) + "/pdefind/" + name;
  const Eigen::VectorXd x = read_csv(base + "_x.csv").col(0), t = read_csv(base + "_t.csv").col(0);
  if (complex_field)
    return pde::FieldData::complex(x, t, {read_csv(base + "_u_re.csv")}, {read_csv(base + "_u_im.csv")});
  return pde::FieldData(x, t, {read_csv(base + "_u.csv")});
}

// exp(sin(s)) and its derivatives of order 0..4 (f' = cos f, f'' = (cos^2 - sin) f,
// f''' = (cos^3 - 3 sin cos - cos) f, f'''' = (cos^4 - 6 sin cos^2 - 4 cos^2 + 3 sin^2 + sin) f).
inline double exp_sin(double s, int order) {
  const double c = std::cos(s), n = std::sin(s), f = std::exp(n);
  switch (order) {
    case 0:
      return f;
    case 1:
      return c * f;
    case 2:
      return (c * c - n) * f;
    case 3:
      return (c * c * c - 3.0 * n * c - c) * f;
    default:
      return (c * c * c * c - 6.0 * n * c * c - 4.0 * c * c + 3.0 * n * n + n) * f;
  }
}

}  // namespace pde_test
