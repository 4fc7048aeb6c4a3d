// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Internals of the Lyapunov solvers: the block structure and eigenvalues of a real Schur factor,
/// the tiny Sylvester solves of its diagonal blocks, and the quasi-triangular back-substitution.

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include <ctrlkit/core/on_use.hpp>

namespace ctrlkit::detail {

/// The Lyapunov solvers' matrix type, dependent on the solver's template parameter so that their code
/// is instantiated only in a program that calls them (`ctrlkit::on_use_t`).
template <class CompiledOnUse>
using LyapunovMatrix = on_use_t<Eigen::MatrixXd, CompiledOnUse>;

/// Which Lyapunov equation a kernel solves in Schur coordinates.
enum class LyapunovKind {
  continuous,  ///< Tᵀ Y + Y T = -C
  discrete,    ///< Tᵀ Y T - Y = -C
};

/// Offsets and sizes (1 or 2) of the diagonal blocks of a quasi-upper-triangular real Schur factor.
struct SchurBlocks {
  std::vector<Eigen::Index> start;  ///< first row of each block
  std::vector<Eigen::Index> size;   ///< 1 (real eigenvalue) or 2 (complex pair)
};

/// Reads the block structure of T: a nonzero sub-diagonal entry T(i+1, i) opens a 2x2 block.
template <class CompiledOnUse = void>
SchurBlocks schur_blocks(const LyapunovMatrix<CompiledOnUse>& T) {
  SchurBlocks b;
  const Eigen::Index n = T.rows();
  for (Eigen::Index i = 0; i < n;) {
    const Eigen::Index s = (i + 1 < n && T(i + 1, i) != 0.0) ? 2 : 1;
    b.start.push_back(i);
    b.size.push_back(s);
    i += s;
  }
  return b;
}

/// Eigenvalues of T read off its diagonal blocks (a 2x2 block [[a, b], [c, d]] has
/// (a + d)/2 ± sqrt(((a - d)/2)² + b c)).
template <class CompiledOnUse = void>
std::vector<std::complex<double>> schur_eigenvalues(const LyapunovMatrix<CompiledOnUse>& T,
                                                    const SchurBlocks& b) {
  std::vector<std::complex<double>> ev;
  ev.reserve(static_cast<std::size_t>(T.rows()));
  for (std::size_t k = 0; k < b.start.size(); ++k) {
    const Eigen::Index i = b.start[k];
    if (b.size[k] == 1) {
      ev.emplace_back(T(i, i), 0.0);
      continue;
    }
    const double a = T(i, i), bb = T(i, i + 1), c = T(i + 1, i), d = T(i + 1, i + 1);
    const double mean = 0.5 * (a + d), half = 0.5 * (a - d), disc = half * half + bb * c;
    if (disc < 0.0) {
      const double im = std::sqrt(-disc);
      ev.emplace_back(mean, im);
      ev.emplace_back(mean, -im);
    } else {
      const double r = std::sqrt(disc);
      ev.emplace_back(mean + r, 0.0);
      ev.emplace_back(mean - r, 0.0);
    }
  }
  return ev;
}

/// Smallest |λi + λj| (continuous) or |1 - λi λj| (discrete) over all pairs i <= j: the smallest
/// eigenvalue modulus of the Lyapunov operator, zero exactly when the equation is singular.
template <class CompiledOnUse = void>
double lyapunov_eigen_gap(const std::vector<std::complex<double>>& ev, LyapunovKind kind) {
  double gap = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < ev.size(); ++i)
    for (std::size_t j = i; j < ev.size(); ++j) {
      const double g =
          kind == LyapunovKind::continuous ? std::abs(ev[i] + ev[j]) : std::abs(1.0 - ev[i] * ev[j]);
      gap = std::min(gap, g);
    }
  return gap;
}

