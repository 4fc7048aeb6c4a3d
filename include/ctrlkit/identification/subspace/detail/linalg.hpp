// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Small dense helpers of the subspace module: rank-aware least squares, symmetric square roots and the
// filter Riccati equation, beside the realization tools' order choice, SVD and Krylov bases.

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/QR>
#include <Eigen/SVD>

#include <ctrlkit/lti/detail/linalg.hpp>

namespace ctrlkit::detail {

// The order choice and the SVD are those of the realization tools (lti/detail/linalg.hpp): one SVD
// type for both modules, compiled once in a program that uses both.
using lti::detail::choose_order;
using lti::detail::krylov_basis;
using lti::detail::Svd;
using lti::detail::svd;
using lti::detail::svd_full_u;
using lti::detail::svd_full_v;
using lti::detail::svd_u;
using lti::detail::svd_v;
using lti::detail::svd_values;

/// Number of singular values above `rtol` times the largest (and above zero).
template <class CompiledOnUse = void>
Eigen::Index numerical_rank(const Eigen::VectorXd& sv, double rtol) {
  Eigen::Index rank = 0;
  const double cut = sv.size() > 0 ? rtol * sv(0) : 0.0;
  while (rank < sv.size() && sv(rank) > cut && sv(rank) > 0.0) ++rank;
  return rank;
}

/// Minimum-norm least-squares solution X of `A X = B`, treating singular values of A below `rtol` times
/// the largest as zero (`detail::svd`).
template <class CompiledOnUse = void>
Eigen::MatrixXd lstsq(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double rtol) {
  const Svd d = svd(a, svd_u | svd_v);
  const Eigen::Index rank = numerical_rank(d.values, rtol);
  return d.V.leftCols(rank) *
         (d.values.head(rank).cwiseInverse().asDiagonal() * (d.U.leftCols(rank).transpose() * b));
}

/// X with `X T = B` for a square lower-triangular T: by substitution when T is known to be nonsingular
/// (`nonsingular`, e.g. a Cholesky factor whose pivots passed a threshold), otherwise the minimum-norm
/// least-squares X of `Tᵀ Xᵀ = Bᵀ` with the rank threshold `rtol` (`lstsq`).
template <class CompiledOnUse = void>
Eigen::MatrixXd right_divide_lower(const Eigen::MatrixXd& b, const Eigen::MatrixXd& t, bool nonsingular,
                                   double rtol) {
  if (!nonsingular) return lstsq(t.transpose(), b.transpose(), rtol).transpose();
  Eigen::MatrixXd x = b;
  t.triangularView<Eigen::Lower>().solveInPlace<Eigen::OnTheRight>(x);
  return x;
}

/// Symmetric part `(S + Sᵀ)/2` decomposed as `V diag(σ) Vᵀ = |S|` (the SVD of a symmetric matrix; for a
/// positive semidefinite S, |S| = S and this is its eigendecomposition).
template <class CompiledOnUse = void>
Svd symmetric_abs(const Eigen::MatrixXd& s) {
  return svd(0.5 * (s + s.transpose()), svd_u | svd_v);
}

/// The positive semidefinite part `(S + |S|)/2` of a symmetric S (negative eigenvalues set to zero).
template <class CompiledOnUse = void>
Eigen::MatrixXd psd_part(const Eigen::MatrixXd& s) {
  const Svd d = symmetric_abs(s);
  const Eigen::MatrixXd sym = 0.5 * (s + s.transpose());
  Eigen::MatrixXd out = 0.5 * (sym + d.V * d.values.asDiagonal() * d.V.transpose());
  return 0.5 * (out + out.transpose());
}

/// `S^{1/2}` and the pseudo-inverse `S^{-1/2}` of a symmetric positive semidefinite matrix
/// (eigenvalues below `rtol * max` are treated as zero).
struct SymmetricRoots {
  Eigen::MatrixXd sqrt;
  Eigen::MatrixXd inv_sqrt;
};
template <class CompiledOnUse = void>
SymmetricRoots symmetric_roots(const Eigen::MatrixXd& s, double rtol) {
  const Svd d = symmetric_abs(s);  // S is a Gram matrix: |S| = S up to rounding
  const Eigen::Index rank = numerical_rank(d.values, rtol);
  const Eigen::VectorXd r = d.values.head(rank).cwiseSqrt();
  const Eigen::MatrixXd v = d.V.leftCols(rank);
  return {v * r.asDiagonal() * v.transpose(), v * r.cwiseInverse().asDiagonal() * v.transpose()};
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
  // Q̄ kept positive semidefinite (estimated covariances can be slightly indefinite).
  const Eigen::MatrixXd qbar = psd_part(q - sri * s.transpose());
  Eigen::MatrixXd ak = abar.transpose();
  Eigen::MatrixXd gk = c.transpose() * rl.solve(c);
  Eigen::MatrixXd hk = qbar;
  const Eigen::MatrixXd eye = Eigen::MatrixXd::Identity(n, n);
  for (int it = 0; it < 100; ++it) {
    // W = I + G_k H_k is nonsingular (G_k, H_k are positive semidefinite); a Householder QR solves with it,
    // the decomposition type the module's SVD already compiles (an LU would be one more).
    const Eigen::MatrixXd wk = eye + gk * hk;
    const Eigen::HouseholderQR<Eigen::MatrixXd> w(wk);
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
