// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// `TrainStRidge`: PDE-FIND's sparse regression, ridge STLSQ (SINDy's `Stlsq`) with a search over
/// the threshold scored on held-out points with an L0 penalty.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/on_use.hpp>
#include <ctrlkit/identification/pde/linear_system.hpp>
#include <ctrlkit/identification/pde/model.hpp>
#include <ctrlkit/identification/sindy/optimizers/normal_equations.hpp>
#include <ctrlkit/identification/sindy/optimizers/optimizer_result.hpp>
#include <ctrlkit/identification/sindy/optimizers/stlsq.hpp>

namespace ctrlkit::identification::pde {

/// PDE-FIND's `TrainSTRidge` (Rudy et al. 2017, supplementary Algorithm 2):
/// 1. split the points at random into a training (fraction `split`) and a test set;
/// 2. score a coefficient matrix xi by ||U_t,test - Theta_test xi||_F + l0_penalty nnz(xi), with
///    l0_penalty = 0.001 cond(Theta) unless given (cond: 2-norm condition number of all rows);
/// 3. start from the least-squares fit on the training set, then for `max_iter` rounds fit
///    STRidge with tolerance tol (= `sindy::Stlsq` with threshold tol, alpha = lambda,
///    `stridge_iter` iterations, columns scaled to unit 2-norm, least-squares refit on the support)
///    on the training set: if the score did not get worse, keep it and raise tol by d_tol;
///    otherwise go back to tol - 2 d_tol (>= 0), shrink d_tol to 2 d_tol / (max_iter - round), and
///    step tol forward by the new d_tol.
/// The tolerance applies to the coefficients of the normalised columns (their scale grows with
/// sqrt(N)), as in PDE-FIND. Differences from PDE-FIND's code: STRidge is fitted on the training
/// points (PDE-FIND's `TrainSTRidge` passes all points, so its test set is not held out); all targets
/// share one tolerance and the score sums their residuals; when every coefficient falls below the
/// tolerance the fit is zero (PDE-FIND returns the unthresholded ridge fit there).
struct TrainStRidge {
  double lambda = 1e-5;           ///< ridge weight on the normalised columns (PDE-FIND's lam, >= 0)
  double tolerance_step = 1.0;    ///< initial tolerance and its step d_tol (> 0)
  int max_iter = 25;              ///< rounds of the tolerance search (>= 1)
  int stridge_iter = 10;          ///< thresholding iterations of each STRidge fit (>= 1)
  double l0_penalty = -1.0;       ///< weight of nnz(xi) in the score; < 0: 0.001 cond(Theta)
  bool normalize_columns = true;  ///< scale the columns to unit 2-norm (PDE-FIND's normalize = 2)
  double split = 0.8;             ///< fraction of the points used for training, in (0, 1)
  std::uint64_t seed = 0;         ///< seed of the split (std::mt19937_64)

  /// What the search found.
  struct Result {
    sindy::OptimizerResult fit;  ///< the best coefficients (on the system's unknowns)
    double tolerance = 0.0;      ///< tolerance of the best fit (0: the least-squares start won)
    double l0_penalty = 0.0;     ///< the penalty used
    double score = 0.0;          ///< its test score
  };

