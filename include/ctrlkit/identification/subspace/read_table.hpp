// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Reader of numeric I/O records: one sample per line, values separated by whitespace or commas.

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>

namespace ctrlkit::identification::subspace {

/// Reads a numeric table (samples as rows). Values are separated by whitespace and/or commas; empty
/// lines, lines starting with `#` or `%`, and a first line that is not numeric (a header) are skipped.
/// \param path file to read.
/// \return rows x columns matrix.
/// \throws ctrlkit::invalid_argument if the file cannot be opened, is empty, or rows differ in length.
template <class CompiledOnUse = void>
[[nodiscard]] Eigen::MatrixXd read_table(const std::string& path) {
  constexpr const char* fn = "ctrlkit::identification::subspace::read_table";
  std::ifstream in(path);
  CTRLKIT_REQUIRE(in.good(), fn, "cannot open '", path, "'");
  std::vector<double> values;
  Eigen::Index cols = -1, rows = 0, line_no = 0;
  std::string line;
  while (std::getline(in, line)) {
    ++line_no;
    for (char& ch : line)
      if (ch == ',' || ch == ';' || ch == '\t' || ch == '\r') ch = ' ';
    const std::size_t first = line.find_first_not_of(' ');
    if (first == std::string::npos || line[first] == '#' || line[first] == '%') continue;
    std::istringstream ls(line);
    std::vector<double> row;
    std::string tok;
    bool numeric = true;
    while (ls >> tok) {
      std::size_t used = 0;
      double v = 0.0;
      try {
        v = std::stod(tok, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != tok.size()) {
        numeric = false;
        break;
      }
      row.push_back(v);
    }
    if (!numeric) {
      CTRLKIT_REQUIRE(rows == 0, fn, "'", path, "' line ", line_no, ": not a number");
      continue;  // header
    }
    if (cols < 0) cols = static_cast<Eigen::Index>(row.size());
    CTRLKIT_REQUIRE(static_cast<Eigen::Index>(row.size()) == cols, fn, "'", path, "' line ", line_no,
                    ": expected ", cols, " values, got ", row.size());
    values.insert(values.end(), row.begin(), row.end());
    ++rows;
  }
  CTRLKIT_REQUIRE(rows > 0 && cols > 0, fn, "'", path, "' holds no numeric rows");
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      values.data(), rows, cols);
}

}  // namespace ctrlkit::identification::subspace
