// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Internal: the DARE solution for the MPC terminal weight by the structure-preserving doubling
/// algorithm, and a pseudo-inverse for the steady-state target, both from Cholesky/LU factorisations
/// only: `analysis::solve_dare` (ordered complex Schur) costs about 25 s of compile time at -O2, more
/// than a program that builds an MPC may spend (docs/predictive-control.md, "Compile cost"). The
/// test suite checks the result against `analysis::dlqr`.

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>

#include <ctrlkit/core/on_use.hpp>

namespace ctrlkit::detail {

/// The matrix type of the MPC set-up, dependent on the template parameter of the function or class
/// that uses it so that nothing is instantiated until called (`ctrlkit::on_use_t`).
template <class CompiledOnUse>
using MpcMatrix = on_use_t<Eigen::MatrixXd, CompiledOnUse>;
/// The vector type of the MPC set-up (see `MpcMatrix`).
template <class CompiledOnUse>
using MpcVector = on_use_t<Eigen::VectorXd, CompiledOnUse>;

/// a b for column-major dense matrices: every product of the MPC construction goes through this one
/// instantiation (each product expression of Eigen with another operand type or storage order
/// instantiates its own kernels, seconds of compile time each at -O2).
template <class CompiledOnUse = void>
MpcMatrix<CompiledOnUse> mpc_mul(const MpcMatrix<CompiledOnUse>& a, const MpcMatrix<CompiledOnUse>& b) {
  MpcMatrix<CompiledOnUse> c(a.rows(), b.cols());
  c.noalias() = a * b;
  return c;
}

/// aᵀ as a column-major matrix (for mpc_mul).
template <class CompiledOnUse = void>
MpcMatrix<CompiledOnUse> mpc_t(const MpcMatrix<CompiledOnUse>& a) {
  return a.transpose();
}

/// Stabilising X of Aᵀ X A − X − (Aᵀ X B + N)(R + Bᵀ X B)⁻¹(Bᵀ X A + Nᵀ) + Q = 0 by the doubling
/// algorithm (Chu, Fan, Lin, "A structure-preserving doubling algorithm for continuous-time algebraic
/// Riccati equations", Lin. Alg. Appl. 396, 2005; the discrete form of E. K.-W. Chu et al., SIAM J.
/// Matrix Anal. Appl. 26, 2004): with Ã = A − B R⁻¹ Nᵀ, G = B R⁻¹ Bᵀ, H = Q − N R⁻¹ Nᵀ,
///   W = I + G_k H_k,  A_{k+1} = A_k W⁻¹ A_k,  G_{k+1} = G_k + A_k W⁻¹ G_k A_kᵀ,
///   H_{k+1} = H_k + A_kᵀ H_k W⁻¹ A_k,
/// H_k → X quadratically and A_k → 0 (A_k is the closed loop raised to 2ᵏ) when (A, B) is
/// stabilisable and the cost detectable. \return false when it does not converge in 64 doublings,
/// A_k does not vanish, or X is not finite.
template <class CompiledOnUse = void>
bool doubling_dare(const MpcMatrix<CompiledOnUse>& A, const MpcMatrix<CompiledOnUse>& B,
                   const MpcMatrix<CompiledOnUse>& Q, const MpcMatrix<CompiledOnUse>& R,
                   const MpcMatrix<CompiledOnUse>& N, MpcMatrix<CompiledOnUse>& X) {
  const Eigen::Index n = A.rows();
  const Eigen::LLT<MpcMatrix<CompiledOnUse>> llt(R);
  if (llt.info() != Eigen::Success) return false;
  const MpcMatrix<CompiledOnUse> RiNt = llt.solve(mpc_t(N)), RiBt = llt.solve(mpc_t(B));
  MpcMatrix<CompiledOnUse> Ak = A - mpc_mul(B, RiNt);
  MpcMatrix<CompiledOnUse> Gk = mpc_mul(B, RiBt);
  MpcMatrix<CompiledOnUse> Hk = Q - mpc_mul(N, RiNt);
  Gk = (0.5 * (Gk + Gk.transpose())).eval();
  Hk = (0.5 * (Hk + Hk.transpose())).eval();
  const MpcMatrix<CompiledOnUse> I = MpcMatrix<CompiledOnUse>::Identity(n, n);
  bool converged = false;
  for (int k = 0; k < 64 && !converged; ++k) {
    const Eigen::PartialPivLU<MpcMatrix<CompiledOnUse>> W(I + mpc_mul(Gk, Hk));
    const MpcMatrix<CompiledOnUse> WA = W.solve(Ak), WG = W.solve(Gk), At = mpc_t(Ak);
    const MpcMatrix<CompiledOnUse> dH = mpc_mul(mpc_mul(At, Hk), WA);
    Gk += mpc_mul(mpc_mul(Ak, WG), At);
    Gk = (0.5 * (Gk + Gk.transpose())).eval();
    Ak = mpc_mul(Ak, WA);
    Hk += dH;
    Hk = (0.5 * (Hk + Hk.transpose())).eval();
    if (!Hk.allFinite()) return false;
    converged = dH.cwiseAbs().maxCoeff() <= 1e-15 * std::max(1.0, Hk.cwiseAbs().maxCoeff());
  }
  if (!converged || !(Ak.cwiseAbs().maxCoeff() <= 1e-8)) return false;
  X = Hk;
  return true;
}

/// M⁺ for an m x n M: (MᵀM)⁻¹Mᵀ when m ≥ n, Mᵀ(MMᵀ)⁻¹ when m < n (the least-squares and the
/// minimum-norm solutions); a rank-deficient Gram matrix gets a relative shift 1e-12 (then M⁺ is the
/// Tikhonov-regularised inverse, the least-squares solution of smallest norm to about 1e-12).
template <class CompiledOnUse = void>
MpcMatrix<CompiledOnUse> gram_pseudo_inverse(const MpcMatrix<CompiledOnUse>& M) {
  const bool tall = M.rows() >= M.cols();
  const MpcMatrix<CompiledOnUse> Mt = mpc_t(M);
  MpcMatrix<CompiledOnUse> G = tall ? mpc_mul(Mt, M) : mpc_mul(M, Mt);
  Eigen::LLT<MpcMatrix<CompiledOnUse>> llt(G);
  const double scale = std::max(1e-300, G.diagonal().maxCoeff());
  if (llt.info() != Eigen::Success || llt.matrixLLT().diagonal().minCoeff() <= 1e-7 * std::sqrt(scale)) {
    G.diagonal().array() += 1e-12 * scale;
    llt.compute(G);
  }
  if (tall) return llt.solve(Mt);
  return mpc_mul(Mt, llt.solve(MpcMatrix<CompiledOnUse>::Identity(M.rows(), M.rows())));
}

/// Whether the symmetric M is positive definite (`definite`) or semidefinite, by Cholesky of M, or of
/// M + 1e-10 max|M| I for semidefinite.
template <class CompiledOnUse = void>
bool cholesky_definite(const MpcMatrix<CompiledOnUse>& M, bool definite) {
  const double scale = std::max(1.0, M.cwiseAbs().maxCoeff());
  MpcMatrix<CompiledOnUse> S = 0.5 * (M + M.transpose());
  if (!definite) S.diagonal().array() += 1e-10 * scale;
  const Eigen::LLT<MpcMatrix<CompiledOnUse>> llt(S);
  if (llt.info() != Eigen::Success) return false;
  const double d = llt.matrixLLT().diagonal().minCoeff();
  return !definite || d * d > 1e-12 * scale;
}

}  // namespace ctrlkit::detail
