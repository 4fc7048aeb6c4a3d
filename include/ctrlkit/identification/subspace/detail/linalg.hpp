// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Small dense helpers of the subspace module: order selection, rank-aware least squares, orthonormal
// Krylov bases, symmetric square roots and the filter Riccati equation.

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Core>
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

/// Singular value decomposition `A = U diag(values) Vᵀ`, the one SVD of the module: a square matrix goes
/// to a two-sided Jacobi SVD directly, a rectangular one is first reduced by a Householder QR to its
/// k x k triangular factor (k = min(rows, cols)), which is then decomposed. One Jacobi type and one QR
/// type keep the compile cost of every caller low (Eigen's BDCSVD alone costs about 30 s of CPU at
/// -O2, JacobiSVD with its default column-pivoting preconditioner about 11 s; this pair about 6 s), and
/// the Jacobi SVD has small relative errors in the small singular values, which rank decisions need.
struct Svd {
  Eigen::MatrixXd U;       ///< rows x k (rows x rows with `svd_full_u`); empty unless asked for
  Eigen::VectorXd values;  ///< k singular values, descending
  Eigen::MatrixXd V;       ///< cols x k (cols x cols with `svd_full_v`); empty unless asked for
};
inline constexpr unsigned svd_values = 0, svd_u = 1, svd_v = 2, svd_full_u = 4, svd_full_v = 8;

template <class CompiledOnUse = void>
Svd svd(const Eigen::MatrixXd& a, unsigned what = svd_values) {
  using Jacobi = Eigen::JacobiSVD<Eigen::MatrixXd, Eigen::NoQRPreconditioner>;
  const Eigen::Index r = a.rows(), c = a.cols(), k = std::min(r, c);
  const bool want_u = (what & (svd_u | svd_full_u)) != 0, want_v = (what & (svd_v | svd_full_v)) != 0;
  Svd out;
  if (k == 0) {
    out.values.resize(0);
    if (want_u) out.U = (what & svd_full_u) ? Eigen::MatrixXd::Identity(r, r) : Eigen::MatrixXd(r, 0);
    if (want_v) out.V = (what & svd_full_v) ? Eigen::MatrixXd::Identity(c, c) : Eigen::MatrixXd(c, 0);
    return out;
  }
  const bool tall = r >= c;
  // Which factors the square problem needs: U of a tall matrix comes from the Jacobi U, its V from the
  // Jacobi V; for a wide one (decomposed through its transpose's R) the same, with Q applied to V.
  const unsigned opts = (want_u ? Eigen::ComputeFullU : 0) | (want_v ? Eigen::ComputeFullV : 0);
  if (r == c) {
    const Jacobi j(a, opts);
    out.values = j.singularValues();
    if (want_u) out.U = j.matrixU();
    if (want_v) out.V = j.matrixV();
    return out;
  }
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(tall ? a : Eigen::MatrixXd(a.transpose()));
  const Eigen::MatrixXd rk = qr.matrixQR().topRows(k).triangularView<Eigen::Upper>();
  const Jacobi j(tall ? rk : Eigen::MatrixXd(rk.transpose()), opts);
  out.values = j.singularValues();
  const Eigen::Index big = tall ? r : c;                      // the side that Q acts on
  auto lift = [&](const Eigen::MatrixXd& small, bool full) {  // Q [small 0; 0 I] (or Q [small; 0])
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(big, full ? big : k);
    m.topLeftCorner(k, k) = small;
    if (full) m.bottomRightCorner(big - k, big - k).setIdentity();
    return Eigen::MatrixXd(qr.householderQ() * m);
  };
  if (want_u) out.U = tall ? lift(j.matrixU(), (what & svd_full_u) != 0) : Eigen::MatrixXd(j.matrixU());
  if (want_v) out.V = tall ? Eigen::MatrixXd(j.matrixV()) : lift(j.matrixV(), (what & svd_full_v) != 0);
  return out;
}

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
    const Svd d = svd(block, svd_u);
    const Eigen::VectorXd& sv = d.values;
    if (cut < 0.0) cut = rtol * (sv.size() > 0 ? sv(0) : 0.0);
    Eigen::Index r = 0;
    while (r < sv.size() && basis.cols() + r < n && sv(r) > cut && sv(r) > 0.0) ++r;
    if (r == 0) break;
    basis.conservativeResize(Eigen::NoChange, basis.cols() + r);
    basis.rightCols(r) = d.U.leftCols(r);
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
