// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// One-pass accumulation of the correlation matrix of a block Hankel matrix, with memory
/// independent of the record length.

#include <cmath>
#include <vector>

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>

namespace ctrlkit::identification::subspace {

/// Streaming accumulator of `Φ = H Hᵀ` for the block Hankel matrix H of `w_k = [u_k; y_k]`
/// (d = m + p) with `2s` block rows and `j = N - 2s + 1` columns (see `block_hankel`).
///
/// Only the first block row `Φ(0, b) = Σ_t w_t w_{t+b}ᵀ` is accumulated (in chunks, by matrix
/// products); the other blocks follow from the Hankel structure
/// `Φ(a+1, b+1) = Φ(a, b) + w_{a+j} w_{b+j}ᵀ - w_a w_bᵀ`, which needs only the first and last
/// 2s samples. Cost O(N s d²), memory O(s d (d + chunk)), independent of N.
class HankelCorrelation {
 public:
  /// \param inputs m >= 0, \param outputs p >= 1, \param block_rows s >= 1 (the Hankel has 2s block rows).
  /// \throws ctrlkit::invalid_argument on bad sizes.
  HankelCorrelation(Eigen::Index inputs, Eigen::Index outputs, Eigen::Index block_rows)
      : m_(inputs), p_(outputs), s_(block_rows) {
    constexpr const char* fn = "ctrlkit::identification::subspace::HankelCorrelation";
    CTRLKIT_REQUIRE(inputs >= 0, fn, "inputs: expected >= 0, got ", inputs);
    CTRLKIT_REQUIRE(outputs >= 1, fn, "outputs: expected >= 1, got ", outputs);
    CTRLKIT_REQUIRE(block_rows >= 1, fn, "block_rows: expected >= 1, got ", block_rows);
    const Eigen::Index d = m_ + p_, r = 2 * s_;
    buf_.setZero(d, chunk_ + r - 1);
    head_.setZero(d, r);
    first_.setZero(r * d, d);
  }

  /// Appends one sample. \param u m inputs, \param y p outputs.
  /// \throws ctrlkit::invalid_argument on wrong sizes or non-finite values.
  void push_sample(Eigen::Ref<const Eigen::VectorXd> u, Eigen::Ref<const Eigen::VectorXd> y) {
    constexpr const char* fn = "ctrlkit::identification::subspace::HankelCorrelation::push_sample";
    CTRLKIT_REQUIRE(u.size() == m_, fn, "u: expected ", m_, " entries, got ", u.size());
    CTRLKIT_REQUIRE(y.size() == p_, fn, "y: expected ", p_, " entries, got ", y.size());
    CTRLKIT_REQUIRE_FINITE(u, fn, "sample ", n_, ": u");
    CTRLKIT_REQUIRE_FINITE(y, fn, "sample ", n_, ": y");
    buf_.col(fill_).head(m_) = u;
    buf_.col(fill_).tail(p_) = y;
    accept();
  }

  /// Appends a block of samples (samples as rows). \param u N x m, \param y N x p.
  /// \throws ctrlkit::invalid_argument on wrong sizes or non-finite values.
  void push(Eigen::Ref<const Eigen::MatrixXd> u, Eigen::Ref<const Eigen::MatrixXd> y) {
    constexpr const char* fn = "ctrlkit::identification::subspace::HankelCorrelation::push";
    CTRLKIT_REQUIRE(u.cols() == m_, fn, "u: expected ", m_, " columns, got ", u.cols());
    CTRLKIT_REQUIRE_SIZE(y, u.rows(), p_, fn, "y");
    CTRLKIT_REQUIRE_FINITE(u, fn, "u");
    CTRLKIT_REQUIRE_FINITE(y, fn, "y");
    for (Eigen::Index k = 0; k < u.rows(); ++k) {
      buf_.col(fill_).head(m_) = u.row(k).transpose();
      buf_.col(fill_).tail(p_) = y.row(k).transpose();
      accept();
    }
  }

