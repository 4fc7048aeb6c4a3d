// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Sampling a continuous linear model x' = A x + B u with period h: zero-order hold (u constant over
/// each period) and first-order hold (u linear between samples), both from one matrix exponential of
/// a block matrix (Van Loan 1978), computed by Eigen's scaling and squaring with Padé approximants
/// (Higham 2005; `unsupported/Eigen/MatrixFunctions`, header-only, part of Eigen 3.4).

#include <cmath>
#include <string>

#include <Eigen/Core>
#include <unsupported/Eigen/MatrixFunctions>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/status.hpp>

namespace ctrlkit::lti {

/// Zero-order-hold sampling x_{k+1} = A x_k + B u_k of x' = A_c x + B_c u.
///
/// Outcomes (`status`): `Status::success`; `Status::ill_conditioned` when e^{A_c h} overflows the
/// double range (‖A_c‖ h beyond about 700): `A` and `B` are then empty (0x0) and `message` says so.
struct ZohDiscretization {
  Eigen::MatrixXd A;                ///< Φ = e^{A_c h} (n x n)
  Eigen::MatrixXd B;                ///< Γ = ∫₀ʰ e^{A_c s} ds B_c (n x m)
  Status status = Status::success;  ///< see above
  std::string message;              ///< empty on success
};

/// First-order-hold (triangle-hold) sampling of x' = A_c x + B_c u with u linear between the samples
/// u_k, u_{k+1}: x_{k+1} = Φ x_k + Γ₀ u_k + Γ₁ (u_{k+1} - u_k). In the state ξ_k = x_k - Γ₁ u_k the model
/// is proper: ξ_{k+1} = A ξ_k + B u_k, y_k = C ξ_k + (D + C Γ₁) u_k (Franklin, Powell, Workman,
/// "Digital Control of Dynamic Systems", 3rd ed., sec. 6.3.2; scipy's cont2discrete 'foh').
///
/// Outcomes as ZohDiscretization, and also `Status::ill_conditioned` when e^{M h} is finite but
/// B = Γ₀ + (Φ - I) Γ₁ overflows (it grows like e^{2 A_c h}): then every matrix is empty and `message`
/// says so.
struct FohDiscretization {
  Eigen::MatrixXd A;       ///< Φ = e^{A_c h} (n x n)
  Eigen::MatrixXd B;       ///< Γ₀ + (Φ - I) Γ₁ (n x m): the input matrix in ξ
  Eigen::MatrixXd Gamma0;  ///< Γ₀ = ∫₀ʰ e^{A_c s} ds B_c, the zero-order-hold input matrix
  Eigen::MatrixXd Gamma1;  ///< Γ₁ = (1/h) ∫₀ʰ e^{A_c s} (h - s) ds B_c; also the feedthrough shift C Γ₁
  Status status = Status::success;  ///< see ZohDiscretization
  std::string message;              ///< empty on success
};

}  // namespace ctrlkit::lti

namespace ctrlkit::lti::detail {

/// e^{M h} for the block matrix M = [[A, B, 0], [0, 0, I/h], [0, 0, 0]] (the last block only when
/// `foh`): its first block row is [Φ, Γ₀, Γ₁] (Van Loan's integrals of e^{A s}).
template <class CompiledOnUse = void>
Eigen::MatrixXd hold_exponential(const char* func, const Eigen::Ref<const Eigen::MatrixXd>& A,
                                 const Eigen::Ref<const Eigen::MatrixXd>& B, double h, bool foh) {
  CTRLKIT_REQUIRE(A.rows() >= 1, func, "A: expected a non-empty square matrix, got ", A.rows(), "x",
                  A.cols());
  CTRLKIT_REQUIRE_SIZE(A, A.rows(), A.rows(), func, "A");
  const Eigen::Index n = A.rows();
  CTRLKIT_REQUIRE(B.rows() == n, func, "B: expected ", n, " rows, got ", B.rows(), "x", B.cols());
  const Eigen::Index m = B.cols();
  CTRLKIT_REQUIRE_FINITE(A, func, "A");
  CTRLKIT_REQUIRE_FINITE(B, func, "B");
  CTRLKIT_REQUIRE(std::isfinite(h) && h > 0.0, func, "h: expected a finite sampling period > 0, got ", h);
  const Eigen::Index size = n + (foh ? 2 : 1) * m;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(size, size);
  M.topLeftCorner(n, n) = A * h;
  M.block(0, n, n, m) = B * h;
  if (foh) M.block(n, n + m, m, m).setIdentity();  // (I/h) h
  return M.exp();
}

/// The result of a discretisation whose exponential overflowed: no matrices (never Inf), the status
/// `ill_conditioned`, and the size of h A that caused it.
template <class Result>
[[nodiscard]] Result overflowed(const Eigen::Ref<const Eigen::MatrixXd>& A, double h) {
  Result out;
  out.status = Status::ill_conditioned;
  out.message = ::ctrlkit::detail::concat(
      "e^{A h} overflows the double range (h ||A||_1 = ", h * A.cwiseAbs().colwise().sum().maxCoeff(), ")");
  return out;
}

}  // namespace ctrlkit::lti::detail

