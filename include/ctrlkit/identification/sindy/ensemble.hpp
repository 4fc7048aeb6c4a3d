// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// `fit_ensemble`: E-SINDy (Fasel et al. 2022; PySINDy's `EnsembleOptimizer`): bagging over samples
/// and/or library terms, with median or mean aggregation and inclusion probabilities.

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/status.hpp>
#include <ctrlkit/identification/sindy/feature_library/feature_library.hpp>
#include <ctrlkit/identification/sindy/fit.hpp>
#include <ctrlkit/identification/sindy/model.hpp>
#include <ctrlkit/identification/sindy/optimizers/normal_equations.hpp>
#include <ctrlkit/identification/sindy/optimizers/stlsq.hpp>

namespace ctrlkit::identification::sindy {

/// Options of `fit_ensemble`.
struct EnsembleOptions {
  int models = 20;               ///< ensemble size
  bool bagging = true;           ///< resample the samples (with replacement) for each model
  Eigen::Index subset = 0;       ///< samples drawn per model (0: all N)
  bool library_bagging = false;  ///< drop `candidates_to_drop` random features per model
  int candidates_to_drop = 1;    ///< features dropped per model with library bagging
  /// How the ensemble's coefficients are combined.
  enum class Aggregation {
    median,  ///< entrywise median (PySINDy's default for bagging)
    mean,    ///< entrywise mean
  };
  Aggregation aggregation = Aggregation::median;  ///< combination rule
  double inclusion_threshold =
      0.0;                 ///< zero aggregated coefficients whose inclusion probability is below this
  std::uint64_t seed = 1;  ///< seed of the std::mt19937_64 drawing the resamples
};

/// The ensemble's models and their aggregate.
struct EnsembleFit {
  SindyModel model;                           ///< the aggregated model
  std::vector<Eigen::MatrixXd> coefficients;  ///< each member's Xi (p x m)
  Eigen::MatrixXd inclusion;                  ///< fraction of members in which each coefficient is nonzero
  /// Each member's `OptimizerResult::status`, in member order.
  std::vector<Status> member_status;
  /// `rank_deficient` if some member's status was (its minimum-norm coefficients are one of many
  /// least-squares answers, and the aggregate includes them), else `no_convergence` if some member's
  /// was, else `success`. `member_status` says which members.
  Status status = Status::success;
};

/// E-SINDy on one trajectory: `models` fits of `opt` on bootstrap resamples of the rows of (z, dx)
/// (sample weights = bootstrap counts, so each member costs one weighted, blocked Gram pass, O(N p^2),
/// and no copy of the data; library bagging selects rows and columns of the member's Gram matrix) and/or
/// on random sub-libraries, aggregated entrywise. Members are seeded deterministically from `seed`.
/// \throws ctrlkit::invalid_argument on bad options or data (see `fit`).
template <GramOptimizer Optimizer = Stlsq>
[[nodiscard]] EnsembleFit fit_ensemble(const FeatureLibrary& lib, const Eigen::Ref<const Eigen::MatrixXd>& z,
                                       const Eigen::Ref<const Eigen::MatrixXd>& dx, const Optimizer& opt = {},
                                       const EnsembleOptions& eo = {}) {
  constexpr const char* fn = "ctrlkit::identification::sindy::fit_ensemble";
  CTRLKIT_REQUIRE(eo.models >= 1, fn, "models must be >= 1, got ", eo.models);
  CTRLKIT_REQUIRE(z.cols() == lib.inputs(), fn, "data: expected ", lib.inputs(), " columns, got ", z.cols());
  CTRLKIT_REQUIRE(dx.rows() == z.rows() && dx.cols() >= 1 && dx.cols() <= lib.inputs(), fn,
                  "derivatives: expected ", z.rows(), " rows and 1..", lib.inputs(), " columns, got ",
                  dx.rows(), "x", dx.cols());
  CTRLKIT_REQUIRE(!eo.library_bagging || (eo.candidates_to_drop >= 0 && eo.candidates_to_drop < lib.size()),
                  fn, "candidates_to_drop must be in [0, ", lib.size(), "), got ", eo.candidates_to_drop);
  CTRLKIT_REQUIRE_FINITE(z, fn, "data");
  CTRLKIT_REQUIRE_FINITE(dx, fn, "derivatives");
  const Eigen::Index n = z.rows();
  const int p = lib.size(), m = int(dx.cols());
  const Eigen::Index draws = eo.subset > 0 ? eo.subset : n;
  const Eigen::MatrixXd theta = lib.evaluate(z);
  NormalEquations full(p, m);
  full.add(theta, dx);
  detail::check_statistics(full, lib, fn);
  std::mt19937_64 gen(eo.seed);
  std::uniform_int_distribution<Eigen::Index> pick(0, n - 1);
  EnsembleFit out{
      SindyModel(lib, Eigen::MatrixXd::Zero(p, m), m), {}, Eigen::MatrixXd::Zero(p, m), {}, Status::success};
  Eigen::VectorXd w(n);
  for (int k = 0; k < eo.models; ++k) {
    std::vector<int> keep(static_cast<std::size_t>(p));
    for (int j = 0; j < p; ++j) keep[std::size_t(j)] = j;
    if (eo.library_bagging) {
      std::shuffle(keep.begin(), keep.end(), gen);
      keep.resize(std::size_t(p - eo.candidates_to_drop));
      std::sort(keep.begin(), keep.end());
    }
    // Exact per-sample bootstrap: the counts are weights of one blocked Gram pass over the full library;
    // library bagging then takes the sub-library's rows and columns of that Gram matrix.
    NormalEquations bag(p, m);
    if (eo.bagging) {
      w.setZero();
      for (Eigen::Index i = 0; i < draws; ++i) w(pick(gen)) += 1.0;
      bag.add_weighted(theta, dx, w);
    }
    const NormalEquations& all = eo.bagging ? bag : full;
    const NormalEquations ne = eo.library_bagging ? all.select(keep) : all;
    const OptimizerResult r = opt(ne);
    out.member_status.push_back(r.status);
    if (r.status == Status::rank_deficient || (r.status != Status::success && out.status == Status::success))
      out.status = r.status;
    Eigen::MatrixXd xi = Eigen::MatrixXd::Zero(p, m);
    for (std::size_t i = 0; i < keep.size(); ++i) xi.row(keep[i]) = r.coefficients.row(Eigen::Index(i));
    out.inclusion += (xi.array() != 0.0).cast<double>().matrix();
    out.coefficients.push_back(std::move(xi));
  }
  out.inclusion /= double(eo.models);
  Eigen::MatrixXd agg(p, m);
  std::vector<double> vals(std::size_t(eo.models));
  for (int j = 0; j < p; ++j)
    for (int t = 0; t < m; ++t) {
      for (int k = 0; k < eo.models; ++k) vals[std::size_t(k)] = out.coefficients[std::size_t(k)](j, t);
      if (eo.aggregation == EnsembleOptions::Aggregation::mean) {
        double s = 0.0;
        for (double v : vals) s += v;
        agg(j, t) = s / double(eo.models);
      } else {
        std::sort(vals.begin(), vals.end());
        const std::size_t h = vals.size() / 2;
        agg(j, t) = vals.size() % 2 == 1 ? vals[h] : 0.5 * (vals[h - 1] + vals[h]);
      }
      if (out.inclusion(j, t) < eo.inclusion_threshold) agg(j, t) = 0.0;
    }
  out.model = SindyModel(lib, agg, m);
  return out;
}

}  // namespace ctrlkit::identification::sindy
