// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Small dense helpers of the subspace module: rank-aware least squares, symmetric square roots and the
// filter Riccati equation, beside the realization tools' order choice, SVD and Krylov bases.

#include <algorithm>
#include <cmath>
#include <limits>

#include <numeric>
#include <vector>

#include <Eigen/Core>
#include <Eigen/QR>
#include <Eigen/SVD>

#include <ctrlkit/core/on_use.hpp>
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

/// Eigenvalues `d` and orthonormal eigenvectors (the columns of `v`) of the symmetric matrix given in the
/// lower triangle of `v` (the upper triangle is overwritten): Householder tridiagonalisation with the
/// transformations accumulated, then the implicit QL iteration with Wilkinson-type shifts (EISPACK's `tred2`
/// and `tql2`, Wilkinson and Reinsch, *Handbook for Automatic Computation* II/2 and II/3, in the form of
/// the public-domain JAMA library). Written in coefficient loops on one `MatrixXd` (the inner loops run
/// down columns, so they vectorise): it costs well under a second to compile, where
/// `Eigen::SelfAdjointEigenSolver` costs about 7 s (docs/subspace.md, "Compile cost"). The eigenvalues are
/// not sorted. Returns false if the QL iteration has not converged within 30 n steps (not seen in practice).
template <class Matrix>
bool symmetric_eigenvectors(Matrix& v, Eigen::VectorXd& d) {
  const Eigen::Index n = v.rows();
  d.resize(n);
  if (n == 0) return true;
  Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
  for (Eigen::Index j = 0; j < n; ++j) d(j) = v(n - 1, j);
  // tred2: reduce to tridiagonal form, rows n-1 .. 1.
  for (Eigen::Index i = n - 1; i > 0; --i) {
    double scale = 0.0, h = 0.0;
    for (Eigen::Index k = 0; k < i; ++k) scale += std::abs(d(k));
    if (scale == 0.0) {
      e(i) = d(i - 1);
      for (Eigen::Index j = 0; j < i; ++j) {
        d(j) = v(i - 1, j);
        v(i, j) = 0.0;
        v(j, i) = 0.0;
      }
    } else {
      for (Eigen::Index k = 0; k < i; ++k) {
        d(k) /= scale;
        h += d(k) * d(k);
      }
      double f = d(i - 1), g = std::sqrt(h);
      if (f > 0.0) g = -g;
      e(i) = scale * g;
      h -= f * g;
      d(i - 1) = f - g;
      for (Eigen::Index j = 0; j < i; ++j) e(j) = 0.0;
      for (Eigen::Index j = 0; j < i; ++j) {
        f = d(j);
        v(j, i) = f;
        g = e(j) + v(j, j) * f;
        for (Eigen::Index k = j + 1; k <= i - 1; ++k) {
          g += v(k, j) * d(k);
          e(k) += v(k, j) * f;
        }
        e(j) = g;
      }
      f = 0.0;
      for (Eigen::Index j = 0; j < i; ++j) {
        e(j) /= h;
        f += e(j) * d(j);
      }
      const double hh = f / (h + h);
      for (Eigen::Index j = 0; j < i; ++j) e(j) -= hh * d(j);
      for (Eigen::Index j = 0; j < i; ++j) {
        f = d(j);
        g = e(j);
        for (Eigen::Index k = j; k <= i - 1; ++k) v(k, j) -= (f * e(k) + g * d(k));
        d(j) = v(i - 1, j);
        v(i, j) = 0.0;
      }
    }
    d(i) = h;
  }
  // Accumulate the transformations.
  for (Eigen::Index i = 0; i < n - 1; ++i) {
    v(n - 1, i) = v(i, i);
    v(i, i) = 1.0;
    const double h = d(i + 1);
    if (h != 0.0) {
      for (Eigen::Index k = 0; k <= i; ++k) d(k) = v(k, i + 1) / h;
      for (Eigen::Index j = 0; j <= i; ++j) {
        double g = 0.0;
        for (Eigen::Index k = 0; k <= i; ++k) g += v(k, i + 1) * v(k, j);
        for (Eigen::Index k = 0; k <= i; ++k) v(k, j) -= g * d(k);
      }
    }
    for (Eigen::Index k = 0; k <= i; ++k) v(k, i + 1) = 0.0;
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    d(j) = v(n - 1, j);
    v(n - 1, j) = 0.0;
  }
  v(n - 1, n - 1) = 1.0;
  e(0) = 0.0;
  // tql2: implicit QL on the tridiagonal (d, e), the rotations applied to the columns of v.
  for (Eigen::Index i = 1; i < n; ++i) e(i - 1) = e(i);
  e(n - 1) = 0.0;
  double f = 0.0, tst1 = 0.0;
  const double eps = std::numeric_limits<double>::epsilon();
  Eigen::Index steps = 0;
  for (Eigen::Index l = 0; l < n; ++l) {
    tst1 = std::max(tst1, std::abs(d(l)) + std::abs(e(l)));
    Eigen::Index m = l;
    while (m < n - 1 && !(std::abs(e(m)) <= eps * tst1)) ++m;
    if (m > l) {
      do {
        if (++steps > 30 * n) return false;
        double g = d(l);
        double p = (d(l + 1) - g) / (2.0 * e(l));
        double r = std::hypot(p, 1.0);
        if (p < 0) r = -r;
        d(l) = e(l) / (p + r);
        d(l + 1) = e(l) * (p + r);
        const double dl1 = d(l + 1);
        double h = g - d(l);
        for (Eigen::Index i = l + 2; i < n; ++i) d(i) -= h;
        f += h;
        p = d(m);
        double c = 1.0, c2 = c, c3 = c, s = 0.0, s2 = 0.0;
        const double el1 = e(l + 1);
        for (Eigen::Index i = m - 1; i >= l; --i) {
          c3 = c2;
          c2 = c;
          s2 = s;
          g = c * e(i);
          h = c * p;
          r = std::hypot(p, e(i));
          e(i + 1) = s * r;
          s = e(i) / r;
          c = p / r;
          p = c * d(i) - s * g;
          d(i + 1) = h + s * (c * g + s * d(i));
          for (Eigen::Index k = 0; k < n; ++k) {
            h = v(k, i + 1);
            v(k, i + 1) = s * v(k, i) + c * h;
            v(k, i) = c * v(k, i) - s * h;
          }
        }
        p = -s * s2 * c3 * el1 * e(l) / dl1;
        e(l) = s * p;
        d(l) = c * p;
      } while (std::abs(e(l)) > eps * tst1);
    }
    d(l) += f;
    e(l) = 0.0;
  }
  return v.allFinite() && d.allFinite();
}

