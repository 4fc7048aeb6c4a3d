// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Eigenvalues of a small dense real matrix, in plain loops: Householder reduction to upper Hessenberg
// form, then the Francis double-shift QR iteration on the Hessenberg matrix without accumulating the
// transformations (the eigenvalue-only path of EISPACK's hqr, Wilkinson and Reinsch 1971, II/14). It
// replaces Eigen's EigenSolver where only eigenvalues are needed: the same algorithm (Eigen's RealSchur
// is a Hessenberg reduction followed by Francis steps), but written in coefficient loops on one
// dynamic type, so a program that calls it compiles in well under a second instead of the 10-14 s of
// CPU that `MatrixXd::eigenvalues()` (EigenSolver, RealSchur, HessenbergDecomposition and their
// Householder blocks) costs at -O2.

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

#include <Eigen/Core>

namespace ctrlkit::lti::detail {

/// Result of `eigenvalues`.
struct Eigenvalues {
  Eigen::VectorXcd values;  ///< n eigenvalues; a complex pair as (re + i im, re - i im), im > 0 first
  bool converged = true;    ///< false if some eigenvalue did not converge in 60 QR steps (values then 0)
  double unconverged_bound = 0.0;  ///< if not converged: Frobenius norm of the unreduced block (>= |λ| there)
};

/// Eigenvalues of the square real matrix `a` (n x n, any n >= 0), in the order of the diagonal of its
/// real Schur form. The matrix is first scaled by its largest absolute entry (as Eigen's RealSchur does), so
/// the iteration neither overflows nor underflows for finite input. Non-finite input gives
/// `converged = false` and an infinite `unconverged_bound`.
template <class CompiledOnUse = void>
Eigenvalues eigenvalues(const Eigen::MatrixXd& a) {
  const Eigen::Index n = a.rows();
  Eigenvalues out;
  out.values = Eigen::VectorXcd::Zero(n);
  if (n == 0) return out;
  double scale = 0.0;
  bool finite = true;
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) {
      finite = finite && std::isfinite(a(i, j));
      scale = std::max(scale, std::abs(a(i, j)));
    }
  if (!finite) {
    out.converged = false;
    out.unconverged_bound = std::numeric_limits<double>::infinity();
    return out;
  }
  if (scale == 0.0) return out;  // the zero matrix
  Eigen::MatrixXd h(n, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) h(i, j) = a(i, j) / scale;

  // Householder reduction H = Qᵀ A Q to upper Hessenberg form (column k: zero below row k + 1).
  Eigen::VectorXd v(n);
  for (Eigen::Index k = 0; k + 2 < n; ++k) {
    double norm2 = 0.0;
    for (Eigen::Index i = k + 1; i < n; ++i) norm2 += h(i, k) * h(i, k);
    if (norm2 == 0.0) continue;
    const double alpha = h(k + 1, k) >= 0.0 ? -std::sqrt(norm2) : std::sqrt(norm2);
    for (Eigen::Index i = k + 1; i < n; ++i) v(i) = h(i, k);
    v(k + 1) -= alpha;
    double vnorm2 = 0.0;
    for (Eigen::Index i = k + 1; i < n; ++i) vnorm2 += v(i) * v(i);
    if (vnorm2 == 0.0) continue;
    const double beta = 2.0 / vnorm2;
    for (Eigen::Index j = k; j < n; ++j) {  // from the left: rows k+1..n-1
      double s = 0.0;
      for (Eigen::Index i = k + 1; i < n; ++i) s += v(i) * h(i, j);
      s *= beta;
      for (Eigen::Index i = k + 1; i < n; ++i) h(i, j) -= s * v(i);
    }
    for (Eigen::Index i = 0; i < n; ++i) {  // from the right: columns k+1..n-1
      double s = 0.0;
      for (Eigen::Index j = k + 1; j < n; ++j) s += h(i, j) * v(j);
      s *= beta;
      for (Eigen::Index j = k + 1; j < n; ++j) h(i, j) -= s * v(j);
    }
    h(k + 1, k) = alpha;
    for (Eigen::Index i = k + 2; i < n; ++i) h(i, k) = 0.0;
  }

