// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Ridge / least-squares solves restricted to a subset of features, from the Gram matrices.

#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/QR>

#include <ctrlkit/core/on_use.hpp>

namespace ctrlkit::detail {

/// Solution of one restricted normal-equation solve.
struct SubsetSolve {
  Eigen::VectorXd w;            ///< coefficients on the subset
  double rcond = 1.0;           ///< reciprocal condition estimate of the scaled (G_SS + alpha I)
  bool rank_deficient = false;  ///< the scaled matrix was singular to working precision
};

/// Indices j with mask(j) true.
template <class CompiledOnUse = void>
std::vector<int> support_indices(
    const Eigen::Ref<const on_use_t<Eigen::Array<bool, Eigen::Dynamic, 1>, CompiledOnUse>>& mask) {
  std::vector<int> idx;
  for (int j = 0; j < int(mask.size()); ++j)
    if (mask(j)) idx.push_back(j);
  return idx;
}

/// Solves (G_SS + alpha I) w = b_S, the ridge problem min ||y - Theta_S w||^2 + alpha ||w||^2
/// (scikit-learn's `ridge_regression`, solver "cholesky"), after scaling G_SS to unit diagonal:
/// with D = diag(G_SS + alpha I)^(-1/2), solve (D (G_SS + alpha I) D) v = D b, w = D v. Scaling
/// leaves the solution unchanged in exact arithmetic and makes the Cholesky factor's accuracy
/// depend on the features' collinearity only, not on their magnitudes. A singular scaled matrix
/// falls back to the minimum-norm solution (complete orthogonal decomposition).
template <class CompiledOnUse = void>
SubsetSolve solve_subset(const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& gram,
                         const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& b,
                         const std::vector<int>& idx, double alpha) {
  const int k = int(idx.size());
  on_use_t<Eigen::MatrixXd, CompiledOnUse> a(k, k);
  on_use_t<Eigen::VectorXd, CompiledOnUse> r(k), d(k);
  for (int i = 0; i < k; ++i) {
    r(i) = b(idx[std::size_t(i)]);
    for (int j = 0; j < k; ++j) a(i, j) = gram(idx[std::size_t(i)], idx[std::size_t(j)]);
    a(i, i) += alpha;
  }
  for (int i = 0; i < k; ++i) d(i) = a(i, i) > 0.0 ? 1.0 / std::sqrt(a(i, i)) : 1.0;
  const on_use_t<Eigen::MatrixXd, CompiledOnUse> s = d.asDiagonal() * a * d.asDiagonal();
  const on_use_t<Eigen::VectorXd, CompiledOnUse> rs = d.cwiseProduct(r);
  SubsetSolve out;
  Eigen::LLT<on_use_t<Eigen::MatrixXd, CompiledOnUse>> llt(s);
  const double eps = std::numeric_limits<double>::epsilon();
  out.rcond = llt.info() == Eigen::Success ? llt.rcond() : 0.0;
  if (llt.info() == Eigen::Success && out.rcond > double(k) * eps) {
    out.w = d.cwiseProduct(llt.solve(rs));
  } else {
    out.rank_deficient = true;
    Eigen::CompleteOrthogonalDecomposition<on_use_t<Eigen::MatrixXd, CompiledOnUse>> cod(s);
    out.w = d.cwiseProduct(cod.solve(rs));
  }
  return out;
}

}  // namespace ctrlkit::detail