  /// Runs the search on the system `s`. \throws ctrlkit::invalid_argument on a bad option or fewer
  /// than 2 points.
  template <class CompiledOnUse = void>
  [[nodiscard]] Result operator()(const LinearSystem& s) const {
    const Eigen::Index n = s.points();
    check(n);
    const std::vector<char> train = training_mask(n);
    sindy::NormalEquations ne_train(int(s.theta.cols()), int(s.rhs.cols())),
        ne_test(int(s.theta.cols()), int(s.rhs.cols()));
    // One pass over the rows: each block's training and test rows are gathered into two small buffers
    // and added to their statistics (the same sums as two 0/1-weighted passes over all rows, in
    // another order, at half the flops).
    const int p = int(s.theta.cols()), c = int(s.rhs.cols()), parts = s.is_complex ? 2 : 1;
    constexpr Eigen::Index block = 2048;
    on_use_t<Eigen::MatrixXd, CompiledOnUse> th(parts * block, p), rh(parts * block, c);
    std::vector<Eigen::Index> rows;
    for (Eigen::Index k0 = 0; k0 < n; k0 += block) {
      const Eigen::Index k1 = std::min(n, k0 + block);
      for (const char want : {char(1), char(0)}) {
        rows.clear();
        for (int part = 0; part < parts; ++part)
          for (Eigen::Index q = k0; q < k1; ++q)
            if (train[std::size_t(q)] == want) rows.push_back(q + part * n);
        const Eigen::Index m = Eigen::Index(rows.size());
        if (m == 0) continue;
        for (int j = 0; j < p; ++j)
          for (Eigen::Index i = 0; i < m; ++i) th(i, j) = s.theta(rows[std::size_t(i)], j);
        for (int j = 0; j < c; ++j)
          for (Eigen::Index i = 0; i < m; ++i) rh(i, j) = s.rhs(rows[std::size_t(i)], j);
        (want ? ne_train : ne_test).add(th.topRows(m), rh.topRows(m));
      }
    }
    return search<CompiledOnUse>(ne_train, ne_test);
  }

  /// Checks the options for a system of n points. \throws ctrlkit::invalid_argument on a bad option or
  /// fewer than 2 points.
  void check(Eigen::Index n) const {
    constexpr const char* fn = "ctrlkit::identification::pde::TrainStRidge";
    CTRLKIT_REQUIRE(lambda >= 0.0 && std::isfinite(lambda), fn, "lambda must be >= 0, got ", lambda);
    CTRLKIT_REQUIRE(tolerance_step > 0.0 && std::isfinite(tolerance_step), fn,
                    "tolerance_step must be > 0, got ", tolerance_step);
    CTRLKIT_REQUIRE(max_iter >= 1 && stridge_iter >= 1, fn, "max_iter and stridge_iter must be >= 1, got ",
                    max_iter, " and ", stridge_iter);
    CTRLKIT_REQUIRE(split > 0.0 && split < 1.0, fn, "split must be in (0, 1), got ", split);
    CTRLKIT_REQUIRE(n >= 2, fn, "need at least 2 points, got ", n);
  }

  /// The split of n points: 1 for a training point, 0 for a test point (the first floor(n split),
  /// clamped to 1..n-1, of a std::shuffle of 0..n-1 by std::mt19937_64{seed}).
  [[nodiscard]] std::vector<char> training_mask(Eigen::Index n) const {
    std::vector<Eigen::Index> perm(static_cast<std::size_t>(n));
    std::iota(perm.begin(), perm.end(), Eigen::Index(0));
    std::mt19937_64 gen(seed);
    std::shuffle(perm.begin(), perm.end(), gen);
    const Eigen::Index ntrain = std::clamp<Eigen::Index>(Eigen::Index(double(n) * split), 1, n - 1);
    std::vector<char> train(static_cast<std::size_t>(n), 0);
    for (Eigen::Index k = 0; k < ntrain; ++k) train[std::size_t(perm[std::size_t(k)])] = 1;
    return train;
  }

