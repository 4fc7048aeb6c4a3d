// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// One-pass accumulation of the correlation matrix of a block Hankel matrix, with memory
/// independent of the record length.

#include <cmath>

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
    first_.setZero(d, r * d);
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
    for (Eigen::Index b = 0; b < r; ++b) phi.block(0, b * d, d, d) = first.middleCols(b * d, d);
    for (Eigen::Index a = 1; a < r; ++a)
      for (Eigen::Index b = a; b < r; ++b)
        for (Eigen::Index k = 0; k < d; ++k)
          for (Eigen::Index i = 0; i < d; ++i)
            phi(a * d + i, b * d + k) = phi((a - 1) * d + i, (b - 1) * d + k) +
                                        tail(i, a - 1) * tail(k, b - 1) - head_(i, a - 1) * head_(k, b - 1);
    for (Eigen::Index a = 0; a < r; ++a)
      for (Eigen::Index b = 0; b < a; ++b)
        phi.block(a * d, b * d, d, d) = phi.block(b * d, a * d, d, d).transpose();
    return phi / static_cast<double>(j);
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

  // first(:, b d + (0..d-1)) += Σ_{t < count} w_t w_{t+b}ᵀ (b < 2s), w_t = buf(:, t); one product type
  // for the streaming pass and the final flush.
  void add_windows(const Eigen::MatrixXd& buf, Eigen::Index count, Eigen::MatrixXd& first) const {
    const Eigen::Index d = m_ + p_;
    for (Eigen::Index b = 0; b < 2 * s_; ++b)
      first.middleCols(b * d, d).noalias() += buf.leftCols(count) * buf.middleCols(b, count).transpose();
  }

  static constexpr Eigen::Index chunk_ = 256;
  Eigen::Index m_, p_, s_;
  Eigen::Index n_ = 0;     // samples pushed
  Eigen::Index fill_ = 0;  // columns of buf_ in use
  Eigen::MatrixXd buf_;    // d x (chunk + 2s - 1): recent samples as columns
  Eigen::MatrixXd head_;   // d x 2s: the first 2s samples
  Eigen::MatrixXd first_;  // d x (2s d): Σ_t w_t w_{t+b}ᵀ over completed windows
};

}  // namespace ctrlkit::identification::subspace
