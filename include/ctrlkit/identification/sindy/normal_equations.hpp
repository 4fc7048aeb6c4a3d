// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// `NormalEquations`: the Gram matrices Theta^T Theta and Theta^T dX of a SINDy regression,
/// accumulated in one pass over data given in chunks (memory independent of the sample count).

#include <algorithm>
#include <limits>

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>

namespace ctrlkit::identification::sindy {

/// Sufficient statistics of the least-squares problems Theta Xi ~ Y with p features and m targets:
/// G = Theta^T W Theta (p x p), B = Theta^T W Y (p x m), sum of w y^2 and w y per target, the
/// (weighted) sample count, and each feature's range (to detect constant columns). Weights W are 1
/// unless given.
///
/// Numerics: the normal equations square the condition number of Theta. ctrlkit solves them after
/// symmetric diagonal scaling (unit-diagonal G), which removes the ill-conditioning due to feature
/// magnitudes (x vs x^2); what remains is the collinearity of the features, reported by the solvers
/// as a condition estimate (and `Status::rank_deficient` when it exceeds 1/eps). Batch fits refit the
/// final support by QR on the data when that estimate is poor (see `SindyOptions::qr_refit_condition`).
class NormalEquations {
 public:
  /// Empty statistics for `features` columns and `targets` right-hand sides.
  NormalEquations(int features, int targets)
      : gram_(Eigen::MatrixXd::Zero(features, features)),
        moment_(Eigen::MatrixXd::Zero(features, targets)),
        yy_(Eigen::VectorXd::Zero(targets)),
        ysum_(Eigen::VectorXd::Zero(targets)),
        lo_(Eigen::VectorXd::Constant(features, std::numeric_limits<double>::infinity())),
        hi_(Eigen::VectorXd::Constant(features, -std::numeric_limits<double>::infinity())) {}

  /// Adds a chunk of samples: `theta` (rows x p) and `y` (rows x m). O(rows p (p + m)) flops.
  void add(const Eigen::Ref<const Eigen::MatrixXd>& theta, const Eigen::Ref<const Eigen::MatrixXd>& y) {
    CTRLKIT_ASSERT(theta.cols() == features() && y.cols() == targets() && theta.rows() == y.rows(),
                   "NormalEquations::add: shape mismatch");
    if (theta.rows() == 0) return;
    gram_.selfadjointView<Eigen::Lower>().rankUpdate(theta.transpose());
    moment_.noalias() += theta.transpose() * y;
    yy_ += y.colwise().squaredNorm().transpose();
    ysum_ += y.colwise().sum().transpose();
    lo_ = lo_.cwiseMin(theta.colwise().minCoeff().transpose());
    hi_ = hi_.cwiseMax(theta.colwise().maxCoeff().transpose());
    weight_ += double(theta.rows());
    rows_ += theta.rows();
  }

  /// Adds a chunk with per-sample weights `w` (rows), e.g. bootstrap counts.
  void add_weighted(const Eigen::Ref<const Eigen::MatrixXd>& theta,
                    const Eigen::Ref<const Eigen::MatrixXd>& y, const Eigen::Ref<const Eigen::VectorXd>& w) {
    CTRLKIT_ASSERT(w.size() == theta.rows(), "NormalEquations::add_weighted: shape mismatch");
    const Eigen::MatrixXd wt = theta.array().colwise() * w.array();
    gram_.triangularView<Eigen::Lower>() += wt.transpose() * theta;
    moment_.noalias() += wt.transpose() * y;
    yy_ += (y.array().square().colwise() * w.array()).colwise().sum().matrix().transpose();
    ysum_ += (y.array().colwise() * w.array()).colwise().sum().matrix().transpose();
    for (Eigen::Index i = 0; i < theta.rows(); ++i)
      if (w(i) != 0.0) {
        lo_ = lo_.cwiseMin(theta.row(i).transpose());
        hi_ = hi_.cwiseMax(theta.row(i).transpose());
      }
    weight_ += w.sum();
    rows_ += theta.rows();
  }

  /// Adds another accumulator's statistics (e.g. another trajectory, or another thread's chunk).
  void merge(const NormalEquations& o) {
    CTRLKIT_ASSERT(o.features() == features() && o.targets() == targets(),
                   "NormalEquations::merge: shape mismatch");
    gram_ += o.gram_;
    moment_ += o.moment_;
    yy_ += o.yy_;
    ysum_ += o.ysum_;
    lo_ = lo_.cwiseMin(o.lo_);
    hi_ = hi_.cwiseMax(o.hi_);
    weight_ += o.weight_;
    rows_ += o.rows_;
  }

  /// p, the number of features.
  [[nodiscard]] int features() const noexcept { return int(gram_.rows()); }
  /// m, the number of targets.
  [[nodiscard]] int targets() const noexcept { return int(moment_.cols()); }
  /// Number of rows added (samples).
  [[nodiscard]] Eigen::Index rows() const noexcept { return rows_; }
  /// Total weight (equals rows() without weights).
  [[nodiscard]] double weight() const noexcept { return weight_; }
  /// G = Theta^T Theta, full symmetric p x p.
  [[nodiscard]] Eigen::MatrixXd gram() const {
    Eigen::MatrixXd g = gram_.selfadjointView<Eigen::Lower>();
    return g;
  }
  /// B = Theta^T Y, p x m.
  [[nodiscard]] const Eigen::MatrixXd& moment() const noexcept { return moment_; }
  /// sum_i y_ij^2 per target (for residuals).
  [[nodiscard]] const Eigen::VectorXd& target_energy() const noexcept { return yy_; }
  /// sum_i y_ij per target (for R^2).
  [[nodiscard]] const Eigen::VectorXd& target_sum() const noexcept { return ysum_; }
  /// Smallest value of each feature over the data.
  [[nodiscard]] const Eigen::VectorXd& feature_min() const noexcept { return lo_; }
  /// Largest value of each feature over the data.
  [[nodiscard]] const Eigen::VectorXd& feature_max() const noexcept { return hi_; }

  /// Residual sum of squares ||Y - Theta Xi||^2 per target, from the statistics alone.
  [[nodiscard]] Eigen::VectorXd residual_energy(const Eigen::Ref<const Eigen::MatrixXd>& xi) const {
    const Eigen::MatrixXd g = gram();
    Eigen::VectorXd r(targets());
    for (int j = 0; j < targets(); ++j)
      r(j) = std::max(0.0, yy_(j) - 2.0 * xi.col(j).dot(moment_.col(j)) + xi.col(j).dot(g * xi.col(j)));
    return r;
  }

 private:
  Eigen::MatrixXd gram_;  // lower triangle only
  Eigen::MatrixXd moment_;
  Eigen::VectorXd yy_, ysum_, lo_, hi_;
  double weight_ = 0.0;
  Eigen::Index rows_ = 0;
};

}  // namespace ctrlkit::identification::sindy
