// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// The LQ factorisation at the core of subspace identification: the lower-triangular L with
/// `H / sqrt(j) = L Qᵀ` for the block Hankel matrix H ordered `[U_f; U_p; Y_p; Y_f]`.

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <Eigen/QR>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/identification/subspace/detail/linalg.hpp>
#include <ctrlkit/identification/subspace/hankel_correlation.hpp>

namespace ctrlkit::identification::subspace {

/// How the triangular factor is computed.
enum class Factorization {
  automatic,  ///< Cholesky of the streamed correlation; QR when Cholesky loses accuracy.
  cholesky,   ///< Cholesky only (the QR fallback is still used if Cholesky breaks down).
  qr,         ///< Householder QR of the explicit Hankel matrix (memory O(N s d)).
};

/// The triangular factor of the block Hankel matrix of `w_k = [u_k; y_k]` with 2s block rows.
/// Rows (and columns) of `L` are ordered `[U_f; U_p; Y_p; Y_f]`: U_f = inputs at samples s..2s-1,
/// U_p = inputs at 0..s-1, Y_p = outputs at 0..s-1, Y_f = outputs at s..2s-1, each block sample-major
/// (sample, then channel). `L Lᵀ = H Hᵀ / j`.
struct HankelFactor {
  Eigen::MatrixXd L;            ///< 2s(m+p) square, lower triangular.
  Eigen::Index inputs = 0;      ///< m
  Eigen::Index outputs = 0;     ///< p
  Eigen::Index block_rows = 0;  ///< s
  Eigen::Index columns = 0;     ///< j = N - 2s + 1
  bool used_qr = false;         ///< true when the QR (fallback) path produced L
  double min_pivot = 0.0;       ///< min_i L_ii² / (H Hᵀ/j)_ii of the Cholesky attempt (0 if it broke down)
};

namespace detail {

/// Position in sample order (`a d + c`, w = [u; y]) of each row of the `[U_f; U_p; Y_p; Y_f]` ordering.
template <class CompiledOnUse = void>
std::vector<Eigen::Index> factor_row_order(Eigen::Index m, Eigen::Index p, Eigen::Index s) {
  const Eigen::Index d = m + p;
  std::vector<Eigen::Index> perm;
  perm.reserve(static_cast<std::size_t>(2 * s * d));
  for (Eigen::Index i = 0; i < s; ++i)
    for (Eigen::Index c = 0; c < m; ++c) perm.push_back((s + i) * d + c);
  for (Eigen::Index i = 0; i < s; ++i)
    for (Eigen::Index c = 0; c < m; ++c) perm.push_back(i * d + c);
  for (Eigen::Index i = 0; i < s; ++i)
    for (Eigen::Index c = 0; c < p; ++c) perm.push_back(i * d + m + c);
  for (Eigen::Index i = 0; i < s; ++i)
    for (Eigen::Index c = 0; c < p; ++c) perm.push_back((s + i) * d + m + c);
  return perm;
}

/// Blocked Cholesky in place: on entry the lower triangle of `a` holds a symmetric matrix, on success `a`
/// is its lower-triangular factor (upper part zero). Left-looking in panels of 24 columns: the update of a
/// panel by the columns before it is one matrix product written into the panel (Eigen's GEMM, no
/// temporaries), the panel itself is factored column by column (`lti::detail::cholesky_columns`, the
/// unblocked kernel). The same factor as `lti::detail::cholesky` up to rounding (another order of the same
/// sums). 24 columns (the GEMM kernel's row block) rather than 32: a third of the flops sit in the unblocked
/// panels at 32, which are slower than the product; 16 and 24 were equally fast on the 240 x 240 correlation
/// of 6 outputs with s = 15, 8 and 48 slower. Returns false when a pivot is not positive (or not a number),
/// `a` then partly overwritten.
template <class CompiledOnUse = void>
bool blocked_cholesky(Eigen::MatrixXd& a) {
  const Eigen::Index n = a.rows();
  constexpr Eigen::Index nb = 24;
  for (Eigen::Index j0 = 0; j0 < n; j0 += nb) {
    const Eigen::Index jb = std::min(nb, n - j0), rows = n - j0;
    if (j0 > 0) {
      // Refs: one product type (column-major times transposed column-major) for every block shape.
      Eigen::Ref<Eigen::MatrixXd> panel = a.block(j0, j0, rows, jb);
      const Eigen::Ref<const Eigen::MatrixXd> left = a.block(j0, 0, rows, j0), top = a.block(j0, 0, jb, j0);
      panel.noalias() -= left * top.transpose();
    }
    if (!::ctrlkit::lti::detail::cholesky_columns(a.data(), n, j0, j0 + jb)) return false;
  }
  for (Eigen::Index j = 1; j < n; ++j)
    for (Eigen::Index i = 0; i < j; ++i) a(i, j) = 0.0;
  return true;
}

/// Cholesky of the permuted correlation `r` (its lower triangle is read, its entries finite) into `l`;
/// returns false (and min_pivot) when it breaks down or a normalised pivot L_ii² / R_ii falls below `tol`.
template <class CompiledOnUse = void>
bool cholesky_factor(const Eigen::MatrixXd& r, double tol, Eigen::MatrixXd& l, double& min_pivot) {
  min_pivot = 0.0;
  // A copy rather than a move, on purpose: the freed 460 kB of `r` (6 outputs, s = 15) is a hole below L
  // that the subspace step's temporaries reuse; with a move they grew the heap above L, and glibc trimmed
  // and re-faulted about 1 MB on every call (2 brk calls per call, 1.2 -> 3.4 ms in a loop of calls).
  l = r;
  if (!blocked_cholesky(l)) return false;
  // No finiteness test of L: with a finite R, the first non-finite entry of L can only be an overflow
  // l(i, k) = (...) / l(k, k) below a tiny pivot, and then the pivot of row i, R_ii minus a sum of squares
  // including l(i, k)², is -inf or NaN and `blocked_cholesky` has already returned false.
  min_pivot = 1.0;
  for (Eigen::Index i = 0; i < l.rows(); ++i) {
    const double rii = r(i, i);
    min_pivot = std::min(min_pivot, rii > 0.0 ? l(i, i) * l(i, i) / rii : 0.0);
  }
  return min_pivot >= tol;
}

/// Lower-triangular L with L Lᵀ = R for a positive semidefinite R (symmetric square root, then QR).
template <class CompiledOnUse = void>
Eigen::MatrixXd psd_triangular_factor(const Eigen::MatrixXd& r) {
  const ::ctrlkit::detail::Svd d =
      ::ctrlkit::detail::symmetric_abs(r);  // R is a correlation matrix: |R| = R up to rounding
  const Eigen::MatrixXd ft =
      ::ctrlkit::detail::transposed(::ctrlkit::detail::scale_columns(d.V, d.values.cwiseSqrt()));
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(ft);
  return qr.matrixQR().triangularView<Eigen::Upper>().toDenseMatrix().transpose();
}

}  // namespace detail

/// Triangular factor from a streamed correlation (memory independent of N). When Cholesky loses
/// accuracy (normalised pivot below `cholesky_tolerance`) the factor is formed from an eigenvalue
/// square root followed by QR, and `used_qr` is set.
/// \param corr the accumulated correlation (at least 2s samples).
/// \param cholesky_tolerance threshold on min L_ii² / R_ii in (0, 1).
/// \throws ctrlkit::invalid_argument if too few samples were pushed, the tolerance is out of range or the
/// correlation overflows (data too large in magnitude).
template <class CompiledOnUse = void>
[[nodiscard]] HankelFactor hankel_factor(const HankelCorrelation& corr, double cholesky_tolerance = 1e-8) {
  CTRLKIT_REQUIRE(cholesky_tolerance > 0.0 && cholesky_tolerance < 1.0,
                  "ctrlkit::identification::subspace::hankel_factor",
                  "cholesky_tolerance: expected in (0, 1), got ", cholesky_tolerance);
  const Eigen::Index m = corr.inputs(), p = corr.outputs(), s = corr.block_rows();
  const std::vector<Eigen::Index> perm = detail::factor_row_order(m, p, s);
  const Eigen::MatrixXd r = corr.correlation(perm);  // factor order
  CTRLKIT_REQUIRE(
      ::ctrlkit::detail::all_finite(r), "ctrlkit::identification::subspace::hankel_factor",
      "u, y: too large in magnitude, the sums of their products overflow (beyond 1e308); scale the "
      "data (e.g. to unit variance) before identification");
  HankelFactor f{Eigen::MatrixXd(), m, p, s, corr.columns(), false, 0.0};
  if (!detail::cholesky_factor(r, cholesky_tolerance, f.L, f.min_pivot)) {
    f.L = detail::psd_triangular_factor(r);
    f.used_qr = true;
  }
  return f;
}

/// Triangular factor computed from the data. `automatic`/`cholesky` stream the correlation and
/// fall back to Householder QR of the explicit Hankel matrix when Cholesky loses accuracy;
/// `qr` always uses QR.
/// \param u N x m inputs, \param y N x p outputs (samples as rows), \param s block rows (>= 1).
/// \param method factorisation, \param cholesky_tolerance see the streaming overload.
/// \throws ctrlkit::invalid_argument on inconsistent sizes, non-finite data, or N < 2s.
template <class CompiledOnUse = void>
[[nodiscard]] HankelFactor hankel_factor(Eigen::Ref<const Eigen::MatrixXd> u,
                                         Eigen::Ref<const Eigen::MatrixXd> y, Eigen::Index s,
                                         Factorization method = Factorization::automatic,
                                         double cholesky_tolerance = 1e-8) {
  constexpr const char* fn = "ctrlkit::identification::subspace::hankel_factor";
  CTRLKIT_REQUIRE(s >= 1, fn, "s: expected >= 1, got ", s);
  CTRLKIT_REQUIRE(u.rows() == y.rows(), fn, "u and y: expected the same number of samples, got ", u.rows(),
                  " and ", y.rows());
  CTRLKIT_REQUIRE(u.rows() >= 2 * s, fn, "expected at least 2s = ", 2 * s, " samples, got ", u.rows());
  const Eigen::Index m = u.cols(), p = y.cols();
  HankelFactor f;
  if (method != Factorization::qr) {
    HankelCorrelation corr(m, p, s);
    corr.push(u, y);
    f = hankel_factor(corr, cholesky_tolerance);
    if (!f.used_qr) return f;
  } else {
    CTRLKIT_REQUIRE_FINITE(u, fn, "u");
    CTRLKIT_REQUIRE_FINITE(y, fn, "y");
    f = HankelFactor{Eigen::MatrixXd(), m, p, s, u.rows() - 2 * s + 1, true, 0.0};
  }
  // QR of Hᵀ (j x 2s d) with columns in factor order.
  const Eigen::Index d = m + p, j = u.rows() - 2 * s + 1;
  const std::vector<Eigen::Index> perm = detail::factor_row_order(m, p, s);
  const Eigen::Index t = static_cast<Eigen::Index>(perm.size());
  Eigen::MatrixXd ht(j, t);
  for (Eigen::Index c = 0; c < t; ++c) {
    const Eigen::Index a = perm[std::size_t(c)] / d, ch = perm[std::size_t(c)] % d;
    if (ch < m)
      ht.col(c) = u.col(ch).segment(a, j);
    else
      ht.col(c) = y.col(ch - m).segment(a, j);
  }
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(ht);
  const Eigen::Index k = std::min(j, t);
  f.L = Eigen::MatrixXd::Zero(t, t);
  f.L.leftCols(k) = qr.matrixQR().topRows(k).triangularView<Eigen::Upper>().toDenseMatrix().transpose() /
                    std::sqrt(double(j));
  f.used_qr = true;
  return f;
}

}  // namespace ctrlkit::identification::subspace
