// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The reference Lorenz trajectory with seeded Gaussian noise, for the robustness tests.

#include <cstdint>
#include <random>

#include <Eigen/Core>

#include "identification/sindy/sindy_test_data.hpp"

namespace ctrlkit::testing::sindy {

/// States of lorenz_N<n>.csv plus white Gaussian noise of standard deviation `level` times each
/// column's standard deviation (z's mean of ~23 does not count as signal).
inline Eigen::MatrixXd noisy_lorenz(int n, double level, std::uint64_t seed) {
  Eigen::MatrixXd x = read_csv(data_path("lorenz_N" + std::to_string(n) + ".csv")).middleCols(1, 3);
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (Eigen::Index j = 0; j < x.cols(); ++j) {
    const double rms = std::sqrt((x.col(j).array() - x.col(j).mean()).square().sum() / double(x.rows()));
    for (Eigen::Index i = 0; i < x.rows(); ++i) x(i, j) += level * rms * normal(gen);
  }
  return x;
}

/// Max relative error max |xi - truth| / max |truth| (one number per fit, reported by the tests).
inline double relative_error(const Eigen::MatrixXd& xi, const Eigen::MatrixXd& truth) {
  return (xi - truth).cwiseAbs().maxCoeff() / truth.cwiseAbs().maxCoeff();
}

}  // namespace ctrlkit::testing::sindy
