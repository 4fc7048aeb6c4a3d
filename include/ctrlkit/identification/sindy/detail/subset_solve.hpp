// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Ridge / least-squares solves restricted to a subset of features, from the Gram matrices.

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <ctrlkit/core/on_use.hpp>

namespace ctrlkit::detail {

/// Solution of one restricted normal-equation solve.
struct SubsetSolve {
  Eigen::VectorXd w;            ///< coefficients on the subset
  double rcond = 1.0;           ///< reciprocal condition estimate of the scaled (G_SS + alpha I)
  bool rank_deficient = false;  ///< the scaled matrix was singular to working precision
};

/// Indices j with mask(j) true.
template <class CompiledOnUse = void>
std::vector<int> support_indices(
    const Eigen::Ref<const on_use_t<Eigen::Array<bool, Eigen::Dynamic, 1>, CompiledOnUse>>& mask) {
  std::vector<int> idx;
  for (int j = 0; j < int(mask.size()); ++j)
    if (mask(j)) idx.push_back(j);
  return idx;
}

/// The minimum-norm least-squares solution X of min ||A X - B|| (every column of B) and the numerical
/// rank of A: a complete orthogonal decomposition written out in loops over `MatrixXd` (column-pivoted
/// Householder QR, A P = Q [R11 R12; 0 0] with R11 r x r, then for r < cols an unpivoted Householder QR
/// of [R11 R12]^T, the minimum-norm solution of the r x cols system). The rank counts the pivots
/// |R_kk| > eps min(rows, cols) max_k |R_kk|, Eigen's default threshold for `ColPivHouseholderQR` and
/// `CompleteOrthogonalDecomposition`, whose result this is up to rounding. The one QR-type solve of
/// SINDy (singular normal equations, QR refits, Savitzky-Golay weights): plain loops instead of Eigen's
/// decomposition, Householder-sequence and blocked-update templates, which cost every program that
/// calls a fit several seconds to compile.
struct MinNormSolve {
  Eigen::MatrixXd x;      ///< cols(A) x cols(B)
  Eigen::Index rank = 0;  ///< numerical rank of A
};

/// Householder reflection I - tau v v^T (v(0) = 1) mapping a(k.., col) to (beta, 0, ...): overwrites
/// a(k+1.., col) with v(1..) and returns {tau, beta} (tau = 0: nothing to do).
template <class CompiledOnUse = void>
std::pair<double, double> make_householder(on_use_t<Eigen::MatrixXd, CompiledOnUse>& a, Eigen::Index k,
                                           Eigen::Index col) {
  const Eigen::Index m = a.rows();
  double tail = 0.0;
  for (Eigen::Index i = k + 1; i < m; ++i) tail += a(i, col) * a(i, col);
  const double c0 = a(k, col);
  if (tail == 0.0) return {0.0, c0};
  const double beta = c0 >= 0.0 ? -std::sqrt(c0 * c0 + tail) : std::sqrt(c0 * c0 + tail);
  for (Eigen::Index i = k + 1; i < m; ++i) a(i, col) /= c0 - beta;
  return {(beta - c0) / beta, beta};
}

/// Applies I - tau v v^T (v(0) = 1, v(1..) in h(k+1.., hcol)) to rows k.. of columns c0..c1-1 of `x`.
template <class CompiledOnUse = void>
void apply_householder(const on_use_t<Eigen::MatrixXd, CompiledOnUse>& h, Eigen::Index k, Eigen::Index hcol,
                       double tau, on_use_t<Eigen::MatrixXd, CompiledOnUse>& x, Eigen::Index c0,
                       Eigen::Index c1) {
  if (tau == 0.0) return;
  const Eigen::Index m = h.rows();
  for (Eigen::Index j = c0; j < c1; ++j) {
    double s = x(k, j);
    for (Eigen::Index i = k + 1; i < m; ++i) s += h(i, hcol) * x(i, j);
    s *= tau;
    x(k, j) -= s;
    for (Eigen::Index i = k + 1; i < m; ++i) x(i, j) -= s * h(i, hcol);
  }
}

/// See `MinNormSolve`.
/// `relative_threshold` > 0 replaces eps min(rows, cols) in the rank decision.
template <class CompiledOnUse = void>
MinNormSolve min_norm_solve(on_use_t<Eigen::MatrixXd, CompiledOnUse> a,
                            on_use_t<Eigen::MatrixXd, CompiledOnUse> b, double relative_threshold = 0.0) {
  const Eigen::Index m = a.rows(), n = a.cols(), nb = b.cols(), d = std::min(m, n);
  std::vector<Eigen::Index> perm(static_cast<std::size_t>(n));
  for (Eigen::Index j = 0; j < n; ++j) perm[std::size_t(j)] = j;
  std::vector<double> diag(static_cast<std::size_t>(d));
  double max_pivot = 0.0;
  for (Eigen::Index k = 0; k < d; ++k) {
    Eigen::Index best = k;  // the remaining column of largest norm (rows k..)
    double best_norm = -1.0;
    for (Eigen::Index j = k; j < n; ++j) {
      double s = 0.0;
      for (Eigen::Index i = k; i < m; ++i) s += a(i, j) * a(i, j);
      if (s > best_norm) best_norm = s, best = j;
    }
    if (best != k) {
      for (Eigen::Index i = 0; i < m; ++i) std::swap(a(i, k), a(i, best));
      std::swap(perm[std::size_t(k)], perm[std::size_t(best)]);
    }
    const auto [tau, beta] = make_householder<CompiledOnUse>(a, k, k);
    apply_householder<CompiledOnUse>(a, k, k, tau, a, k + 1, n);
    apply_householder<CompiledOnUse>(a, k, k, tau, b, 0, nb);
    a(k, k) = beta;
    diag[std::size_t(k)] = std::abs(beta);
    max_pivot = std::max(max_pivot, std::abs(beta));
  }
  MinNormSolve out;
  const double limit =
      max_pivot *
      (relative_threshold > 0.0 ? relative_threshold : std::numeric_limits<double>::epsilon() * double(d));
  while (out.rank < d && diag[std::size_t(out.rank)] > limit) ++out.rank;
  const Eigen::Index r = out.rank;
  on_use_t<Eigen::MatrixXd, CompiledOnUse> y = on_use_t<Eigen::MatrixXd, CompiledOnUse>::Zero(n, nb);
  if (r == n) {  // R11 y = (Q^T B)(0..r)
    for (Eigen::Index c = 0; c < nb; ++c)
      for (Eigen::Index i = r - 1; i >= 0; --i) {
        double s = b(i, c);
        for (Eigen::Index j = i + 1; j < r; ++j) s -= a(i, j) * y(j, c);
        y(i, c) = s / a(i, i);
      }
  } else if (r > 0) {  // [R11 R12] y = c, minimum norm: [R11 R12]^T = Q2 [R2; 0], y = Q2 [R2^-T c; 0]
    on_use_t<Eigen::MatrixXd, CompiledOnUse> w(n, r);
    for (Eigen::Index i = 0; i < r; ++i)
      for (Eigen::Index j = 0; j < n; ++j) w(j, i) = j >= i ? a(i, j) : 0.0;
    std::vector<double> taus(static_cast<std::size_t>(r));
    for (Eigen::Index k = 0; k < r; ++k) {
      const auto [tau, beta] = make_householder<CompiledOnUse>(w, k, k);
      apply_householder<CompiledOnUse>(w, k, k, tau, w, k + 1, r);
      w(k, k) = beta;
      taus[std::size_t(k)] = tau;
    }
    for (Eigen::Index c = 0; c < nb; ++c)
      for (Eigen::Index i = 0; i < r; ++i) {  // R2^T z = c (forward substitution)
        double s = b(i, c);
        for (Eigen::Index j = 0; j < i; ++j) s -= w(j, i) * y(j, c);
        y(i, c) = s / w(i, i);
      }
    for (Eigen::Index k = r - 1; k >= 0; --k)  // y = Q2 z = H_0 ... H_{r-1} z
      apply_householder<CompiledOnUse>(w, k, k, taus[std::size_t(k)], y, 0, nb);
  }
  out.x.resize(n, nb);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index c = 0; c < nb; ++c) out.x(perm[std::size_t(i)], c) = y(i, c);
  return out;
}