/// `left_svd`'s result: `Svd` (U r x r, values descending, V empty) and W = Aᵀ U (c x r, column i = σ_i v_i),
/// which `refine_leading_svd` needs.
struct LeftSvd : Svd {
  Eigen::MatrixXd W;  ///< Aᵀ U, columns in the order of `values`
};

namespace left_svd_detail {

/// One-sided Jacobi sweeps on the columns of W (c x r, squared norms `sq`), the rotations applied to U too:
/// every pair (i, j), i < `lead`, i < j, with `|w_iᵀ w_j| > tol ||w_i|| ||w_j||` is rotated to orthogonality,
/// except pairs whose columns are both at the rounding level `floor_sq` (squared norm); at most 30 sweeps.
template <class Matrix>
void sweeps(Matrix& w, Matrix& u, Eigen::VectorXd& sq, Eigen::Index lead, double tol, double floor_sq) {
  const Eigen::Index r = w.cols();
  for (int sweep = 0; sweep < 30; ++sweep) {
    bool rotated = false;
    for (Eigen::Index i = 0; i < std::min(lead, r - 1); ++i)
      for (Eigen::Index j = i + 1; j < r; ++j) {
        const double al = sq(i), be = sq(j);
        if (al <= floor_sq && be <= floor_sq) continue;
        const double ga = w.col(i).dot(w.col(j));
        if (!(std::abs(ga) > tol * std::sqrt(al * be))) continue;
        rotated = true;
        // The rotation that makes columns i and j orthogonal (Hestenes; t = tan θ, the smaller root).
        const double zeta = (be - al) / (2.0 * ga);
        const double t = (zeta >= 0.0 ? 1.0 : -1.0) / (std::abs(zeta) + std::sqrt(1.0 + zeta * zeta));
        const double cs = 1.0 / std::sqrt(1.0 + t * t), sn = cs * t;
        for (Matrix* m : {&w, &u})
          for (Eigen::Index k = 0; k < m->rows(); ++k) {
            const double x = (*m)(k, i), y = (*m)(k, j);
            (*m)(k, i) = cs * x - sn * y;
            (*m)(k, j) = sn * x + cs * y;
          }
        sq(i) = w.col(i).squaredNorm();
        sq(j) = w.col(j).squaredNorm();
      }
    if (!rotated) break;
  }
}

/// Writes U, W and the values into `out` in descending order of `sq`.
template <class Matrix>
void sorted(const Matrix& w, const Matrix& u, const Eigen::VectorXd& sq, LeftSvd& out) {
  const Eigen::Index r = w.cols();
  std::vector<Eigen::Index> order(static_cast<std::size_t>(r));
  std::iota(order.begin(), order.end(), Eigen::Index(0));
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index x, Eigen::Index y) { return sq(x) > sq(y); });
  out.values.resize(r);
  out.U.resize(u.rows(), r);
  out.W.resize(w.rows(), r);
  for (Eigen::Index i = 0; i < r; ++i) {
    const Eigen::Index k = order[std::size_t(i)];
    out.values(i) = std::sqrt(sq(k));
    out.U.col(i) = u.col(k);
    out.W.col(i) = w.col(k);
  }
}

