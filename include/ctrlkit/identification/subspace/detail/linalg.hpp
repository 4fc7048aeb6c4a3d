// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Small dense helpers of the subspace module: rank-aware least squares, symmetric square roots
// and the filter Riccati equation.

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>

namespace ctrlkit::detail {

/// Minimum-norm least-squares solution X of `A X = B`, treating pivots below `rtol * max pivot` as zero.
inline Eigen::MatrixXd lstsq(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double rtol) {
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod;
  cod.setThreshold(rtol);
  cod.compute(a);
  return cod.solve(b);
}

/// `S^{1/2}` and the pseudo-inverse `S^{-1/2}` of a symmetric positive semidefinite matrix
/// (eigenvalues below `rtol * max` are treated as zero).
struct SymmetricRoots {
  Eigen::MatrixXd sqrt;
  Eigen::MatrixXd inv_sqrt;
};
inline SymmetricRoots symmetric_roots(const Eigen::MatrixXd& s, double rtol) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (s + s.transpose()));
  const Eigen::VectorXd lam = es.eigenvalues();
  const double cut = rtol * std::max(lam.cwiseAbs().maxCoeff(), 0.0);
  Eigen::VectorXd r(lam.size()), ri(lam.size());
  for (Eigen::Index i = 0; i < lam.size(); ++i) {
    const bool keep = lam(i) > cut && lam(i) > 0.0;
    r(i) = keep ? std::sqrt(lam(i)) : 0.0;
    ri(i) = keep ? 1.0 / r(i) : 0.0;
  }
  const Eigen::MatrixXd& v = es.eigenvectors();
  return {v * r.asDiagonal() * v.transpose(), v * ri.asDiagonal() * v.transpose()};
}

/// Result of the filter Riccati equation.
struct FilterRiccati {
  Eigen::MatrixXd P;    ///< stabilising solution
  Eigen::MatrixXd K;    ///< Kalman gain (A P C' + S)(C P C' + R)^{-1}
  Eigen::MatrixXd Re;   ///< innovation covariance C P C' + R
  double residual = 0;  ///< max-abs residual of the Riccati equation relative to max(1, |P|)
  bool converged = false;
};

/// Stabilising solution of `P = A P Aᵀ + Q - (A P Cᵀ + S)(C P Cᵀ + R)^{-1}(A P Cᵀ + S)ᵀ` by the
/// structured doubling algorithm, after removing the cross term S. R must be positive definite.
inline FilterRiccati solve_filter_riccati(const Eigen::MatrixXd& a, const Eigen::MatrixXd& c,
                                          const Eigen::MatrixXd& q, const Eigen::MatrixXd& s,
                                          const Eigen::MatrixXd& r) {
  const Eigen::Index n = a.rows();
  FilterRiccati out;
  const Eigen::LLT<Eigen::MatrixXd> rl(r);
  const Eigen::MatrixXd sri = rl.solve(s.transpose()).transpose();  // S R^{-1}
  const Eigen::MatrixXd abar = a - sri * c;
  Eigen::MatrixXd qbar = q - sri * s.transpose();
  qbar = 0.5 * (qbar + qbar.transpose()).eval();
  {  // keep Q̄ positive semidefinite (estimated covariances can be slightly indefinite)
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(qbar);
    qbar = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).asDiagonal() * es.eigenvectors().transpose();
  }
  Eigen::MatrixXd ak = abar.transpose();
  Eigen::MatrixXd gk = c.transpose() * rl.solve(c);
  Eigen::MatrixXd hk = qbar;
  const Eigen::MatrixXd eye = Eigen::MatrixXd::Identity(n, n);
  for (int it = 0; it < 100; ++it) {
    const Eigen::PartialPivLU<Eigen::MatrixXd> w(eye + gk * hk);
    const Eigen::MatrixXd wa = w.solve(ak);  // W^{-1} A_k
    const Eigen::MatrixXd wg = w.solve(gk);  // W^{-1} G_k
    Eigen::MatrixXd hn = hk + ak.transpose() * hk * wa;
    gk = gk + ak * wg * ak.transpose();
    ak = ak * wa;
    hn = 0.5 * (hn + hn.transpose()).eval();
    gk = 0.5 * (gk + gk.transpose()).eval();
    const double change = (hn - hk).cwiseAbs().maxCoeff();
    hk = hn;
    if (!hk.allFinite()) break;
    if (change <= 1e-14 * std::max(1.0, hk.cwiseAbs().maxCoeff())) {
      out.converged = true;
      break;
    }
  }
  out.P = hk;
  out.Re = c * hk * c.transpose() + r;
  const Eigen::MatrixXd apc = a * hk * c.transpose() + s;
  out.K = out.Re.llt().solve(apc.transpose()).transpose();
  const Eigen::MatrixXd res = a * hk * a.transpose() + q - out.K * apc.transpose() - hk;
  out.residual = res.cwiseAbs().maxCoeff() / std::max(1.0, hk.cwiseAbs().maxCoeff());
  out.converged = out.converged && hk.allFinite();
  return out;
}

}  // namespace ctrlkit::detail