/// The reciprocal condition (of the unit-diagonal normal matrix) at or below which a subset solve counts
/// as rank deficient. The normal-equation solution's relative error is about eps / rcond, so 1e-10 keeps
/// it below ~2e-6; a limit of k eps would let it reach O(1) (near-duplicate features with coefficients of
/// +-1e9 and a `success` status). The same figure is `FitOptions::qr_refit_rcond`'s default.
inline constexpr double subset_rcond_limit = 1e-10;

/// Solves (G_SS + alpha I) w = b_S, the ridge problem min ||y - Theta_S w||^2 + alpha ||w||^2
/// (scikit-learn's `ridge_regression`, solver "cholesky"), after scaling G_SS to unit diagonal:
/// with D = diag(G_SS + alpha I)^(-1/2), solve (D (G_SS + alpha I) D) v = D b, w = D v. Scaling
/// leaves the solution unchanged in exact arithmetic and makes the Cholesky factor's accuracy
/// depend on the features' collinearity only, not on their magnitudes. A scaled matrix whose rcond is
/// at most `subset_rcond_limit` (or that is not positive definite) falls back to the minimum-norm
/// solution (complete orthogonal decomposition, directions with pivots below that limit dropped), and
/// `rank_deficient` is set.
template <class CompiledOnUse = void>
SubsetSolve solve_subset(const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& gram,
                         const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& b,
                         const std::vector<int>& idx, double alpha) {
  const int k = int(idx.size());
  on_use_t<Eigen::MatrixXd, CompiledOnUse> s(k, k);
  on_use_t<Eigen::VectorXd, CompiledOnUse> d(k), rs(k);
  for (int i = 0; i < k; ++i) {
    const double aii = gram(idx[std::size_t(i)], idx[std::size_t(i)]) + alpha;
    d(i) = aii > 0.0 ? 1.0 / std::sqrt(aii) : 1.0;
  }
  // s = D (G_SS + alpha I) D, rs = D b_S, entry by entry (no expression types to instantiate).
  for (int j = 0; j < k; ++j) {
    rs(j) = d(j) * b(idx[std::size_t(j)]);
    for (int i = 0; i < k; ++i)
      s(i, j) = d(i) * (gram(idx[std::size_t(i)], idx[std::size_t(j)]) + (i == j ? alpha : 0.0)) * d(j);
  }
  SubsetSolve out;
  const Eigen::LLT<on_use_t<Eigen::MatrixXd, CompiledOnUse>> llt(s);
  const double eps = std::numeric_limits<double>::epsilon();
  out.rcond = llt.info() == Eigen::Success ? llt.rcond() : 0.0;
  const bool regular =
      llt.info() == Eigen::Success && out.rcond > std::max(double(k) * eps, subset_rcond_limit);
  if (regular) {
    llt.solveInPlace(rs);
  } else {
    out.rank_deficient = true;
    rs = min_norm_solve<CompiledOnUse>(s, rs, subset_rcond_limit).x.col(0);
  }
  out.w.resize(k);
  for (int i = 0; i < k; ++i) out.w(i) = d(i) * rs(i);
  return out;
}

}  // namespace ctrlkit::detail
