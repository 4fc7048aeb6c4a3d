// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// B, D and the initial state x0 of a state-space model by least squares on the simulation error,
/// given A and C, from data streamed in chunks.

#include <utility>

#include <Eigen/Core>
#include <Eigen/QR>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/status.hpp>

namespace ctrlkit::identification {

/// Result of `estimate_bd_x0` and `InputMatrixAccumulator::solve`.
struct InputMatrices {
  Eigen::MatrixXd B;                ///< n x m
  Eigen::MatrixXd D;                ///< p x m (zero when not estimated)
  Eigen::VectorXd x0;               ///< n (zero when not estimated)
  Status status = Status::success;  ///< rank_deficient when the regressor lacks full column rank
};

namespace detail {

/// Calls `f.template operator()<Dim>()` with Dim = n for 1 <= n <= 8 and Eigen::Dynamic otherwise, so
/// that per-sample kernels over small states run with fixed-size (unrolled) products.
template <class F>
void dispatch_state_dim(Eigen::Index n, F&& f) {
  switch (n) {
    case 1:
      f.template operator()<1>();
      break;
    case 2:
      f.template operator()<2>();
      break;
    case 3:
      f.template operator()<3>();
      break;
    case 4:
      f.template operator()<4>();
      break;
    case 5:
      f.template operator()<5>();
      break;
    case 6:
      f.template operator()<6>();
      break;
    case 7:
      f.template operator()<7>();
      break;
    case 8:
      f.template operator()<8>();
      break;
    default:
      f.template operator()<Eigen::Dynamic>();
  }
}

}  // namespace detail

/// Streaming least squares for `θ = [x0; vec B; vec D]` given A and C: the model output
/// `ŷ_k = C A^k x0 + Σ_{i<k} C A^{k-1-i} B u_i + D u_k` is linear in θ, so the normal equations
/// `Σ φ_kᵀ φ_k`, `Σ φ_kᵀ y_k` are accumulated chunk by chunk (memory independent of N) and solved at
/// the end after column scaling, by a complete orthogonal decomposition (rank-revealing). Chunks must
/// arrive in time order; their sizes are free.
class InputMatrixAccumulator {
 public:
  /// \param A n x n, \param C p x n, \param inputs m (>= 1).
  /// \param estimate_d false forces D = 0, \param estimate_x0 false forces x0 = 0.
  /// \throws ctrlkit::invalid_argument on inconsistent sizes or NaN/Inf in A, C.
  InputMatrixAccumulator(Eigen::Ref<const Eigen::MatrixXd> A, Eigen::Ref<const Eigen::MatrixXd> C,
                         Eigen::Index inputs, bool estimate_d = true, bool estimate_x0 = true)
      : a_(A), c_(C), m_(inputs), nx_(estimate_x0 ? A.rows() : 0), nd_(estimate_d ? C.rows() * inputs : 0) {
    constexpr const char* fn = "ctrlkit::identification::InputMatrixAccumulator";
    const Eigen::Index n = A.rows();
    CTRLKIT_REQUIRE_SIZE(A, n, n, fn, "A");
    CTRLKIT_REQUIRE(C.cols() == n, fn, "C: expected ", n, " columns, got ", C.cols());
    CTRLKIT_REQUIRE(inputs >= 1, fn, "inputs: expected >= 1, got ", inputs);
    CTRLKIT_REQUIRE(A.allFinite() && C.allFinite(), fn, "A, C: contain NaN or Inf");
    const Eigen::Index q = nx_ + n * m_ + nd_;
    gram_ = Eigen::MatrixXd::Zero(q, q);
    rhs_ = Eigen::VectorXd::Zero(q);
    cak_ = C;
    xs_ = Eigen::MatrixXd::Zero(n, n * m_);
  }

  /// Adds the next chunk of the record.
  /// \param u rows x m inputs, \param y rows x p outputs (samples as rows).
  /// \throws ctrlkit::invalid_argument on inconsistent sizes or NaN/Inf.
  template <class CompiledOnUse = void>
  void push(Eigen::Ref<const Eigen::MatrixXd> u, Eigen::Ref<const Eigen::MatrixXd> y) {
    constexpr const char* fn = "ctrlkit::identification::InputMatrixAccumulator::push";
    CTRLKIT_REQUIRE(u.cols() == m_, fn, "u: expected ", m_, " columns, got ", u.cols());
    CTRLKIT_REQUIRE_SIZE(y, u.rows(), c_.rows(), fn, "y");
    CTRLKIT_REQUIRE(u.allFinite() && y.allFinite(), fn, "u, y: contain NaN or Inf");
    detail::dispatch_state_dim(a_.rows(), [&]<int Dim>() { accumulate<Dim>(u, y); });
    samples_ += u.rows();
  }

  /// Samples pushed so far.
  [[nodiscard]] Eigen::Index samples() const noexcept { return samples_; }

