// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Readers for the SINDy reference files in tests/data/sindy (see its README for provenance).

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace ctrlkit::testing::sindy {

/// tests/data/sindy/<name>.
inline std::string data_path(const std::string& name) {
  return std::string(CTRLKIT_TEST_DATA_DIR) + "/sindy/" + name;
}

/// A numeric CSV with '#' comment lines, as a rows x columns matrix (empty when the file is missing).
inline Eigen::MatrixXd read_csv(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<double> r;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) r.push_back(std::stod(cell));
    rows.push_back(std::move(r));
  }
  Eigen::MatrixXd m(Eigen::Index(rows.size()), rows.empty() ? 0 : Eigen::Index(rows[0].size()));
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) m(i, j) = rows[std::size_t(i)][std::size_t(j)];
  return m;
}

/// The 2-D numeric array stored under `key` in a JSON file (e.g. "coefficients": [[...], ...]),
/// as rows x columns; empty when absent.
inline Eigen::MatrixXd read_json_matrix(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string s = buf.str();
  std::size_t pos = s.find("\"" + key + "\"");
  if (pos == std::string::npos) return {};
  pos = s.find('[', pos);
  std::vector<std::vector<double>> rows;
  int depth = 0;
  for (std::size_t i = pos; i < s.size(); ++i) {
    const char c = s[i];
    if (c == '[') {
      if (++depth == 2) rows.emplace_back();
    } else if (c == ']') {
      if (--depth == 0) break;
    } else if (depth == 2 && (c == '-' || (c >= '0' && c <= '9'))) {
      std::size_t used = 0;
      rows.back().push_back(std::stod(s.substr(i), &used));
      i += used - 1;
    }
  }
  Eigen::MatrixXd m(Eigen::Index(rows.size()), rows.empty() ? 0 : Eigen::Index(rows[0].size()));
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) m(i, j) = rows[std::size_t(i)][std::size_t(j)];
  return m;
}

}  // namespace ctrlkit::testing::sindy
