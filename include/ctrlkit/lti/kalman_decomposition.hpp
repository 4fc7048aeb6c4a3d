// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Kalman decomposition of an LTI model (continuous or discrete) into its reachable/unreachable and
/// observable/unobservable parts.

#include <algorithm>
#include <limits>

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/SVD>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/lti/detail/linalg.hpp>
#include <ctrlkit/lti/state_space.hpp>

namespace ctrlkit::lti {

/// The model in Kalman-decomposition coordinates `x = T z`, blocks ordered (r ō, r o, r̄ ō, r̄ o)
/// (r: reachable, o: observable; bars negate):
///
///     T⁻¹AT = [A11 A12 A13 A14;  0 A22 0 A24;  0 0 A33 A34;  0 0 0 A44],
///     T⁻¹B  = [B1; B2; 0; 0],    C T = [0 C2 0 C4].
///
/// The reachable subspace is spanned by blocks 1–2, the unobservable one by blocks 1 and 3, and
/// (A22, B2, C2, D) is a minimal realization with the model's transfer function. Within each pair
/// the columns of T are orthonormal; across blocks T is only invertible (`condition` tells how well).
struct KalmanDecomposition {
  StateSpaceModel model;  ///< (T⁻¹AT, T⁻¹B, CT, D, T⁻¹x0), the model's sample_time; noise terms empty
  Eigen::MatrixXd T;      ///< n x n, x = T z
  Eigen::Index reachable_unobservable = 0;    ///< size of block 1 (r ō)
  Eigen::Index reachable_observable = 0;      ///< size of block 2 (r o), the minimal order
  Eigen::Index unreachable_unobservable = 0;  ///< size of block 3 (r̄ ō)
  Eigen::Index unreachable_observable = 0;    ///< size of block 4 (r̄ o)
  double condition = 1.0;                     ///< 2-norm condition number of T
};

/// Kalman decomposition of (A, B, C, D).
///
/// The reachable subspace R of (A, B) and the observable subspace of (A, C) come from the orthogonal
/// staircase (`rank_tolerance` relative to ‖B‖, ‖C‖ and ‖A‖); the unobservable subspace N is the
/// orthogonal complement of the latter. Principal angles between R and N split them: directions of N
/// whose distance to R is below `rank_tolerance` span R ∩ N (block 1), the rest of R is block 2, the rest
/// of N block 3, and the orthogonal complement of R + N block 4.
/// \param model A, B, C, D (K and covariances are ignored).
/// \param rank_tolerance relative threshold of the rank decisions (default √ε, as MATLAB's `minreal`).
/// \throws ctrlkit::invalid_argument on inconsistent sizes, NaN/Inf or a tolerance outside (0, 1).
template <class CompiledOnUse = void>
[[nodiscard]] KalmanDecomposition kalman_decomposition(const StateSpaceModel& model,
                                                       double rank_tolerance = 1.5e-8) {
  constexpr const char* fn = "ctrlkit::lti::kalman_decomposition";
  detail::check_realization_input(model, rank_tolerance, fn);
  const Eigen::Index n = model.states();
  CTRLKIT_REQUIRE(n >= 1, fn, "A: expected at least one state, got ", n);
  const Eigen::MatrixXd r = detail::krylov_basis(model.A, model.B, rank_tolerance);
  const Eigen::MatrixXd o = detail::krylov_basis(model.A.transpose(), model.C.transpose(), rank_tolerance);
  Eigen::MatrixXd nb(n, n - o.cols());  // unobservable subspace = complement of the observable one
  if (nb.cols() > 0) {
    nb = detail::svd(o, detail::svd_full_u).U.rightCols(nb.cols());
  }
  // Principal vectors of (R, N): Rᵀ N = U Σ Vᵀ orders both bases by increasing angle.
  Eigen::MatrixXd r_sorted = r, n_sorted = nb;
  Eigen::Index common = 0;
  if (r.cols() > 0 && nb.cols() > 0) {
    const detail::Svd svd = detail::svd(r.transpose() * nb, detail::svd_full_u | detail::svd_full_v);
    r_sorted = r * svd.U;
    n_sorted = nb * svd.V;
    const Eigen::Index k = std::min(r.cols(), nb.cols());
    while (common < k) {  // sin of the angle, accurate for small angles (unlike 1 - cos)
      const Eigen::VectorXd w = n_sorted.col(common);
      if ((w - r * (r.transpose() * w)).norm() >= rank_tolerance) break;
      ++common;
    }
    common = std::max(common, r.cols() + nb.cols() - n);  // dim(R + N) <= n, whatever the rounding
  }
  KalmanDecomposition out;
  out.reachable_unobservable = common;
  out.reachable_observable = r.cols() - common;
  out.unreachable_unobservable = nb.cols() - common;
  out.unreachable_observable = n - r.cols() - nb.cols() + common;
  Eigen::MatrixXd span(n, r.cols() + nb.cols() - common);  // R + N
  span << r_sorted, n_sorted.rightCols(nb.cols() - common);
  out.T.resize(n, n);
  out.T << n_sorted.leftCols(common), r_sorted.rightCols(r.cols() - common),
      n_sorted.rightCols(nb.cols() - common), Eigen::MatrixXd(n, out.unreachable_observable);
  if (out.unreachable_observable > 0) {
    out.T.rightCols(out.unreachable_observable) =
        detail::svd(span, detail::svd_full_u).U.rightCols(out.unreachable_observable);
  }
  const Eigen::VectorXd sv = detail::svd(out.T).values;
  out.condition = sv(n - 1) > 0.0 ? sv(0) / sv(n - 1) : std::numeric_limits<double>::infinity();
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(out.T);
  out.model.A = lu.solve(model.A * out.T);
  out.model.B = lu.solve(model.B);
  out.model.C = model.C * out.T;
  out.model.D = model.D;
  out.model.sample_time = model.sample_time;
  if (model.x0.size() == n) out.model.x0 = lu.solve(model.x0);
  return out;
}

}  // namespace ctrlkit::lti