  /// Number of samples N pushed so far.
  [[nodiscard]] Eigen::Index samples() const noexcept { return n_; }
  /// Number of Hankel columns j = N - 2s + 1 (0 while N < 2s).
  [[nodiscard]] Eigen::Index columns() const noexcept { return n_ >= 2 * s_ ? n_ - 2 * s_ + 1 : 0; }
  /// Inputs m. \return m
  [[nodiscard]] Eigen::Index inputs() const noexcept { return m_; }
  /// Outputs p. \return p
  [[nodiscard]] Eigen::Index outputs() const noexcept { return p_; }
  /// Block rows s of the past (and of the future). \return s
  [[nodiscard]] Eigen::Index block_rows() const noexcept { return s_; }

  /// The (2s d) x (2s d) matrix `H Hᵀ / j`, rows in sample order `[w_0; w_1; ...; w_{2s-1}]`.
  /// \throws ctrlkit::invalid_argument if fewer than 2s samples were pushed.
  template <class CompiledOnUse = void>
  [[nodiscard]] Eigen::MatrixXd correlation() const {
    const Eigen::Index d = m_ + p_, r = 2 * s_, j = columns();
    CTRLKIT_REQUIRE(j >= 1, "ctrlkit::identification::subspace::HankelCorrelation::correlation",
                    "expected at least 2s = ", r, " samples, got ", n_);
    // Finish the first block row with the windows still in the buffer.
    Eigen::MatrixXd first = first_;
    const Eigen::Index pending = fill_ - (r - 1);  // complete windows starting in buf_
    if (pending > 0) add_windows(buf_, pending, first);
    // Last 2s - 1 samples: w_{j}, ..., w_{N-1} are the last r - 1 columns of the buffer.
    const Eigen::MatrixXd tail = buf_.middleCols(fill_ - (r - 1), r - 1);
    Eigen::MatrixXd phi(r * d, r * d);
    for (Eigen::Index b = 0; b < r; ++b) phi.block(0, b * d, d, d) = first.middleRows(b * d, d).transpose();
    for (Eigen::Index a = 1; a < r; ++a)
      for (Eigen::Index b = a; b < r; ++b)
        for (Eigen::Index k = 0; k < d; ++k)
          for (Eigen::Index i = 0; i < d; ++i)
            phi(a * d + i, b * d + k) = phi((a - 1) * d + i, (b - 1) * d + k) +
                                        tail(i, a - 1) * tail(k, b - 1) - head_(i, a - 1) * head_(k, b - 1);
    for (Eigen::Index a = 0; a < r; ++a)
      for (Eigen::Index b = 0; b < a; ++b)
        phi.block(a * d, b * d, d, d) = phi.block(b * d, a * d, d, d).transpose();
    phi /= static_cast<double>(j);
    return phi;
  }

