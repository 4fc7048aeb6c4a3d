// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Fixed-step RK4 trajectories of small models, for SINDy tests that need data other than the
// reference files (the CVODE simulator is a separate module).

#include <functional>

#include <Eigen/Core>

namespace ctrlkit::testing::sindy {

/// Samples z_k = (x(t_k), u(t_k)) for t_k = k dt, k < n, of x' = f(x, u(t)) from x0, integrated by RK4
/// with `sub` substeps per sample (u is evaluated at the RK4 stage times). Rows = samples.
inline Eigen::MatrixXd rk4_samples(
    const std::function<Eigen::VectorXd(const Eigen::VectorXd&, const Eigen::VectorXd&)>& f,
    const std::function<Eigen::VectorXd(double)>& u, Eigen::VectorXd x, double dt, Eigen::Index n,
    int sub = 4) {
  const Eigen::Index nx = x.size(), nu = u(0.0).size();
  Eigen::MatrixXd z(n, nx + nu);
  const double h = dt / sub;
  double t = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    z.row(k).head(nx) = x.transpose();
    z.row(k).tail(nu) = u(t).transpose();
    for (int s = 0; s < sub; ++s) {
      const Eigen::VectorXd k1 = f(x, u(t));
      const Eigen::VectorXd k2 = f(x + 0.5 * h * k1, u(t + 0.5 * h));
      const Eigen::VectorXd k3 = f(x + 0.5 * h * k2, u(t + 0.5 * h));
      const Eigen::VectorXd k4 = f(x + h * k3, u(t + h));
      x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      t += h;
    }
    t = double(k + 1) * dt;
  }
  return z;
}

}  // namespace ctrlkit::testing::sindy
