// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Small dense helpers of the subspace module: rank-aware least squares, symmetric square roots and the
// filter Riccati equation, beside the realization tools' order choice, SVD and Krylov bases.

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>
#include <Eigen/QR>
#include <Eigen/SVD>

#include <ctrlkit/lti/detail/linalg.hpp>

namespace ctrlkit::detail {

// The order choice and the SVD are those of the realization tools (lti/detail/linalg.hpp): one SVD
// type for both modules, compiled once in a program that uses both.
using lti::detail::apply_householder_q;
using lti::detail::cholesky;
using lti::detail::cholesky_solve;
using lti::detail::choose_order;
using lti::detail::krylov_basis;
using lti::detail::lu_solve;
using lti::detail::multiply;
using lti::detail::multiply_transposed;
using lti::detail::scale_columns;
using lti::detail::scale_rows;
using lti::detail::Svd;
using lti::detail::svd;
using lti::detail::svd_full_u;
using lti::detail::svd_full_v;
using lti::detail::svd_u;
using lti::detail::svd_v;
using lti::detail::svd_values;
using lti::detail::transposed;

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
  const Eigen::VectorXd inv = d.values.head(rank).cwiseInverse();
  return multiply(d.V.leftCols(rank), scale_rows(multiply(transposed(d.U.leftCols(rank)), b), inv));
}

/// X with `X T = B` for a square lower-triangular T: by substitution when T is known to be nonsingular
/// (`nonsingular`, e.g. a Cholesky factor whose pivots passed a threshold), otherwise the minimum-norm
/// least-squares X of `Tᵀ Xᵀ = Bᵀ` with the rank threshold `rtol` (`lstsq`).
template <class CompiledOnUse = void>
Eigen::MatrixXd right_divide_lower(const Eigen::MatrixXd& b, const Eigen::MatrixXd& t, bool nonsingular,
                                   double rtol) {
  if (!nonsingular) return transposed(lstsq(transposed(t), transposed(b), rtol));
  Eigen::MatrixXd x = b;
  t.triangularView<Eigen::Lower>().solveInPlace<Eigen::OnTheRight>(x);
  return x;
}

/// `(S + Sᵀ)/2` of a square S.
template <class CompiledOnUse = void>
Eigen::MatrixXd symmetric_part(const Eigen::MatrixXd& s) {
  Eigen::MatrixXd out(s.rows(), s.cols());
  for (Eigen::Index j = 0; j < s.cols(); ++j)
    for (Eigen::Index i = 0; i < s.rows(); ++i) out(i, j) = 0.5 * (s(i, j) + s(j, i));
  return out;
}

/// Symmetric part `(S + Sᵀ)/2` decomposed as `V diag(σ) Vᵀ = |S|` (the SVD of a symmetric matrix; for a
/// positive semidefinite S, |S| = S and this is its eigendecomposition).
template <class CompiledOnUse = void>
Svd symmetric_abs(const Eigen::MatrixXd& s) {
  return svd(symmetric_part(s), svd_u | svd_v);
}

/// The positive semidefinite part `(S + |S|)/2` of a symmetric S (negative eigenvalues set to zero).
template <class CompiledOnUse = void>
Eigen::MatrixXd psd_part(const Eigen::MatrixXd& s) {
  const Svd d = symmetric_abs(s);
  const Eigen::MatrixXd sym = symmetric_part(s);
  const Eigen::MatrixXd out = 0.5 * (sym + multiply_transposed(scale_columns(d.V, d.values), d.V));
  return symmetric_part(out);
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
  return {multiply_transposed(scale_columns(v, r), v),
          multiply_transposed(scale_columns(v, r.cwiseInverse()), v)};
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
  Eigen::MatrixXd rl;
  if (!cholesky(r, rl)) {  // R not positive definite: the caller's precondition; no solution
    out.P = out.K = out.Re = Eigen::MatrixXd::Constant(n, n, std::numeric_limits<double>::quiet_NaN());
    out.residual = std::numeric_limits<double>::infinity();
    return out;
  }
  const Eigen::MatrixXd sri = transposed(cholesky_solve(rl, transposed(s)));  // S R^{-1}
  const Eigen::MatrixXd abar = a - multiply(sri, c);
  // Q̄ kept positive semidefinite (estimated covariances can be slightly indefinite).
  const Eigen::MatrixXd qbar = psd_part(q - multiply_transposed(sri, s));
  Eigen::MatrixXd ak = transposed(abar);
  Eigen::MatrixXd gk = multiply(transposed(c), cholesky_solve(rl, c));
  Eigen::MatrixXd hk = qbar;
  const Eigen::MatrixXd eye = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd rhs(n, 2 * n);
  for (int it = 0; it < 100; ++it) {
    // W = I + G_k H_k is nonsingular (G_k, H_k are positive semidefinite, so the eigenvalues of G_k H_k
    // are real and >= 0): one LU with partial pivoting solves for both right-hand sides.
    const Eigen::MatrixXd wk = eye + multiply(gk, hk);
    rhs.leftCols(n) = ak;
    rhs.rightCols(n) = gk;
    const Eigen::MatrixXd sol = lu_solve(wk, rhs);
    const Eigen::MatrixXd wa = sol.leftCols(n);   // W^{-1} A_k
    const Eigen::MatrixXd wg = sol.rightCols(n);  // W^{-1} G_k
    Eigen::MatrixXd hn = hk + multiply(transposed(ak), multiply(hk, wa));
    gk = gk + multiply_transposed(multiply(ak, wg), ak);
    ak = multiply(ak, wa);
    hn = symmetric_part(hn);
    gk = symmetric_part(gk);
    const double change = (hn - hk).cwiseAbs().maxCoeff();
    hk = hn;
    if (!hk.allFinite()) break;
    if (change <= 1e-14 * std::max(1.0, hk.cwiseAbs().maxCoeff())) {
      out.converged = true;
      break;
    }
  }
  out.P = hk;
  const Eigen::MatrixXd hct = multiply_transposed(hk, c);  // P Cᵀ
  out.Re = multiply(c, hct) + r;
  const Eigen::MatrixXd apc = multiply(a, hct) + s;
  Eigen::MatrixXd rel;
  if (!cholesky(out.Re, rel)) {
    out.K = Eigen::MatrixXd::Constant(n, c.rows(), std::numeric_limits<double>::quiet_NaN());
    out.residual = std::numeric_limits<double>::infinity();
    out.converged = false;
    return out;
  }
  out.K = transposed(cholesky_solve(rel, transposed(apc)));
  const Eigen::MatrixXd res =
      multiply_transposed(multiply(a, hk), a) + q - multiply_transposed(out.K, apc) - hk;
  out.residual = res.cwiseAbs().maxCoeff() / std::max(1.0, hk.cwiseAbs().maxCoeff());
  out.converged = out.converged && hk.allFinite();
  return out;
}

}  // namespace ctrlkit::detail