  /// `correlation()` with its rows and columns in the order `order` (a permutation of 0 .. 2s d - 1):
  /// entry (i, k) is `Φ(order[i], order[k]) / j`. Formed directly, block diagonal by block diagonal of the
  /// same recursion, without the sample-order matrix: one (2s d)² matrix instead of two, which on 6
  /// outputs with s = 15 (460 kB each) also spares the allocator the page faults of a second one.
  /// \throws ctrlkit::invalid_argument if fewer than 2s samples were pushed or `order` is not a permutation.
  template <class CompiledOnUse = void>
  [[nodiscard]] Eigen::MatrixXd correlation(const std::vector<Eigen::Index>& order) const {
    constexpr const char* fn = "ctrlkit::identification::subspace::HankelCorrelation::correlation";
    const Eigen::Index d = m_ + p_, r = 2 * s_, j = columns(), t = r * d;
    CTRLKIT_REQUIRE(j >= 1, fn, "expected at least 2s = ", r, " samples, got ", n_);
    CTRLKIT_REQUIRE(static_cast<Eigen::Index>(order.size()) == t, fn, "order: expected ", t,
                    " entries (2s(m+p)), got ", order.size());
    std::vector<Eigen::Index> pos(static_cast<std::size_t>(t), -1);  // pos[order[i]] = i
    for (Eigen::Index i = 0; i < t; ++i) {
      const Eigen::Index o = order[std::size_t(i)];
      CTRLKIT_REQUIRE(o >= 0 && o < t && pos[std::size_t(o)] < 0, fn, "order: expected a permutation of 0..",
                      t - 1, ", got entry ", o, " at ", i);
      pos[std::size_t(o)] = i;
    }
    Eigen::MatrixXd first = first_;
    const Eigen::Index pending = fill_ - (r - 1);
    if (pending > 0) add_windows(buf_, pending, first);
    const Eigen::MatrixXd tail = buf_.middleCols(fill_ - (r - 1), r - 1);
    const double dj = static_cast<double>(j);
    Eigen::MatrixXd out(t, t);
    Eigen::MatrixXd blk(d, d);     // Φ(a, a + δ) along the block diagonal δ
    Eigen::MatrixXd scaled(d, d);  // blk / j: one vectorised division per block, not one per scattered entry
    for (Eigen::Index delta = 0; delta < r; ++delta) {
      blk = first.middleRows(delta * d, d).transpose();
      for (Eigen::Index a = 0; a + delta < r; ++a) {
        const Eigen::Index b = a + delta;
        if (a > 0)
          for (Eigen::Index k = 0; k < d; ++k)
            for (Eigen::Index i = 0; i < d; ++i)
              blk(i, k) = blk(i, k) + tail(i, a - 1) * tail(k, b - 1) - head_(i, a - 1) * head_(k, b - 1);
        scaled = blk / dj;
        for (Eigen::Index k = 0; k < d; ++k) {
          const Eigen::Index rk = pos[std::size_t(b * d + k)];
          for (Eigen::Index i = 0; i < d; ++i) {
            const Eigen::Index ri = pos[std::size_t(a * d + i)];
            out(ri, rk) = scaled(i, k);
            out(rk, ri) = scaled(i, k);
          }
        }
      }
    }
    return out;
  }

 private:
  void accept() {
    const Eigen::Index r = 2 * s_;
    if (n_ < r) head_.col(n_) = buf_.col(fill_);
    ++n_;
    ++fill_;
    if (fill_ == buf_.cols()) {
      add_windows(buf_, chunk_, first_);  // windows starting at columns 0..chunk_-1 are complete
      buf_.leftCols(r - 1) = buf_.rightCols(r - 1).eval();
      fill_ = r - 1;
    }
  }

  // first(b d + (0..d-1), :) += Σ_{t < count} w_{t+b} w_tᵀ (b < 2s), w_t = buf(:, t), as one product:
  // the 2s d stacked lags of sample t are the 2s d consecutive numbers from buf(:, t) on, so the block
  // Hankel matrix of the buffer is a strided view of it (no copy), and `Hankel · bufᵀ` is one GEMM of
  // 2s d rows (2s products of d rows each were 3x slower at d = 8, s = 15).
  void add_windows(const Eigen::MatrixXd& buf, Eigen::Index count, Eigen::MatrixXd& first) const {
    const Eigen::Index d = m_ + p_;
    const Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> hankel(buf.data(), 2 * s_ * d, count,
                                                                            Eigen::OuterStride<>(d));
    first.noalias() += hankel * buf.leftCols(count).transpose();
  }

  static constexpr Eigen::Index chunk_ = 256;
  Eigen::Index m_, p_, s_;
  Eigen::Index n_ = 0;     // samples pushed
  Eigen::Index fill_ = 0;  // columns of buf_ in use
  Eigen::MatrixXd buf_;    // d x (chunk + 2s - 1): recent samples as columns
  Eigen::MatrixXd head_;   // d x 2s: the first 2s samples
  Eigen::MatrixXd first_;  // (2s d) x d: block b = Σ_t w_{t+b} w_tᵀ over completed windows
};

}  // namespace ctrlkit::identification::subspace