  /// The least-squares B, D, x0 of the samples pushed so far.
  /// \param rank_tolerance relative pivot threshold of the orthogonal decomposition.
  /// \throws ctrlkit::invalid_argument if fewer output values than unknowns were pushed.
  template <class CompiledOnUse = void>
  [[nodiscard]] InputMatrices solve(double rank_tolerance = 1e-10) const {
    const Eigen::Index n = a_.rows(), p = c_.rows(), q = gram_.rows(), nb = n * m_;
    CTRLKIT_REQUIRE(samples_ * p >= q, "ctrlkit::identification::InputMatrixAccumulator::solve",
                    "expected at least ", q, " output values for ", q, " unknowns, got ", samples_ * p);
    const Eigen::MatrixXd gram = gram_.selfadjointView<Eigen::Lower>();
    Eigen::VectorXd scale = gram.diagonal().cwiseSqrt();
    for (Eigen::Index i = 0; i < q; ++i) scale(i) = scale(i) > 0.0 ? 1.0 / scale(i) : 1.0;
    const Eigen::MatrixXd gs = scale.asDiagonal() * gram * scale.asDiagonal();
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod;
    cod.setThreshold(rank_tolerance);
    cod.compute(gs);
    const Eigen::VectorXd theta = scale.asDiagonal() * cod.solve(Eigen::VectorXd(scale.asDiagonal() * rhs_));
    InputMatrices out;
    out.status = cod.rank() < q ? Status::rank_deficient : Status::success;
    out.x0 = nx_ > 0 ? Eigen::VectorXd(theta.head(n)) : Eigen::VectorXd::Zero(n);
    out.B = Eigen::Map<const Eigen::MatrixXd>(theta.data() + nx_, n, m_);
    out.D = nd_ > 0 ? Eigen::MatrixXd(Eigen::Map<const Eigen::MatrixXd>(theta.data() + nx_ + nb, p, m_))
                    : Eigen::MatrixXd::Zero(p, m_);
    return out;
  }

 private:
  // Rows `[C A^k, C X_k, u_kᵀ ⊗ I_p]` of the regressor (X_k = ∂x_k/∂vec B), gathered in blocks of
  // `chunk` samples and added by a rank-k update; Dim = n (or Eigen::Dynamic) unrolls the small products.
  template <int Dim>
  void accumulate(Eigen::Ref<const Eigen::MatrixXd> u, Eigen::Ref<const Eigen::MatrixXd> y) {
    using StateMatrix = Eigen::Matrix<double, Dim, Dim>;
    using Sensitivity = Eigen::Matrix<double, Dim, Eigen::Dynamic>;
    using OutputMap = Eigen::Matrix<double, Eigen::Dynamic, Dim>;
    const Eigen::Index n = a_.rows(), p = c_.rows(), N = u.rows(), nb = n * m_, q = gram_.rows();
    const StateMatrix A = a_;
    const OutputMap C = c_;
    constexpr Eigen::Index chunk = 128;
    Eigen::MatrixXd phi(chunk * p, q);
    Eigen::VectorXd ychunk(chunk * p);
    OutputMap cak = cak_, tmp2(p, n);
    Sensitivity xs = xs_, tmp(n, nb);
    Eigen::Index fill = 0;
    for (Eigen::Index k = 0; k < N; ++k) {
      auto rows = phi.middleRows(fill * p, p);
      if (nx_ > 0) rows.leftCols(nx_) = cak;
      rows.middleCols(nx_, nb).noalias() = C * xs;
      if (nd_ > 0) {
        rows.rightCols(nd_).setZero();
        for (Eigen::Index c = 0; c < m_; ++c)
          rows.block(0, nx_ + nb + c * p, p, p).diagonal().setConstant(u(k, c));
      }
      ychunk.segment(fill * p, p) = y.row(k).transpose();
      tmp.noalias() = A * xs;  // X_{k+1} = A X_k + (u_kᵀ ⊗ I_n)
      for (Eigen::Index c = 0; c < m_; ++c) tmp.middleCols(c * n, n).diagonal().array() += u(k, c);
      xs.swap(tmp);
      if (nx_ > 0) {
        tmp2.noalias() = cak * A;
        cak.swap(tmp2);
      }
      if (++fill == chunk || k + 1 == N) {
        const auto blk = phi.topRows(fill * p);
        gram_.selfadjointView<Eigen::Lower>().rankUpdate(blk.transpose());
        rhs_.noalias() += blk.transpose() * ychunk.head(fill * p);
        fill = 0;
      }
    }
    cak_ = cak;
    xs_ = xs;
  }

  Eigen::MatrixXd a_, c_;
  Eigen::Index m_, nx_, nd_;
  Eigen::MatrixXd gram_;
  Eigen::VectorXd rhs_;
  Eigen::MatrixXd cak_;  // C A^k at the next sample
  Eigen::MatrixXd xs_;   // ∂x_k/∂vec B at the next sample
  Eigen::Index samples_ = 0;
};

/// B, D and x0 by linear least squares on the simulation error, given A and C, in one pass over the
/// record (see `InputMatrixAccumulator`, which also serves records that do not fit in memory).
/// \param A n x n, \param C p x n, \param u N x m, \param y N x p (samples as rows).
/// \param estimate_d false forces D = 0, \param estimate_x0 false forces x0 = 0.
/// \param rank_tolerance relative pivot threshold of the solve.
/// \throws ctrlkit::invalid_argument on inconsistent sizes, non-finite data or too few samples.
template <class CompiledOnUse = void>
[[nodiscard]] InputMatrices estimate_bd_x0(Eigen::Ref<const Eigen::MatrixXd> A,
                                           Eigen::Ref<const Eigen::MatrixXd> C,
                                           Eigen::Ref<const Eigen::MatrixXd> u,
                                           Eigen::Ref<const Eigen::MatrixXd> y, bool estimate_d = true,
                                           bool estimate_x0 = true, double rank_tolerance = 1e-10) {
  constexpr const char* fn = "ctrlkit::identification::estimate_bd_x0";
  CTRLKIT_REQUIRE_SIZE(C, y.cols(), A.rows(), fn, "C");
  CTRLKIT_REQUIRE(y.rows() == u.rows(), fn, "y: expected ", u.rows(), " samples, got ", y.rows());
  InputMatrixAccumulator acc(A, C, u.cols(), estimate_d, estimate_x0);
  acc.push(u, y);
  return acc.solve(rank_tolerance);
}

}  // namespace ctrlkit::identification
