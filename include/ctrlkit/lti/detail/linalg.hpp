// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Small dense helpers of the realization tools: one SVD, order selection from singular values and
// orthonormal Krylov bases (the orthogonal staircase). The subspace identification module uses them too
// (identification/subspace/detail/linalg.hpp), so a program using both compiles one SVD.

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>
#include <Eigen/QR>
#include <Eigen/SVD>

namespace ctrlkit::lti::detail {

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
    return Eigen::MatrixXd(qr.householderQ() * m);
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

}  // namespace ctrlkit::lti::detail