  /// The search (steps 2 and 3 above) on the statistics of the training and the test points.
  /// \throws ctrlkit::invalid_argument as `sindy::Stlsq` does.
  template <class CompiledOnUse = void>
  [[nodiscard]] Result search(const sindy::NormalEquations& ne_train,
                              const sindy::NormalEquations& ne_test) const {
    Result best;
    best.l0_penalty = l0_penalty;
    if (l0_penalty < 0.0) {
      sindy::NormalEquations all = ne_train;
      all.merge(ne_test);
      const on_use_t<Eigen::VectorXd, CompiledOnUse> ev =
          Eigen::SelfAdjointEigenSolver<on_use_t<Eigen::MatrixXd, CompiledOnUse>>(all.gram(),
                                                                                  Eigen::EigenvaluesOnly)
              .eigenvalues();
      const double lo = ev.minCoeff(), hi = ev.maxCoeff();
      const double cond = lo > 0.0 ? std::sqrt(hi / lo) : 1.0 / std::numeric_limits<double>::epsilon();
      best.l0_penalty = 1e-3 * cond;
    }
    const auto score = [&](const sindy::OptimizerResult& r) {
      return std::sqrt(ne_test.residual_energy(r.coefficients).sum()) +
             best.l0_penalty * double((r.coefficients.array() != 0.0).count());
    };
    sindy::Stlsq ls;
    ls.threshold = 0.0;
    ls.alpha = 0.0;
    ls.max_iter = 1;
    ls.normalize_columns = normalize_columns;
    ls.unbias = false;
    best.fit = ls(ne_train);
    best.score = score(best.fit);
    double tol = tolerance_step, dtol = tolerance_step;
    sindy::Stlsq str;
    str.alpha = lambda;
    str.max_iter = stridge_iter;
    str.normalize_columns = normalize_columns;
    str.unbias = true;
    for (int it = 0; it < max_iter; ++it) {
      str.threshold = tol;
      sindy::OptimizerResult r = str(ne_train);
      const double e = score(r);
      if (e <= best.score) {
        best.score = e;
        best.fit = std::move(r);
        best.tolerance = tol;
        tol += dtol;
      } else {
        tol = std::max(0.0, tol - 2.0 * dtol);
        dtol = 2.0 * dtol / double(max_iter - it);
        tol += dtol;
      }
    }
    return best;
  }
};

/// Identifies the PDE by `TrainStRidge`. \throws as `TrainStRidge::operator()` does.
template <class CompiledOnUse = void>
[[nodiscard]] PdeModel identify(const LinearSystem& s, const TrainStRidge& optimizer) {
  return make_model<CompiledOnUse>(s, optimizer(s).fit);
}

/// Identifies the PDE of `u` by `TrainStRidge` without forming the system: the same points, library
/// and split as `identify(build_linear_system(u, spec, opt), optimizer)`, but the rows are evaluated
/// block by block of times (a few thousand points) and added to the training and test statistics at
/// once, so that memory beyond the field is O(block (p + C) + p^2 + N) instead of the N x p Theta
/// (62 MB for Table 1's KS set) and the derivatives on the whole grid. The statistics equal those of
/// the system up to the order of the sums (rounding). \throws as `build_linear_system` and
/// `TrainStRidge::operator()` do.
template <class CompiledOnUse = void>
[[nodiscard]] PdeModel identify(const FieldData& u, const LibrarySpec& spec, const TrainStRidge& optimizer,
                                const SystemOptions& opt = {}) {
  LinearSystem s;
  const detail::Region1d r =
      detail::prepare_system<CompiledOnUse>(u, spec, opt, "ctrlkit::identification::pde::identify", s);
  const Eigen::Index n = s.points();
  optimizer.check(n);
  const std::vector<char> train = optimizer.training_mask(n);
  const int parts = s.is_complex ? 2 : 1, p = parts * s.features(), c = u.components();
  sindy::NormalEquations ne_train(p, c), ne_test(p, c);
  const Eigen::Index block = detail::system_block_points * 2;  // >= the points of a block
  on_use_t<Eigen::MatrixXd, CompiledOnUse> th(parts * block, p), rh(parts * block, c);
  std::vector<Eigen::Index> pts;
  const auto run = [&](auto& rows) {
    detail::for_each_block(rows, s, r, [&](Eigen::Index k0, Eigen::Index k1) {
      for (const char want : {char(1), char(0)}) {
        pts.clear();
        for (Eigen::Index q = k0; q < k1; ++q)
          if (train[std::size_t(q)] == want) pts.push_back(q);
        const Eigen::Index m = Eigen::Index(pts.size());
        if (m == 0) continue;
        if (th.rows() < parts * m) {
          th.resize(parts * m, p);
          rh.resize(parts * m, c);
        }
        rows.fill(pts.data(), m, th.topRows(m), th.middleRows(s.is_complex ? m : 0, m), rh.topRows(m),
                  rh.middleRows(s.is_complex ? m : 0, m));
        (want ? ne_train : ne_test).add(th.topRows(parts * m), rh.topRows(parts * m));
      }
    });
  };
  detail::with_system_rows(u, spec, opt, s, r, run);
  s.theta.resize(0, p);
  s.rhs.resize(0, c);
  return make_model<CompiledOnUse>(s, optimizer.search<CompiledOnUse>(ne_train, ne_test).fit);
}

}  // namespace ctrlkit::identification::pde