namespace ctrlkit::lti {

/// Zero-order-hold discretisation: Φ = e^{A h}, Γ = ∫₀ʰ e^{A s} ds B, read from
/// exp([[A, B], [0, 0]] h) = [[Φ, Γ], [0, I]]. Exact for an input held constant over each period; no
/// inverse of A is needed, so a singular A (integrators) is fine. O((n + m)³).
/// \param A n x n, finite.  \param B n x m (m may be 0), finite.
/// \param h sampling period > 0, finite (time units of A).
/// \return Φ and Γ with a status (see ZohDiscretization).
/// \throws ctrlkit::invalid_argument on a size mismatch, a non-finite entry, or h <= 0.
template <class CompiledOnUse = void>
[[nodiscard]] ZohDiscretization discretize_zoh(Eigen::Ref<const Eigen::MatrixXd> A,
                                               Eigen::Ref<const Eigen::MatrixXd> B, double h) {
  const Eigen::MatrixXd E = detail::hold_exponential("ctrlkit::lti::discretize_zoh", A, B, h, false);
  if (!E.allFinite()) return detail::overflowed<ZohDiscretization>(A, h);
  const Eigen::Index n = A.rows(), m = B.cols();
  ZohDiscretization out;
  out.A = E.topLeftCorner(n, n);
  out.B = E.block(0, n, n, m);
  return out;
}

/// First-order-hold discretisation (see FohDiscretization): Φ, Γ₀ and Γ₁ are the first block row of
/// exp([[A h, B h, 0], [0, 0, I], [0, 0, 0]]), and B = Γ₀ + (Φ - I) Γ₁. O((n + 2m)³).
/// \param A n x n, finite.  \param B n x m, finite.  \param h sampling period > 0, finite.
/// \return Φ, B, Γ₀, Γ₁ with a status (see FohDiscretization): `ill_conditioned` if e^{M h} or B
/// overflows.
/// \throws ctrlkit::invalid_argument on a size mismatch, a non-finite entry, or h <= 0.
template <class CompiledOnUse = void>
[[nodiscard]] FohDiscretization discretize_foh(Eigen::Ref<const Eigen::MatrixXd> A,
                                               Eigen::Ref<const Eigen::MatrixXd> B, double h) {
  const Eigen::MatrixXd E = detail::hold_exponential("ctrlkit::lti::discretize_foh", A, B, h, true);
  if (!E.allFinite()) return detail::overflowed<FohDiscretization>(A, h);
  const Eigen::Index n = A.rows(), m = B.cols();
  FohDiscretization out;
  out.A = E.topLeftCorner(n, n);
  out.Gamma0 = E.block(0, n, n, m);
  out.Gamma1 = E.block(0, n + m, n, m);
  out.B = out.Gamma0 + (out.A - Eigen::MatrixXd::Identity(n, n)) * out.Gamma1;
  if (!out.B.allFinite()) {  // a finite exponential, but the product grows like e^{2 A h}
    FohDiscretization failed = detail::overflowed<FohDiscretization>(A, h);
    failed.message =
        ::ctrlkit::detail::concat("B = Gamma0 + (Phi - I) Gamma1 overflows the double range (h ||A||_1 = ",
                                  h * A.cwiseAbs().colwise().sum().maxCoeff(), ")");
    return failed;
  }
  return out;
}

}  // namespace ctrlkit::lti