inline constexpr double value_tolerance = 1e-8;  ///< pair non-orthogonality left by `left_svd`
inline constexpr double vector_tolerance = 4.0 * std::numeric_limits<double>::epsilon();  ///< by `refine`

}  // namespace left_svd_detail

/// Left singular vectors U (r x r) and singular values (descending) of an r x c matrix A with r <= c, the
/// SVD that the subspace step needs (it never uses V); a tall A goes to `svd(a, svd_u)` (W empty).
///
/// Steps: (1) the symmetric eigenproblem of the Gram matrix `A Aᵀ` (Householder tridiagonalisation and
/// implicit QL, `symmetric_eigenvectors`; about 10x cheaper than the two-sided Jacobi SVD of `svd`)
/// gives an orthogonal U₀; (2) `W = Aᵀ U₀` has nearly orthogonal columns whose norms are the singular
/// values; (3) one-sided (Hestenes) Jacobi sweeps rotate every pair of columns of W whose relative
/// non-orthogonality `|w_iᵀ w_j| / (||w_i|| ||w_j||)` exceeds 1e-8, the rotations accumulated into U.
///
/// Accuracy. Step (1) alone resolves only what the squared values can: the eigenvalues of `A Aᵀ` carry an
/// absolute error of about ε σ₁², so singular values below about sqrt(ε) σ₁ ≈ 1e-8 σ₁ lose their relative
/// accuracy and the vectors of such a cluster mix. Step (2) takes the values from A itself: a column's
/// norm is off only by the squares of its relative non-orthogonalities to the others, which step (3)
/// brings below 1e-8, so every singular value has a relative error below about r · 1e-16 plus the
/// rounding of W (a few ε σ₁ absolute, as any SVD of A); columns both at that rounding level (norm below
/// `sqrt(c) ε σ₁`) are left as they are. The vectors are those of the Gram matrix, exact to about
/// ε σ₁² / (σ_i² - σ_j²) between directions i and j; `refine_leading_svd` makes the leading ones as
/// accurate as a Jacobi SVD's (ε σ₁ / gap) once the order is known. On noisy data step (3) rotates
/// nothing (the Gram vectors are already orthogonal to ~ε σ₁² / (σ_i σ_j)); near-exact data with values
/// below 1e-8 σ₁ makes it sweep their cluster.
template <class CompiledOnUse = void>
LeftSvd left_svd(const Eigen::MatrixXd& a) {
  using Matrix = on_use_t<Eigen::MatrixXd, CompiledOnUse>;
  const Eigen::Index r = a.rows(), c = a.cols();
  LeftSvd out;
  if (r > c || r == 0) {
    static_cast<Svd&>(out) = svd(a, svd_u);
    return out;
  }
  Matrix u = Matrix::Zero(r, r);
  u.template selfadjointView<Eigen::Lower>().rankUpdate(a);  // the Gram matrix, lower triangle
  Eigen::VectorXd lambda;
  if (!symmetric_eigenvectors(u, lambda)) {  // the QL iteration did not converge (not seen in practice)
    static_cast<Svd&>(out) = svd(a, svd_u);
    out.W = multiply(transposed(a), out.U);
    return out;
  }
  Matrix w = multiply(transposed(a), u);  // c x r, columns σ_i v_i up to rounding
  Eigen::VectorXd sq(r);
  for (Eigen::Index i = 0; i < r; ++i) sq(i) = w.col(i).squaredNorm();
  const double floor =
      std::sqrt(double(c)) * std::numeric_limits<double>::epsilon() * std::sqrt(sq.maxCoeff());
  left_svd_detail::sweeps(w, u, sq, r, left_svd_detail::value_tolerance, floor * floor);
  left_svd_detail::sorted(w, u, sq, out);
  return out;
}

/// Makes the leading `n` left singular vectors of `left_svd` as accurate as a Jacobi SVD's: every pair
/// (i, j) with i < n is rotated until `|w_iᵀ w_j| <= 4 ε ||w_i|| ||w_j||` (pairs that both lie beyond n do
/// not change the leading subspace and are left alone); values and order are updated.
template <class CompiledOnUse = void>
void refine_leading_svd(LeftSvd& d, Eigen::Index n) {
  using Matrix = on_use_t<Eigen::MatrixXd, CompiledOnUse>;
  const Eigen::Index r = d.U.cols();
  if (d.W.cols() != r || n <= 0 || r == 0) return;  // from the tall path: already a Jacobi SVD
  Matrix w = d.W, u = d.U;
  Eigen::VectorXd sq = d.values.cwiseAbs2();
  const double floor = std::sqrt(double(w.rows())) * std::numeric_limits<double>::epsilon() * d.values(0);
  left_svd_detail::sweeps(w, u, sq, n, left_svd_detail::vector_tolerance, floor * floor);
  left_svd_detail::sorted(w, u, sq, d);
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
