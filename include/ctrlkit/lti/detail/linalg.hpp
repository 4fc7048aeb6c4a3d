// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Small dense helpers of the realization tools: one SVD, order selection from singular values and
// orthonormal Krylov bases (the orthogonal staircase). The subspace identification module uses them too
// (identification/subspace/detail/linalg.hpp), so a program using both compiles one SVD.

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <Eigen/Core>
#include <Eigen/QR>
#include <Eigen/SVD>

#include <ctrlkit/core/on_use.hpp>

namespace ctrlkit::lti::detail {

// The dense kernels of the realization and subspace tools. Every product of the two modules goes through
// `multiply` (one Eigen product type, `Ref<const MatrixXd>` times `Ref<const MatrixXd>`), and the small
// factorizations that Eigen would instantiate as whole class families (LLT and its solves, the solves
// of HouseholderQR, HouseholderSequence products) are written here in coefficient loops on one dynamic
// type: each distinct Eigen expression type costs its own instantiation and optimization at every call
// site, about 0.3-1 s of CPU at -O2 per product type and 2-5 s per decomposition family.

/// `a b` (the one matrix product of the module; inputs may be blocks of column-major matrices).
template <class CompiledOnUse = void>
Eigen::MatrixXd multiply(const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& a,
                         const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& b) {
  on_use_t<Eigen::MatrixXd, CompiledOnUse> out(a.rows(), b.cols());
  if (a.cols() == 0)
    out.setZero();
  else
    out.noalias() = a * b;
  return out;
}

/// `aᵀ` as a plain matrix (what `multiply` takes for a transposed factor).
template <class CompiledOnUse = void>
Eigen::MatrixXd transposed(const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& a) {
  on_use_t<Eigen::MatrixXd, CompiledOnUse> out(a.cols(), a.rows());
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    for (Eigen::Index i = 0; i < a.rows(); ++i) out(j, i) = a(i, j);
  return out;
}

/// `a bᵀ`.
template <class CompiledOnUse = void>
Eigen::MatrixXd multiply_transposed(const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& a,
                                    const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& b) {
  return multiply<CompiledOnUse>(a, transposed<CompiledOnUse>(b));
}

/// `a diag(d)` (column j of a times d_j).
template <class CompiledOnUse = void>
Eigen::MatrixXd scale_columns(const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& a,
                              const Eigen::Ref<const Eigen::VectorXd>& d) {
  on_use_t<Eigen::MatrixXd, CompiledOnUse> out(a.rows(), a.cols());
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    for (Eigen::Index i = 0; i < a.rows(); ++i) out(i, j) = a(i, j) * d(j);
  return out;
}

/// `diag(d) a` (row i of a times d_i).
template <class CompiledOnUse = void>
Eigen::MatrixXd scale_rows(const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& a,
                           const Eigen::Ref<const Eigen::VectorXd>& d) {
  on_use_t<Eigen::MatrixXd, CompiledOnUse> out(a.rows(), a.cols());
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    for (Eigen::Index i = 0; i < a.rows(); ++i) out(i, j) = d(i) * a(i, j);
  return out;
}

/// Factors columns j0..j1-1 of the lower triangle of the n x n column-major `l` in place, given that
/// the updates by the columns before j0 are already applied: column j -= l(j, k) column k for
/// k = j0..j-1, then the pivot's square root and the division. Four columns k per sweep over column j:
/// the same operations in the same order as one k at a time (bit-identical), with a quarter of the loads
/// and stores of column j (the 240 x 240 factor of a 6-output, s = 15 record: 0.42 -> 0.26 ms). Returns
/// false when a pivot is not positive (or not a number).
inline bool cholesky_columns(double* l, Eigen::Index n, Eigen::Index j0, Eigen::Index j1) {
  for (Eigen::Index j = j0; j < j1; ++j) {
    double* cj = l + j * n;
    Eigen::Index k = j0;
    for (; k + 4 <= j; k += 4) {
      const double *c0 = l + k * n, *c1 = c0 + n, *c2 = c1 + n, *c3 = c2 + n;
      const double f0 = c0[j], f1 = c1[j], f2 = c2[j], f3 = c3[j];
      for (Eigen::Index i = j; i < n; ++i) {
        double t = cj[i];
        t -= f0 * c0[i];
        t -= f1 * c1[i];
        t -= f2 * c2[i];
        t -= f3 * c3[i];
        cj[i] = t;
      }
    }
    for (; k < j; ++k) {
      const double* ck = l + k * n;
      const double f = ck[j];
      for (Eigen::Index i = j; i < n; ++i) cj[i] -= f * ck[i];
    }
    const double d = cj[j];
    if (!(d > 0.0)) return false;
    const double r = std::sqrt(d);
    cj[j] = r;
    for (Eigen::Index i = j + 1; i < n; ++i) cj[i] /= r;
  }
  return true;
}

/// Cholesky factor: lower-triangular `l` (upper part zero) with `l lᵀ = a` for a symmetric `a` (its lower
/// triangle is read), column by column (the unblocked algorithm of Eigen's LLT). Returns false, with
/// `l` partly formed, when a pivot is not positive (or not a number).
template <class CompiledOnUse = void>
bool cholesky(const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& a, Eigen::MatrixXd& l) {
  const Eigen::Index n = a.rows();
  l = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = j; i < n; ++i) l(i, j) = a(i, j);
  return cholesky_columns(l.data(), n, 0, n);
}