  // Francis double-shift QR on the active block [l, nn], deflating one or two eigenvalues at a time.
  double norm =
      0.0;  // of the Hessenberg part, the scale of the negligibility test when both neighbours are 0
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i <= std::min(j + 1, n - 1); ++i) norm += std::abs(h(i, j));
  Eigen::Index nn = n - 1;
  int its = 0;
  double shift = 0.0;  // accumulated exceptional shifts
  while (nn >= 0) {
    Eigen::Index l = nn;  // start of the unreduced block ending at nn
    for (; l >= 1; --l) {
      double s = std::abs(h(l - 1, l - 1)) + std::abs(h(l, l));
      if (s == 0.0) s = norm;
      if (std::abs(h(l, l - 1)) + s == s) {
        h(l, l - 1) = 0.0;
        break;
      }
    }
    double x = h(nn, nn);
    if (l == nn) {  // one real eigenvalue
      out.values(nn) = scale * (x + shift);
      --nn;
      its = 0;
      continue;
    }
    double y = h(nn - 1, nn - 1), w = h(nn, nn - 1) * h(nn - 1, nn);
    if (l == nn - 1) {  // a 2 x 2 block: two real eigenvalues or a complex pair
      const double p = 0.5 * (y - x), q = p * p + w, z = std::sqrt(std::abs(q));
      x += shift;
      if (q >= 0.0) {
        const double zz = p + (p >= 0.0 ? z : -z);
        out.values(nn - 1) = scale * (x + zz);
        out.values(nn) = scale * (zz != 0.0 ? x - w / zz : x + zz);
      } else {
        out.values(nn - 1) = scale * std::complex<double>(x + p, z);
        out.values(nn) = scale * std::complex<double>(x + p, -z);
      }
      nn -= 2;
      its = 0;
      continue;
    }
    if (its == 60) {  // no convergence: report a bound for the eigenvalues of the unreduced block
      double f = 0.0;
      for (Eigen::Index j = l; j <= nn; ++j)
        for (Eigen::Index i = l; i <= std::min(j + 1, nn); ++i) f += h(i, j) * h(i, j);
      out.converged = false;
      out.unconverged_bound = std::max(out.unconverged_bound, scale * (std::sqrt(f) + std::abs(shift)));
      for (Eigen::Index i = l; i <= nn; ++i) out.values(i) = 0.0;
      nn = l - 1;
      its = 0;
      continue;
    }
    if (its % 10 == 0 && its > 0) {  // exceptional shift
      shift += x;
      for (Eigen::Index i = 0; i <= nn; ++i) h(i, i) -= x;
      const double s = std::abs(h(nn, nn - 1)) + std::abs(h(nn - 1, nn - 2));
      x = y = 0.75 * s;
      w = -0.4375 * s * s;
    }
    ++its;
    // Look for two consecutive small subdiagonal entries (the step starts at row m).
    Eigen::Index m = nn - 2;
    double p = 0.0, q = 0.0, r = 0.0;
    for (;; --m) {
      const double z = h(m, m);
      const double rr = x - z, ss = y - z;
      p = (rr * ss - w) / h(m + 1, m) + h(m, m + 1);
      q = h(m + 1, m + 1) - z - rr - ss;
      r = h(m + 2, m + 1);
      const double s = std::abs(p) + std::abs(q) + std::abs(r);
      p /= s;
      q /= s;
      r /= s;
      if (m == l) break;
      const double u = std::abs(h(m, m - 1)) * (std::abs(q) + std::abs(r));
      const double vv = std::abs(p) * (std::abs(h(m - 1, m - 1)) + std::abs(z) + std::abs(h(m + 1, m + 1)));
      if (u + vv == vv) break;
    }
    for (Eigen::Index i = m + 2; i <= nn; ++i) {
      h(i, i - 2) = 0.0;
      if (i != m + 2) h(i, i - 3) = 0.0;
    }
    // Double QR step on rows and columns l..nn (bulge chase with 3 x 3 reflectors).
    for (Eigen::Index k = m; k <= nn - 1; ++k) {
      const bool last = k == nn - 1;
      double xk = 0.0;
      if (k != m) {
        p = h(k, k - 1);
        q = h(k + 1, k - 1);
        r = last ? 0.0 : h(k + 2, k - 1);
        xk = std::abs(p) + std::abs(q) + std::abs(r);
        if (xk == 0.0) continue;
        p /= xk;
        q /= xk;
        r /= xk;
      }
      const double len = std::sqrt(p * p + q * q + r * r);
      const double s = p >= 0.0 ? len : -len;
      if (s == 0.0) continue;
      if (k == m) {
        if (l != m) h(k, k - 1) = -h(k, k - 1);
      } else {
        h(k, k - 1) = -s * xk;
      }
      p += s;
      const double gx = p / s, gy = q / s, gz = r / s;
      q /= p;
      r /= p;
      for (Eigen::Index j = k; j <= nn; ++j) {  // row modification
        double t = h(k, j) + q * h(k + 1, j);
        if (!last) {
          t += r * h(k + 2, j);
          h(k + 2, j) -= t * gz;
        }
        h(k + 1, j) -= t * gy;
        h(k, j) -= t * gx;
      }
      const Eigen::Index top = std::min(nn, k + 3);
      for (Eigen::Index i = l; i <= top; ++i) {  // column modification
        double t = gx * h(i, k) + gy * h(i, k + 1);
        if (!last) {
          t += gz * h(i, k + 2);
          h(i, k + 2) -= t * r;
        }
        h(i, k + 1) -= t * q;
        h(i, k) -= t;
      }
    }
  }
  return out;
}

/// Spectral radius max |λ_i| of a square real matrix (0 for an empty one), from `eigenvalues`; if the
/// QR iteration did not converge for part of the spectrum, that part counts by an upper bound of its
/// eigenvalues' moduli (so the result never understates the radius; infinite for non-finite input).
template <class CompiledOnUse = void>
double spectral_radius(const Eigen::MatrixXd& a) {
  const Eigenvalues e = eigenvalues(a);
  double rho = e.converged ? 0.0 : e.unconverged_bound;
  for (Eigen::Index i = 0; i < e.values.size(); ++i) rho = std::max(rho, std::abs(e.values(i)));
  return rho;
}

}  // namespace ctrlkit::lti::detail
