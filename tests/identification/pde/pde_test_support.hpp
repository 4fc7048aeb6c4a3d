// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Helpers shared by the PDE-FIND tests: the bad-input expectation and the reference-data reader.

#include <cmath>
#include <fstream>
#include <numbers>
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

inline constexpr double alpha_true = -0.5, beta_true = 0.05, gamma_true = -0.02;

// u = sum_k a_k exp(-beta k^2 t) cos(k x + (alpha k - gamma k^3) t + phi_k) solves
// u_t = alpha u_x + beta u_xx + gamma u_xxx exactly (each mode e^{ikx + lambda t} with
// lambda = alpha (ik) + beta (ik)^2 + gamma (ik)^3). x: 64 points of [0, 2 pi) (periodic: spectral
// derivatives exact to rounding for wavenumbers < 32); t: 61 points of [0, 0.6].
inline pde::FieldData manufactured_linear_field() {
  const Eigen::Index nx = 64, nt = 61;
  const Eigen::VectorXd x =
      Eigen::VectorXd::LinSpaced(nx, 0.0, 2.0 * std::numbers::pi * double(nx - 1) / double(nx));
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(nt, 0.0, 0.6);
  const double a[3] = {1.0, 0.6, 0.3}, phi[3] = {0.0, 1.0, 2.0};
  const int k[3] = {1, 2, 4};
  Eigen::MatrixXd u = Eigen::MatrixXd::Zero(nx, nt);
  for (Eigen::Index i = 0; i < nx; ++i)
    for (Eigen::Index j = 0; j < nt; ++j)
      for (int m = 0; m < 3; ++m) {
        const double km = k[m];
        u(i, j) += a[m] * std::exp(-beta_true * km * km * t(j)) *
                   std::cos(km * x(i) + (alpha_true * km - gamma_true * km * km * km) * t(j) + phi[m]);
      }
  return pde::FieldData(x, t, {u});
}

}  // namespace pde_test