/// `x` with `l lᵀ x = b`, for the Cholesky factor `l` of `cholesky` (forward, then back substitution).
template <class CompiledOnUse = void>
Eigen::MatrixXd cholesky_solve(const Eigen::MatrixXd& l,
                               const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& b) {
  const Eigen::Index n = l.rows();
  on_use_t<Eigen::MatrixXd, CompiledOnUse> x = b;
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    double* v = x.data() + c * n;
    for (Eigen::Index j = 0; j < n; ++j) {  // l y = b, by columns of l
      v[j] /= l(j, j);
      for (Eigen::Index i = j + 1; i < n; ++i) v[i] -= l(i, j) * v[j];
    }
    for (Eigen::Index i = n - 1; i >= 0; --i) {  // lᵀ x = y, by columns of l (rows of lᵀ)
      double acc = v[i];
      for (Eigen::Index k = i + 1; k < n; ++k) acc -= l(k, i) * v[k];
      v[i] = acc / l(i, i);
    }
  }
  return x;
}

/// `x` with `a x = b` for a square nonsingular `a`, by LU with partial pivoting (in coefficient loops).
template <class CompiledOnUse = void>
Eigen::MatrixXd lu_solve(const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& a,
                         const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& b) {
  const Eigen::Index n = a.rows(), m = b.cols();
  on_use_t<Eigen::MatrixXd, CompiledOnUse> lu = a, x = b;
  for (Eigen::Index k = 0; k < n; ++k) {
    Eigen::Index piv = k;
    for (Eigen::Index i = k + 1; i < n; ++i)
      if (std::abs(lu(i, k)) > std::abs(lu(piv, k))) piv = i;
    if (piv != k) {
      for (Eigen::Index j = 0; j < n; ++j) std::swap(lu(k, j), lu(piv, j));
      for (Eigen::Index j = 0; j < m; ++j) std::swap(x(k, j), x(piv, j));
    }
    const double d = lu(k, k);
    for (Eigen::Index i = k + 1; i < n; ++i) lu(i, k) /= d;
    for (Eigen::Index j = k + 1; j < n; ++j) {
      const double f = lu(k, j);
      for (Eigen::Index i = k + 1; i < n; ++i) lu(i, j) -= lu(i, k) * f;
    }
    for (Eigen::Index j = 0; j < m; ++j) {
      const double f = x(k, j);
      for (Eigen::Index i = k + 1; i < n; ++i) x(i, j) -= lu(i, k) * f;
    }
  }
  for (Eigen::Index j = 0; j < m; ++j)
    for (Eigen::Index i = n - 1; i >= 0; --i) {
      double acc = x(i, j);
      for (Eigen::Index k = i + 1; k < n; ++k) acc -= lu(i, k) * x(k, j);
      x(i, j) = acc / lu(i, i);
    }
  return x;
}

/// `Q m` for the Q of a Householder QR whose reflectors are stored as Eigen's `HouseholderQR` stores them
/// (`qr` = its `matrixQR()`, essential parts below the diagonal, `h` = its `hCoeffs()`), applied one
/// reflector at a time (the last first); m has `qr.rows()` rows.
template <class CompiledOnUse = void>
Eigen::MatrixXd apply_householder_q(const Eigen::MatrixXd& qr, const Eigen::VectorXd& h,
                                    on_use_t<Eigen::MatrixXd, CompiledOnUse> m) {
  const Eigen::Index r = qr.rows();
  for (Eigen::Index k = h.size() - 1; k >= 0; --k) {
    const double tau = h(k);
    if (tau == 0.0) continue;
    const double* v = qr.data() + k * r;  // v = [1; v(k+1..r-1)]
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      double* x = m.data() + c * r;
      double dot = x[k];
      for (Eigen::Index i = k + 1; i < r; ++i) dot += v[i] * x[i];
      dot *= tau;
      x[k] -= dot;
      for (Eigen::Index i = k + 1; i < r; ++i) x[i] -= dot * v[i];
    }
  }
  return m;
}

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

/// Singular value decomposition `A = U diag(values) Vᵀ` (the realization tools' only SVD): a square matrix
/// goes to a two-sided Jacobi SVD directly, a rectangular one is first reduced by a Householder QR to its k x
/// k triangular factor (k = min(rows, cols)), which is then decomposed. One Jacobi type and one QR type keep
/// the compile cost of every caller low (Eigen's BDCSVD alone costs about 30 s of CPU at -O2, JacobiSVD with
/// its default column-pivoting preconditioner about 11 s; this pair about 6 s), and the Jacobi SVD has small
/// relative errors in the small singular values, which rank decisions need.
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
    return apply_householder_q(qr.matrixQR(), qr.hCoeffs(), std::move(m));
  };
  if (want_u) out.U = tall ? lift(j.matrixU(), (what & svd_full_u) != 0) : Eigen::MatrixXd(j.matrixU());
  if (want_v) out.V = tall ? Eigen::MatrixXd(j.matrixV()) : lift(j.matrixV(), (what & svd_full_v) != 0);
  return out;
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
    for (int pass = 0; pass < 2; ++pass) block -= multiply(basis, multiply(transposed(basis), block));
    const Svd d = svd(block, svd_u);
    const Eigen::VectorXd& sv = d.values;
    if (cut < 0.0) cut = rtol * (sv.size() > 0 ? sv(0) : 0.0);
    Eigen::Index r = 0;
    while (r < sv.size() && basis.cols() + r < n && sv(r) > cut && sv(r) > 0.0) ++r;
    if (r == 0) break;
    basis.conservativeResize(Eigen::NoChange, basis.cols() + r);
    basis.rightCols(r) = d.U.leftCols(r);
    block = multiply(a, basis.rightCols(r));
    cut = cut_a;
  }
  return basis;
}

}  // namespace ctrlkit::lti::detail