/// Solves the bk x bl Sylvester block equation Tkkᵀ Z + Z Tll = R (continuous) or Tkkᵀ Z Tll - Z = R
/// (discrete) through its Kronecker form (at most 4x4); R is overwritten by Z.
template <class BlockK, class BlockL, class Rhs>
inline void solve_block_sylvester(LyapunovKind kind, const BlockK& Tkk, const BlockL& Tll, Rhs&& R) {
  const Eigen::Index bk = Tkk.rows(), bl = Tll.rows();
  if (bk == 1 && bl == 1) {
    const double m = kind == LyapunovKind::continuous ? Tkk(0, 0) + Tll(0, 0) : Tkk(0, 0) * Tll(0, 0) - 1.0;
    R(0, 0) /= m;
    return;
  }
  using Small = on_use_t<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 4>, BlockK>;
  using SmallVec = on_use_t<Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 4, 1>, BlockK>;
  const Eigen::Index nn = bk * bl;
  Small M = Small::Zero(nn, nn);
  // Column-major vec: entry Z(i, j) sits at i + bk j.
  for (Eigen::Index j = 0; j < bl; ++j)
    for (Eigen::Index i = 0; i < bk; ++i)
      for (Eigen::Index jp = 0; jp < bl; ++jp)
        for (Eigen::Index ip = 0; ip < bk; ++ip) {
          double v = 0.0;
          if (kind == LyapunovKind::continuous) {
            if (j == jp) v += Tkk(ip, i);  // (I ⊗ Tkkᵀ)
            if (i == ip) v += Tll(jp, j);  // (Tllᵀ ⊗ I)
          } else {
            v = Tll(jp, j) * Tkk(ip, i);  // (Tllᵀ ⊗ Tkkᵀ)
            if (i == ip && j == jp) v -= 1.0;
          }
          M(i + bk * j, ip + bk * jp) = v;
        }
  SmallVec r(nn);
  for (Eigen::Index j = 0; j < bl; ++j)
    for (Eigen::Index i = 0; i < bk; ++i) r(i + bk * j) = R(i, j);
  const SmallVec z = Eigen::FullPivLU<Small>(M).solve(r);
  for (Eigen::Index j = 0; j < bl; ++j)
    for (Eigen::Index i = 0; i < bk; ++i) R(i, j) = z(i + bk * j);
}

/// Solves the Lyapunov equation in Schur coordinates, Tᵀ Y + Y T = -C or Tᵀ Y T - Y = -C, for a
/// quasi-upper-triangular T and a symmetric C, by the Bartels–Stewart block back-substitution.
/// Works column block by column block: the blocks above the diagonal come from symmetry, those on
/// and below it from the block equation with every known term moved to the right-hand side.
/// O(n³) flops; the caller has checked that the equation is nonsingular.
template <class CompiledOnUse = void>
LyapunovMatrix<CompiledOnUse> solve_schur_lyapunov(LyapunovKind kind, const LyapunovMatrix<CompiledOnUse>& T,
                                                   const SchurBlocks& b,
                                                   const LyapunovMatrix<CompiledOnUse>& C) {
  const Eigen::Index n = T.rows();
  LyapunovMatrix<CompiledOnUse> Y = LyapunovMatrix<CompiledOnUse>::Zero(n, n);
  LyapunovMatrix<CompiledOnUse> G(n, 2);
  LyapunovMatrix<CompiledOnUse> R(2, 2);
  const std::size_t nb = b.start.size();
  for (std::size_t l = 0; l < nb; ++l) {
    const Eigen::Index ol = b.start[l], bl = b.size[l];
    // G = Σ_{j<l} Y_{:,j} T_{j,l}: the part of (Y T)_{:,l} that uses finished columns.
    if (ol > 0)
      G.leftCols(bl).noalias() = Y.leftCols(ol) * T.block(0, ol, ol, bl);
    else
      G.leftCols(bl).setZero();
    if (ol > 0) Y.block(0, ol, ol, bl) = Y.block(ol, 0, bl, ol).transpose();
    for (std::size_t k = l; k < nb; ++k) {
      const Eigen::Index ok = b.start[k], bk = b.size[k];
      auto Rk = R.topLeftCorner(bk, bl);
      Rk = C.block(ok, ol, bk, bl);
      if (kind == LyapunovKind::continuous) {
        // Tkkᵀ Y_kl + Y_kl Tll = -(C_kl + Σ_{i<k} T_ikᵀ Y_il + Σ_{j<l} Y_kj T_jl)
        Rk += G.block(ok, 0, bk, bl);
        if (ok > 0) Rk.noalias() += T.block(0, ok, ok, bk).transpose() * Y.block(0, ol, ok, bl);
      } else {
        // Tkkᵀ Y_kl Tll - Y_kl = -(C_kl + Σ_{i<=k} T_ikᵀ G_i + (Σ_{i<k} T_ikᵀ Y_il) Tll)
        Rk.noalias() += T.block(0, ok, ok + bk, bk).transpose() * G.block(0, 0, ok + bk, bl);
        if (ok > 0)
          Rk.noalias() +=
              (T.block(0, ok, ok, bk).transpose() * Y.block(0, ol, ok, bl)) * T.block(ol, ol, bl, bl);
      }
      Rk = -Rk;
      solve_block_sylvester(kind, T.block(ok, ok, bk, bk), T.block(ol, ol, bl, bl), Rk);
      Y.block(ok, ol, bk, bl) = Rk;
    }
  }
  return Y;
}

}  // namespace ctrlkit::detail
