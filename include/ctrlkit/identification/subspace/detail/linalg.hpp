// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Small dense helpers of the subspace module: order selection, rank-aware least squares, orthonormal
// Krylov bases, symmetric square roots and the filter Riccati equation.

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>

namespace ctrlkit::detail {

/// Order from singular values: the n in 1..n_max that maximises log(σ_n / σ_{n+1}), ignoring
/// values below `rtol σ_1` (any such value ends the search, giving the numerical rank).
template <class CompiledOnUse = void>
Eigen::Index choose_order(const Eigen::VectorXd& sv, Eigen::Index n_max, double rtol) {
  const double floor = std::max(sv(0) * rtol, std::numeric_limits<double>::min());
  Eigen::Index best = 1;
  double gap = -1.0;
  for (Eigen::Index n = 1; n <= n_max && n < sv.size(); ++n) {
    if (sv(n - 1) <= floor) break;
    const double g = sv(n) <= floor ? std::numeric_limits<double>::infinity() : std::log(sv(n - 1) / sv(n));
    if (g > gap) {
      gap = g;
      best = n;
    }
    if (sv(n) <= floor) break;
  }
  return best;
}

/// Minimum-norm least-squares solution X of `A X = B`, treating pivots below `rtol * max pivot` as zero.
template <class CompiledOnUse = void>
Eigen::MatrixXd lstsq(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double rtol) {
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod;
  cod.setThreshold(rtol);
  cod.compute(a);
  return cod.solve(b);
}

/// Orthonormal basis (n x r) of the smallest A-invariant subspace containing range(B), the
/// reachable subspace of (A, B), by the orthogonal staircase: each new block `A V_k` is
/// orthogonalised against the basis so far (twice, classical Gram–Schmidt needs it) and its
/// directions are kept by an SVD. B's directions count when their singular value exceeds
/// `rtol ‖B‖₂`, later ones when it exceeds `rtol ‖A‖_F` (each block relative to the matrix that made it).
template <class CompiledOnUse = void>
Eigen::MatrixXd krylov_basis(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double rtol) {
  const Eigen::Index n = a.rows();
  Eigen::MatrixXd basis(n, 0);
  Eigen::MatrixXd block = b;
  double cut = -1.0;  // set from B's largest singular value
  const double cut_a = rtol * a.norm();
  while (basis.cols() < n && block.cols() > 0) {
    for (int pass = 0; pass < 2; ++pass) block -= basis * (basis.transpose() * block);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(block, Eigen::ComputeThinU);
    const Eigen::VectorXd& sv = svd.singularValues();
    if (cut < 0.0) cut = rtol * (sv.size() > 0 ? sv(0) : 0.0);
    Eigen::Index r = 0;
    while (r < sv.size() && basis.cols() + r < n && sv(r) > cut && sv(r) > 0.0) ++r;
    if (r == 0) break;
    basis.conservativeResize(Eigen::NoChange, basis.cols() + r);
    basis.rightCols(r) = svd.matrixU().leftCols(r);
    block = a * basis.rightCols(r);
    cut = cut_a;
  }
  return basis;
}

/// `S^{1/2}` and the pseudo-inverse `S^{-1/2}` of a symmetric positive semidefinite matrix
/// (eigenvalues below `rtol * max` are treated as zero).
struct SymmetricRoots {
  Eigen::MatrixXd sqrt;
  Eigen::MatrixXd inv_sqrt;
};
template <class CompiledOnUse = void>
SymmetricRoots symmetric_roots(const Eigen::MatrixXd& s, double rtol) {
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
template <class CompiledOnUse = void>
FilterRiccati solve_filter_riccati(const Eigen::MatrixXd& a, const Eigen::MatrixXd& c,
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
