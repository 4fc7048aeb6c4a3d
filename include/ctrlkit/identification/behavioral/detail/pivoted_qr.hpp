// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Internal: Householder QR with column pivoting (LAPACK's xGEQP2: unblocked, column norms downdated
/// and recomputed when cancellation makes the downdate inaccurate), for the rank decisions of the
/// behavioral functions and the row space of DeePC's Hankel matrix. Written as a few vector loops on
/// `Eigen::MatrixXd`: `Eigen::ColPivHouseholderQR` costs about 3 s of compile time at -O2 in each
/// program that uses it (docs/predictive-control.md, "Compile cost"). The compact storage (R above
/// the diagonal, the Householder vectors below, their coefficients in `hcoeffs()`) is LAPACK's and
/// Eigen's, so `householder_q()` is Eigen's `HouseholderSequence<MatrixXd, VectorXd>`, the type of
/// `HouseholderQR<MatrixXd>::householderQ()`.

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Householder>

#include <ctrlkit/core/on_use.hpp>

namespace ctrlkit::detail {

/// a P = Q R for an m x n matrix a: P a permutation (`permutation()`), Q orthogonal (m x m, the
/// product of min(m, n) Householder reflections), R upper trapezoidal with |R_00| ≥ |R_11| ≥ ... up to
/// the norm downdating. `rank()` counts the |R_ii| above `rtol` times the largest, as
/// `Eigen::ColPivHouseholderQR::rank()` with `setThreshold(rtol)` does.
template <class CompiledOnUse = void>
class BasicPivotedQr {
  using Matrix = on_use_t<Eigen::MatrixXd, CompiledOnUse>;
  using Vector = on_use_t<Eigen::VectorXd, CompiledOnUse>;

 public:
  /// Factorises a (finite). \param rtol relative threshold of `rank()`, in (0, 1).
  BasicPivotedQr(Eigen::Ref<const Matrix> a, double rtol) {
    const Eigen::Index m = a.rows(), n = a.cols(), k = std::min(m, n);
    qr_ = a;
    tau_.resize(k);
    perm_.resize(static_cast<std::size_t>(n));
    Vector norms(n), ref(n);  // current norms of the trailing columns, and at their last recomputation
    for (Eigen::Index j = 0; j < n; ++j) {
      perm_[static_cast<std::size_t>(j)] = j;
      norms(j) = ref(j) = qr_.col(j).norm();
    }
    const double tol3z = std::sqrt(std::numeric_limits<double>::epsilon());
    double max_pivot = 0.0;
    for (Eigen::Index i = 0; i < k; ++i) {
      Eigen::Index p = i;
      for (Eigen::Index j = i + 1; j < n; ++j)
        if (norms(j) > norms(p)) p = j;
      if (p != i) {
        qr_.col(i).swap(qr_.col(p));
        std::swap(perm_[static_cast<std::size_t>(i)], perm_[static_cast<std::size_t>(p)]);
        std::swap(norms(i), norms(p));
        std::swap(ref(i), ref(p));
      }
      // Reflection I − τ w wᵀ, w = (1, v), mapping column i below the diagonal to (β, 0, ..., 0).
      const Eigen::Index t = m - i - 1;
      auto v = qr_.col(i).tail(t);
      const double alpha = qr_(i, i), sigma = v.squaredNorm();
      double tau = 0.0, beta = alpha;
      if (sigma > (std::numeric_limits<double>::min)()) {
        beta = std::sqrt(alpha * alpha + sigma);
        if (alpha >= 0.0) beta = -beta;
        v /= alpha - beta;
        tau = (beta - alpha) / beta;
      }
      qr_(i, i) = beta;
      tau_(i) = tau;
      max_pivot = std::max(max_pivot, std::abs(beta));
      for (Eigen::Index j = i + 1; j < n; ++j) {
        auto c = qr_.col(j).tail(t);
        const double s = tau * (qr_(i, j) + v.dot(c));
        qr_(i, j) -= s;
        c -= s * v;
        if (norms(j) != 0.0) {
          const double r = std::abs(qr_(i, j)) / norms(j);
          const double temp = std::max(0.0, (1.0 - r) * (1.0 + r));
          const double temp2 = temp * (norms(j) / ref(j)) * (norms(j) / ref(j));
          if (temp2 <= tol3z) {
            norms(j) = ref(j) = c.norm();
          } else {
            norms(j) *= std::sqrt(temp);
          }
        }
      }
    }
    rank_ = 0;
    for (Eigen::Index i = 0; i < k; ++i)
      if (std::abs(qr_(i, i)) > rtol * max_pivot) ++rank_;
  }

  /// Numerical rank (see the class).
  [[nodiscard]] Eigen::Index rank() const noexcept { return rank_; }
  /// R above and on the diagonal, the Householder vectors (without their leading 1) below.
  [[nodiscard]] const Matrix& matrix_qr() const noexcept { return qr_; }
  /// The Householder coefficients τ (min(m, n)).
  [[nodiscard]] const Vector& hcoeffs() const noexcept { return tau_; }
  /// Column j of a P is column `permutation()[j]` of a.
  [[nodiscard]] const std::vector<Eigen::Index>& permutation() const noexcept { return perm_; }
  /// Q as a Householder sequence (apply it with `*`).
  [[nodiscard]] Eigen::HouseholderSequence<Matrix, Vector> householder_q() const {
    return Eigen::HouseholderSequence<Matrix, Vector>(qr_, tau_);
  }

 private:
  Matrix qr_;
  Vector tau_;
  std::vector<Eigen::Index> perm_;
  Eigen::Index rank_ = 0;
};

/// Numerical rank of a by `BasicPivotedQr` (see its threshold).
template <class CompiledOnUse = void>
[[nodiscard]] Eigen::Index pivoted_qr_rank(Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>> a,
                                           double rtol) {
  return BasicPivotedQr<CompiledOnUse>(a, rtol).rank();
}

}  // namespace ctrlkit::detail
