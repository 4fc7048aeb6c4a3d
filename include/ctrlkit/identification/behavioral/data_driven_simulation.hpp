// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Data-driven simulation by Willems' fundamental lemma: predict the output of an unknown LTI
/// system for a given future input from one recorded trajectory, without a model.

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/QR>
#include <Eigen/SVD>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/on_use.hpp>
#include <ctrlkit/core/status.hpp>
#include <ctrlkit/identification/behavioral/persistency_of_excitation.hpp>
#include <ctrlkit/identification/behavioral/trajectory_hankel.hpp>
#include <ctrlkit/identification/subspace/block_hankel.hpp>

namespace ctrlkit::identification::behavioral {

/// Options of `simulate_data_driven`.
struct DataDrivenOptions {
  double regularization =
      0.0;  ///< λ >= 0, finite: g = argmin ||[U_p; Y_p; U_f] g - [u_ini; y_ini; u]||² + λ ||g||²
  Eigen::Index order = -1;  ///< known state dimension n (-1: estimated from the rank of the data Hankel)
  double rank_tolerance =
      1e-10;  ///< relative threshold of rank decisions and of the minimum-norm solve, in (0, 1)
  bool low_rank =
      false;  ///< replace the data Hankel by its best rank-(L m + n) approximation (needs `order`)
};

/// Result of `simulate_data_driven`.
struct DataDrivenResult {
  Eigen::MatrixXd y;                  ///< τ x p predicted future output (samples as rows)
  Eigen::VectorXd g;                  ///< combination of Hankel columns
  Status status = Status::success;    ///< rank_deficient when y is not determined uniquely (see the flags)
  bool persistently_exciting = true;  ///< u_d is persistently exciting of order L + n (L = T_ini + τ)
  bool tini_below_lag = false;  ///< T_ini is smaller than the estimated lag: y_ini does not fix the state
  Eigen::Index estimated_order =
      -1;  ///< n from rank H_L(u_d, y_d) - L m (-1 if the data Hankel has full rank: noisy)
  Eigen::Index estimated_lag = -1;  ///< smallest ℓ with rank H_{ℓ+1} - rank H_ℓ = m (-1 if not found)
  Eigen::Index hankel_rank = 0;     ///< numerical rank of H_L(u_d, y_d)
  double residual = 0.0;  ///< ||[U_p; Y_p; U_f] g - [u_ini; y_ini; u]|| (0 for consistent exact data)
};

/// Given a recorded trajectory (u_d, y_d) of an LTI system, an initial trajectory (u_ini, y_ini) of length
/// T_ini and a future input u of length τ, returns the future output y = Y_f g with
/// `[U_p; Y_p; U_f] g = [u_ini; y_ini; u]` (slides, "data-driven simulation"). With λ = 0, g is the
/// minimum-norm solution. For noisy data two regularisations are available: ridge, λ > 0,
/// `g = Mᵀ (M Mᵀ + λ I)^{-1} b`, and `low_rank`, which first replaces the data Hankel matrix by its best
/// rank-(L m + n) approximation (the dimension of the exact behaviour restricted to length L). The output is
/// unique when u_d is persistently exciting of order T_ini + τ + n and T_ini >= lag; otherwise the result
/// carries `Status::rank_deficient` and the flags. \param ud, yd recorded data, T x m and T x p (samples as
/// rows). \param u_ini, y_ini initial trajectory, T_ini x m and T_ini x p; \param u future input, τ x m.
/// \throws ctrlkit::invalid_argument on inconsistent dimensions, NaN/Inf, λ < 0 or not finite,
/// `rank_tolerance` outside (0, 1), T_ini < 1, τ < 1, or data shorter than T_ini + τ.
template <class CompiledOnUse = void>
[[nodiscard]] DataDrivenResult simulate_data_driven(
    Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>> ud,
    Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>> yd,
    Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>> u_ini,
    Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>> y_ini,
    Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>> u, const DataDrivenOptions& options = {}) {
  constexpr const char* fn = "ctrlkit::identification::behavioral::simulate_data_driven";
  const Eigen::Index m = ud.cols(), p = yd.cols(), tini = u_ini.rows(), tau = u.rows();
  CTRLKIT_REQUIRE(m >= 1 && p >= 1, fn, "ud, yd: expected at least one input and one output, got ", m,
                  " and ", p);
  CTRLKIT_REQUIRE(yd.rows() == ud.rows(), fn, "yd: expected ", ud.rows(), " samples, got ", yd.rows());
  CTRLKIT_REQUIRE(tini >= 1, fn, "u_ini: expected at least 1 sample, got ", tini);
  CTRLKIT_REQUIRE(tau >= 1, fn, "u: expected at least 1 sample, got ", tau);
  CTRLKIT_REQUIRE_SIZE(u_ini, tini, m, fn, "u_ini");
  CTRLKIT_REQUIRE_SIZE(y_ini, tini, p, fn, "y_ini");
  CTRLKIT_REQUIRE(u.cols() == m, fn, "u: expected ", m, " columns, got ", u.cols());
  // +inf passed `>= 0` (g = 0, y = 0 with `success`); the tolerance feeds every rank decision.
  CTRLKIT_REQUIRE(options.regularization >= 0.0 && std::isfinite(options.regularization), fn,
                  "regularization: expected finite and >= 0, got ", options.regularization);
  CTRLKIT_REQUIRE(options.rank_tolerance > 0.0 && options.rank_tolerance < 1.0, fn,
                  "rank_tolerance: expected in (0, 1), got ", options.rank_tolerance);
  CTRLKIT_REQUIRE_FINITE(ud, fn, "ud");
  CTRLKIT_REQUIRE_FINITE(yd, fn, "yd");
  CTRLKIT_REQUIRE_FINITE(u_ini, fn, "u_ini");
  CTRLKIT_REQUIRE_FINITE(y_ini, fn, "y_ini");
  CTRLKIT_REQUIRE_FINITE(u, fn, "u");
  const Eigen::Index depth = tini + tau;
  CTRLKIT_REQUIRE(ud.rows() >= depth, fn, "ud: expected at least T_ini + tau = ", depth, " samples, got ",
                  ud.rows());
  const double rtol = options.rank_tolerance;

  CTRLKIT_REQUIRE(!options.low_rank || options.order >= 0, fn,
                  "low_rank: needs a known order (options.order >= 0)");
  on_use_t<Eigen::MatrixXd, CompiledOnUse> hu = subspace::block_hankel<CompiledOnUse>(ud, depth),
                                           hy = subspace::block_hankel<CompiledOnUse>(yd, depth);
  const Eigen::Index cols = hu.cols();
  if (options.low_rank) {
    // Noisy data give a full-rank Hankel matrix; exact trajectories span a subspace of dimension L m + n.
    on_use_t<Eigen::MatrixXd, CompiledOnUse> h(hu.rows() + hy.rows(), cols);
    h << hu, hy;
    Eigen::BDCSVD<on_use_t<Eigen::MatrixXd, CompiledOnUse>> svd(h, Eigen::ComputeThinU);
    const Eigen::Index r = std::min<Eigen::Index>(depth * m + options.order, svd.matrixU().cols());
    const on_use_t<Eigen::MatrixXd, CompiledOnUse> ur = svd.matrixU().leftCols(r);
    h = ur * (ur.transpose() * h);
    hu = h.topRows(hu.rows());
    hy = h.bottomRows(hy.rows());
  }
  on_use_t<Eigen::MatrixXd, CompiledOnUse> mtx(depth * m + tini * p, cols);
  mtx << hu.topRows(tini * m), hy.topRows(tini * p), hu.bottomRows(tau * m);
  on_use_t<Eigen::VectorXd, CompiledOnUse> b(mtx.rows());
  {
    Eigen::Index r = 0;
    for (Eigen::Index k = 0; k < tini; ++k, r += m) b.segment(r, m) = u_ini.row(k).transpose();
    for (Eigen::Index k = 0; k < tini; ++k, r += p) b.segment(r, p) = y_ini.row(k).transpose();
    for (Eigen::Index k = 0; k < tau; ++k, r += m) b.segment(r, m) = u.row(k).transpose();
  }
  DataDrivenResult res;
  if (options.regularization > 0.0) {
    const on_use_t<Eigen::MatrixXd, CompiledOnUse> gram =
        mtx * mtx.transpose() +
        options.regularization * on_use_t<Eigen::MatrixXd, CompiledOnUse>::Identity(mtx.rows(), mtx.rows());
    res.g = mtx.transpose() * gram.llt().solve(b);
  } else {
    Eigen::CompleteOrthogonalDecomposition<on_use_t<Eigen::MatrixXd, CompiledOnUse>> cod;
    cod.setThreshold(rtol);
    cod.compute(mtx);
    res.g = cod.solve(b);
  }
  res.residual = (mtx * res.g - b).norm();
  const on_use_t<Eigen::VectorXd, CompiledOnUse> yf = hy.bottomRows(tau * p) * res.g;
  res.y = Eigen::Map<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>(yf.data(), p, tau).transpose();

  // Diagnostics from ranks of the data Hankel matrices (one factorisation each, most of the cost of a
  // call). Noisy data give a full-rank H_L, from which no order and no lag can be read: then no other
  // rank is computed. Otherwise the depths are tried upwards only until the lag is found.
  res.hankel_rank = numerical_rank<CompiledOnUse>(trajectory_hankel<CompiledOnUse>(ud, yd, depth), rtol);
  if (res.hankel_rank < std::min(depth * (m + p), cols)) {
    res.estimated_order = res.hankel_rank - depth * m;
    Eigen::Index previous = 0;  // rank H_0
    for (Eigen::Index k = 0; k <= depth && k + 1 <= ud.rows(); ++k) {
      const Eigen::Index next = k + 1 == depth ? res.hankel_rank
                                               : numerical_rank<CompiledOnUse>(
                                                     trajectory_hankel<CompiledOnUse>(ud, yd, k + 1), rtol);
      if (next - previous == m) {
        res.estimated_lag = k;
        break;
      }
      previous = next;
    }
  }
  const Eigen::Index n = options.order >= 0 ? options.order : std::max<Eigen::Index>(res.estimated_order, 0);
  res.persistently_exciting =
      ud.rows() >= depth + n && is_persistently_exciting<CompiledOnUse>(ud, depth + n, rtol);
  res.tini_below_lag = res.estimated_lag >= 0 && tini < res.estimated_lag;
  if (!res.persistently_exciting || res.tini_below_lag) res.status = Status::rank_deficient;
  return res;
}

}  // namespace ctrlkit::identification::behavioral
