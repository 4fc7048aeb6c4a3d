// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Subspace identification of discrete-time state-space models: N4SID, MOESP (PO-MOESP) and CVA
/// as one weighted low-rank problem on the triangular factor of the block Hankel matrix, with the
/// per-method entry points `n4sid`, `moesp` and `cva`.

#include <algorithm>
#include <cmath>
#include <complex>
#include <concepts>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/status.hpp>
#include <ctrlkit/identification/subspace/detail/linalg.hpp>
#include <ctrlkit/identification/subspace/hankel_correlation.hpp>
#include <ctrlkit/identification/subspace/hankel_factor.hpp>
#include <ctrlkit/identification/subspace/input_matrices.hpp>
#include <ctrlkit/lti/detail/eigenvalues.hpp>
#include <ctrlkit/lti/state_space.hpp>

namespace ctrlkit::identification::subspace {

/// The weighting of the low-rank step `W1 O W2` (O = oblique projection of Y_f along U_f onto W_p).
///
/// The names follow Van Overschee and De Moor (1996, §4.3, Table 4.1). **SLICOT's, Octave's and
/// python-control's `n4sid` is not `n4sid` here**: SLICOT's IB01AD (METH = 'M', what Octave's `n4sid`
/// calls) decomposes the MOESP-weighted matrix, with the same singular values up to a constant factor and
/// the same A as `moesp`; `slicot_n4sid` names that choice. MATLAB's `n4sid` chooses its weighting itself
/// (`N4Weight` 'auto': MOESP, CVA or SSARX).
enum class SubspaceMethod {
  n4sid,  ///< Unweighted N4SID: W1 = I, W2 = I (Van Overschee and De Moor's N4SID weighting).
  moesp,  ///< PO-MOESP: W1 = I, W2 = Π⊥_{U_f} (Verhaegen); also SLICOT's and Octave's `n4sid`.
  cva,    ///< CVA: W1 = (Y_f Π⊥_{U_f} Y_fᵀ)^{-1/2}, W2 = Π⊥_{U_f} (Larimore); singular values <= 1.
  slicot_n4sid = moesp,  ///< The weighting of SLICOT IB01AD and Octave's `n4sid` (= `moesp`).
};

/// How `identify_subspace` estimates B, D (and x0) once A and C are known.
enum class InputEstimator {
  /// B, D from the triangular factor, as SLICOT's IB01BD with METH = 'N' (what Octave's `n4sid` calls):
  /// the state-sequence residuals of `estimate_noise` are linear in B, D
  /// (`detail::input_matrices_from_factor`),
  /// a small least squares whose cost does not depend on N; then x0 by least squares over the record's
  /// prefix where C A^k has not decayed (`InitialStateAccumulator`). Fits as SLICOT's; not least-squares
  /// optimal for the simulation error (on real records 0–4 points below `regression`, docs/subspace.md).
  factor,
  /// B, D, x0 by least squares on the simulation error over the whole record (`estimate_bd_x0`): the best
  /// simulation fit for the given A, C, at a cost of O(N p q²) (q = n + n m + p m unknowns).
  regression,
};

/// Options of `identify_subspace`.
struct SubspaceOptions {
  SubspaceMethod method = SubspaceMethod::moesp;  ///< weighting
  Eigen::Index block_rows = 10;                   ///< s: past and future horizon (block rows each)
  Eigen::Index order = 0;                         ///< n; 0 chooses it from the singular values
  bool estimate_d = true;                         ///< false forces D = 0
  bool estimate_x0 = true;                        ///< estimate the initial state with B and D
  InputEstimator input_estimator = InputEstimator::regression;  ///< how B, D, x0 are estimated
  bool estimate_noise = true;                                   ///< Kalman gain K and noise covariances
  bool enforce_stability = false;                               ///< if A is not Schur, re-estimate it stably
  Factorization factorization = Factorization::automatic;       ///< how the triangular factor is formed
  double cholesky_tolerance = 1e-8;  ///< min normalised pivot before the QR fallback
  double rank_tolerance = 1e-10;     ///< relative threshold of pseudo-inverses
  double sample_time =
      1.0;  ///< Ts > 0 of the record [s]; the identified model carries it (`model.sample_time`)
};

/// Result of `identify_subspace`.
struct SubspaceResult {
  lti::StateSpaceModel model;       ///< identified model (K, Q, S, Rv, R when estimated)
  Eigen::VectorXd singular_values;  ///< singular values of W1 O W2 (p s of them), descending
  Eigen::Index order = 0;           ///< n used
  bool order_automatic = false;     ///< true when n was chosen from the singular values
  bool order_clear_cut = true;      ///< automatic order only: false warns that the choice is not clear-cut
  double noise_floor = 0.0;         ///< automatic order only: the noise-floor estimate of the singular values
  std::string order_reason;         ///< why n was chosen (given, or the rule's figures)
  bool used_qr = false;             ///< the QR fallback formed the triangular factor
  bool stability_enforced = false;  ///< A was re-estimated to be Schur stable
  double spectral_radius = 0.0;     ///< of the returned A
  double cholesky_min_pivot = 0.0;  ///< see `HankelFactor::min_pivot`
  Status status = Status::success;  ///< success; rank_deficient if the B/D/x0 regressor is rank deficient
  Eigen::Index regression_rank = 0;      ///< rank kept in the B/D/x0 regression (see `InputMatrices::rank`)
  Eigen::Index regression_unknowns = 0;  ///< unknowns of that regression (rank < unknowns: rank deficient)
  Eigen::VectorXd regression_singular_values;  ///< of its column-scaled regressor, descending
  Status noise_status = Status::success;  ///< outcome of K: singular (noise-free data), no_convergence, ...
  double riccati_residual = 0.0;          ///< relative residual of the Riccati equation behind K
};

namespace detail {

/// The automatic order of `identify_subspace` (options.order = 0) from the singular values σ_1 >= ... >= σ_k
/// of the weighted matrix (k = p s).
///
/// The rule: (1) the noise floor f is the median of the trailing half σ_{k/2+1..k} (with s chosen so that
/// p s >= 2 n, as `block_rows` should be, these reflect noise and finite-sample error only); (2) the
/// candidates are the leading n = 1..min(n_max, k/2) with σ_n > 10 f and σ_n > rank_tolerance σ_1 (the search
/// stops at the first value that fails, so gaps inside the noise tail are never considered); (3) n is the
/// candidate with the largest gap log(σ_n / σ_{n+1}). The choice is *clear-cut* when that gap is at least
/// twice the next largest candidate gap, or when σ_{n+1} is below rank_tolerance σ_1 (exact data); otherwise
/// the result warns (`order_clear_cut = false`) and the user should look at the singular values.
/// Searching every value (the rule this replaces) picked gaps in the noise tail on real multi-output
/// records (n = 22–52).
struct OrderChoice {
  Eigen::Index order = 1;
  bool clear_cut = true;
  double noise_floor = 0.0;
  std::string reason;
};

template <class CompiledOnUse = void>
OrderChoice choose_subspace_order(const Eigen::VectorXd& sv, Eigen::Index n_max, double rtol) {
  constexpr double floor_factor = 10.0;
  OrderChoice out;
  const Eigen::Index k = sv.size();
  if (k < 2 || !(sv(0) > 0.0)) {
    out.clear_cut = false;
    out.reason = "all singular values are zero; n = 1 (subspace_step refuses this case)";
    return out;
  }
  const Eigen::Index tail = k / 2;  // trailing half: indices k - tail .. k - 1 (0-based)
  std::vector<double> t(sv.data() + (k - tail), sv.data() + k);
  std::nth_element(t.begin(), t.begin() + Eigen::Index(t.size() / 2), t.end());
  out.noise_floor = t[t.size() / 2];
  const double floor =
      std::max({floor_factor * out.noise_floor, rtol * sv(0), std::numeric_limits<double>::min()});
  const Eigen::Index last = std::min<Eigen::Index>(n_max, std::max<Eigen::Index>(1, k - tail));
  double best = -1.0, second = -1.0;
  Eigen::Index candidates = 0;
  bool exact = false;
  for (Eigen::Index n = 1; n <= last && n < k; ++n) {
    if (!(sv(n - 1) > floor)) break;
    ++candidates;
    const bool below = !(sv(n) > rtol * sv(0));
    const double g = below ? std::numeric_limits<double>::infinity() : std::log(sv(n - 1) / sv(n));
    if (g > best) {
      second = best;
      best = g;
      out.order = n;
      exact = below;
    } else if (g > second) {
      second = g;
    }
    if (below) break;
  }
  auto fmt = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return std::string(b);
  };
  if (candidates == 0) {
    out.clear_cut = false;
    out.reason = "no singular value above 10x the noise floor " + fmt(out.noise_floor / sv(0)) +
                 " (relative to sigma_1); n = 1";
    return out;
  }
  const Eigen::Index n = out.order;
  if (exact) {
    out.reason = "sigma_" + std::to_string(n + 1) + " is below rank_tolerance sigma_1 (exact data)";
    return out;
  }
  out.clear_cut = candidates == 1 || best >= 2.0 * second;
  out.reason = "largest gap sigma_" + std::to_string(n) + "/sigma_" + std::to_string(n + 1) + " = " +
               fmt(std::exp(best)) + " among the " + std::to_string(candidates) +
               " leading values above 10x the noise floor " + fmt(out.noise_floor / sv(0)) +
               " (relative to sigma_1)" +
               (candidates > 1 ? "; next largest gap " + fmt(std::exp(second)) : std::string()) +
               (out.clear_cut ? "" : "; not clear-cut (the largest gap is less than twice the next, in log)");
  return out;
}

/// Spectral radius of a square matrix (0 for an empty one), by ctrlkit's eigenvalue-only Hessenberg QR
/// (`lti::detail::eigenvalues`; Eigen's EigenSolver costs about 10 s of compile time at -O2).
template <class CompiledOnUse = void>
double spectral_radius(const Eigen::MatrixXd& a) {
  return lti::detail::spectral_radius(a);
}

}  // namespace detail

/// The subspace step alone: extended observability matrix Γ_s (p s x n), singular values and
/// A, C from the shift structure `Γ_s(1:p(s-1)) A = Γ_s(p+1:ps)`, `C = Γ_s(1:p)`.
struct SubspaceStep {
  Eigen::MatrixXd gamma;            ///< Γ_s, p s x n
  Eigen::VectorXd singular_values;  ///< of W1 O W2
  Eigen::MatrixXd A;                ///< n x n
  Eigen::MatrixXd C;                ///< p x n
  Eigen::Index order = 0;           ///< n
  bool order_automatic = false;     ///< n chosen by `detail::choose_subspace_order`
  bool order_clear_cut = true;      ///< see `SubspaceResult::order_clear_cut`
  double noise_floor = 0.0;         ///< see `SubspaceResult::noise_floor`
  std::string order_reason;         ///< see `SubspaceResult::order_reason`
  bool stability_enforced = false;  ///< A from `Γ_s A = [Γ_s(p+1:ps); 0]` (Maciejowski), which is stable
};

/// Weighted low-rank step on a triangular factor (see `SubspaceMethod`); with L = [L11 0 0; L21 L22 0;
/// L31 L32 L33] in blocks (U_f, W_p = [U_p; Y_p], Y_f), the oblique projection is
/// `O = L32 L22^+ [L21 L22] Qᵀ`: N4SID decomposes `L32 L22^+ [L21 L22]`, MOESP `L32 L22^+ L22`,
/// CVA `(L32 L32ᵀ + L33 L33ᵀ)^{-1/2} L32 L22^+ L22` (Γ is then un-weighted by the inverse root).
/// \param f the factor, \param options method, order, stability and rank tolerance.
/// \throws ctrlkit::invalid_argument if the order is not admissible (1 <= n <= p (s - 1)), or if it is
/// automatic (0) and every singular value is zero (no dynamics: n would be 0, e.g. a zero output record).
template <class CompiledOnUse = void>
[[nodiscard]] SubspaceStep subspace_step(const HankelFactor& f, const SubspaceOptions& options) {
  constexpr const char* fn = "ctrlkit::identification::subspace::subspace_step";
  const Eigen::Index m = f.inputs, p = f.outputs, s = f.block_rows;
  const Eigen::Index ku = m * s, kw = (m + p) * s, ky = p * s;
  const double rtol = options.rank_tolerance;
  CTRLKIT_REQUIRE(s >= 2, fn, "block_rows: expected >= 2, got ", s);
  const Eigen::Index n_max = p * (s - 1);
  CTRLKIT_REQUIRE(options.order >= 0 && options.order <= n_max, fn,
                  "order: expected 0 (automatic) or 1..p(s-1) = ", n_max, ", got ", options.order);
  // θ = L[Y_f, 0:k] L[0:k, 0:k]^+ (k = ku + kw): a right division by the leading triangular block, whose
  // W_p columns are θ_w = L32 L22^+ (the block L22 of a lower-triangular factor).
  Eigen::MatrixXd g;
  Eigen::MatrixXd unweight;  // W1^{-1}, empty = identity
  namespace cd = ::ctrlkit::detail;
  // A Cholesky factor that passed its pivot test is nonsingular, so θ_w = L32 L22^{-1}: MOESP's and CVA's
  // `θ_w L22` is L32 itself (no division, no product: 0.25 ms of 1.5 on 6 outputs, s = 15) and N4SID's
  // `θ_w [L21 L22]` is `[L32 L22^{-1} L21, L32]` (one division by L22 alone). The QR fallback may be
  // singular: there the pseudo-inverse of the whole leading block is used.
  const bool nonsingular = !f.used_qr;
  const auto theta_w = [&] {
    if (nonsingular)
      return cd::right_divide_lower(f.L.block(ku + kw, ku, ky, kw), f.L.block(ku, ku, kw, kw), true, rtol);
    const Eigen::MatrixXd theta = cd::right_divide_lower(f.L.bottomLeftCorner(ky, ku + kw),
                                                         f.L.topLeftCorner(ku + kw, ku + kw), false, rtol);
    return Eigen::MatrixXd(theta.rightCols(kw));
  };
  if (options.method == SubspaceMethod::n4sid) {
    if (nonsingular) {
      g.resize(ky, ku + kw);
      g.leftCols(ku) = cd::multiply(theta_w(), f.L.block(ku, 0, kw, ku));
      g.rightCols(kw) = f.L.block(ku + kw, ku, ky, kw);
    } else {
      g = cd::multiply(theta_w(), f.L.block(ku, 0, kw, ku + kw));
    }
  } else {
    g = nonsingular ? Eigen::MatrixXd(f.L.block(ku + kw, ku, ky, kw))
                    : cd::multiply(theta_w(), f.L.block(ku, ku, kw, kw));
    if (options.method == SubspaceMethod::cva) {
      // W1 = (Y⊥ Y⊥ᵀ)^{-1/2} from the left SVD of Y⊥ = U Σ Vᵀ itself: U Σ^{-1} Uᵀ on the directions whose
      // eigenvalue σ² of the Gram matrix exceeds rtol σ₁².
      const cd::LeftSvd yd = cd::left_svd(Eigen::MatrixXd(f.L.bottomRightCorner(ky, kw + ky)));
      const Eigen::Index rank = cd::numerical_rank(yd.values.cwiseAbs2(), rtol);
      const Eigen::VectorXd r = yd.values.head(rank);
      const Eigen::MatrixXd v = yd.U.leftCols(rank);
      g = cd::multiply(cd::multiply_transposed(cd::scale_columns(v, r.cwiseInverse()), v), g);
      unweight = cd::multiply_transposed(cd::scale_columns(v, r), v);
    }
  }
  // Only the values and the leading n left vectors are needed: the values from the Gram matrix's
  // tridiagonal form (`detail::gram_spectrum`), then, once n is chosen, its leading vectors by inverse
  // iteration refined on G itself to a Jacobi SVD's accuracy (`detail::leading_left_svd`).
  const cd::GramSpectrum spectrum = cd::gram_spectrum(g);
  SubspaceStep st;
  st.singular_values = spectrum.values;
  st.order_automatic = options.order == 0;
  if (st.order_automatic) {
    // All values zero (e.g. a zero output record): SLICOT reports n = 0, a model without states, which
    // `StateSpaceModel` and the B/D/x0 step do not represent; an error says so instead of an arbitrary n.
    CTRLKIT_REQUIRE(
        st.singular_values.size() > 0 && st.singular_values(0) > 0.0, fn,
        "y: expected outputs that depend on the past (an automatic order needs a nonzero singular "
        "value of the weighted matrix), got all ",
        st.singular_values.size(),
        " singular values zero (e.g. a zero output record: order n = 0, no state to identify)");
    // CVA's values are canonical correlations (<= 1): the rule works on their signal-to-noise ratios
    // σ / sqrt(1 - σ²), which spread the values near 1 and, like the other weightings' values, fall to a
    // noise floor.
    Eigen::VectorXd v = st.singular_values;
    if (options.method == SubspaceMethod::cva)
      for (Eigen::Index i = 0; i < v.size(); ++i) {
        const double c = std::min(v(i), 1.0 - 1e-12);
        v(i) = c / std::sqrt(1.0 - c * c);
      }
    const detail::OrderChoice choice = detail::choose_subspace_order(v, n_max, rtol);
    st.order = choice.order;
    st.order_clear_cut = choice.clear_cut;
    st.noise_floor = choice.noise_floor;
    st.order_reason = options.method == SubspaceMethod::cva
                          ? "CVA, on sigma/sqrt(1 - sigma^2): " + choice.reason
                          : choice.reason;
  } else {
    st.order = options.order;
    st.order_reason = "given (SubspaceOptions::order)";
  }
  const Eigen::Index n = st.order;
  const cd::Svd svd = cd::leading_left_svd(g, spectrum, n);
  st.singular_values = svd.values;
  st.gamma = cd::scale_columns(svd.U, st.singular_values.head(n).cwiseSqrt());
  if (unweight.size() > 0) st.gamma = cd::multiply(unweight, st.gamma);
  st.C = st.gamma.topRows(p);
  st.A = ::ctrlkit::detail::lstsq(st.gamma.topRows(p * (s - 1)), st.gamma.bottomRows(p * (s - 1)), rtol);
  if (options.enforce_stability) {
    if (detail::spectral_radius(st.A) >= 1.0) {
      Eigen::MatrixXd shifted = Eigen::MatrixXd::Zero(p * s, n);
      shifted.topRows(p * (s - 1)) = st.gamma.bottomRows(p * (s - 1));
      st.A = ::ctrlkit::detail::lstsq(st.gamma, shifted, rtol);
      st.stability_enforced = true;
    }
  }
  return st;
}

/// Initial state x0 minimising `Σ_k ||y_k - C A^k x0 - ŷ_k||²`, where ŷ is the model's response from x0 = 0
/// (least squares by an incremental QR, see `detail::StreamedLeastSquares`; singular values of the
/// column-scaled regressor below `rank_tolerance` times the largest are treated as zero).
/// \param model A, B, C, D; \param u N x m, \param y N x p (samples as rows).
/// \throws ctrlkit::invalid_argument on inconsistent sizes or non-finite data.
template <class CompiledOnUse = void>
[[nodiscard]] Eigen::VectorXd estimate_initial_state(const lti::StateSpaceModel& model,
                                                     Eigen::Ref<const Eigen::MatrixXd> u,
                                                     Eigen::Ref<const Eigen::MatrixXd> y,
                                                     double rank_tolerance = 1e-10) {
  constexpr const char* fn = "ctrlkit::identification::subspace::estimate_initial_state";
  lti::detail::check_model(model, fn);
  CTRLKIT_REQUIRE(u.cols() == model.inputs(), fn, "u: expected ", model.inputs(), " columns, got ", u.cols());
  CTRLKIT_REQUIRE_SIZE(y, u.rows(), model.outputs(), fn, "y");
  CTRLKIT_REQUIRE_FINITE(u, fn, "u");
  CTRLKIT_REQUIRE_FINITE(y, fn, "y");
  const Eigen::MatrixXd e = y - lti::simulate(model, u);
  const Eigen::Index n = model.states(), p = model.outputs();
  // Rows [C A^k, e_k] reduced by an incremental QR (no normal equations), C A^k set to zero once decayed.
  detail::StreamedLeastSquares ls(n);
  constexpr Eigen::Index chunk = 512;
  Eigen::MatrixXd rows(chunk * p, n + 1), cak = model.C;
  const double cut = detail::decayed_output_map * model.C.cwiseAbs().maxCoeff();
  Eigen::Index fill = 0, k = 0;
  for (; k < u.rows(); ++k) {
    if (!(cak.cwiseAbs().maxCoeff() > cut)) break;  // the remaining rows are zero
    rows.middleRows(fill * p, p) << cak, e.row(k).transpose();
    cak = ::ctrlkit::detail::multiply(cak, model.A);
    if (++fill == chunk) {
      ls.add(rows);
      fill = 0;
    }
  }
  ls.add(rows.topRows(fill * p));
  Eigen::Index rank = 0;
  Eigen::VectorXd sv;
  return ls.solve(rank_tolerance, rank, sv);
}

namespace detail {

template <class CompiledOnUse = void>
void check_io(Eigen::Ref<const Eigen::MatrixXd> u, Eigen::Ref<const Eigen::MatrixXd> y,
              const SubspaceOptions& o, const char* fn) {
  CTRLKIT_REQUIRE(u.cols() >= 1, fn, "u: expected at least one input column, got ", u.cols());
  CTRLKIT_REQUIRE(y.cols() >= 1, fn, "y: expected at least one output column, got ", y.cols());
  CTRLKIT_REQUIRE(u.rows() == y.rows(), fn, "u and y: expected the same number of samples (rows), got ",
                  u.rows(), " and ", y.rows());
  CTRLKIT_REQUIRE(o.block_rows >= 2, fn, "block_rows: expected >= 2, got ", o.block_rows);
  // s <= N first: then 2 s (m + p) + 2 s <= 2 N (m + p + 1), far from overflow for any record in memory.
  CTRLKIT_REQUIRE(o.block_rows <= u.rows(), fn, "too few samples for block_rows = ", o.block_rows,
                  ": expected at least 2s(m+p) + 2s - 1, got ", u.rows());
  const Eigen::Index d = u.cols() + y.cols(), s = o.block_rows;
  const Eigen::Index need = 2 * s * d + 2 * s - 1;  // j >= 2 s d columns
  CTRLKIT_REQUIRE(u.rows() >= need, fn, "too few samples for block_rows = ", s, ": expected at least ", need,
                  " (2s(m+p) + 2s - 1), got ", u.rows());
  CTRLKIT_REQUIRE_FINITE(u, fn, "u");
  CTRLKIT_REQUIRE_FINITE(y, fn, "y");
  CTRLKIT_REQUIRE(o.rank_tolerance > 0.0 && o.rank_tolerance < 1.0, fn,
                  "rank_tolerance: expected in (0, 1), got ", o.rank_tolerance);
  CTRLKIT_REQUIRE(o.sample_time > 0.0 && std::isfinite(o.sample_time), fn,
                  "sample_time: expected a finite value > 0 (a discrete-time record), got ", o.sample_time);
}

/// Throws unless the input rows [U_f; U_p] of the factor have full rank 2 s m, i.e. the singular values
/// of their k x k triangular block T satisfy σ_min > rtol σ_max. Since σ_max <= ||T||_F and
/// σ_min >= 1 / ||T⁻¹||_F, the condition holds whenever ||T||_F ||T⁻¹||_F < 1 / rtol (a triangular inverse,
/// O(k³/3)); only when that bound is inconclusive are the singular values computed.
template <class CompiledOnUse = void>
void check_excitation(const HankelFactor& f, double rtol, const char* fn) {
  const Eigen::Index k = 2 * f.block_rows * f.inputs;
  const Eigen::MatrixXd lu = f.L.topLeftCorner(k, k);
  if (lu.diagonal().cwiseAbs().minCoeff() > 0.0) {
    Eigen::MatrixXd inv = Eigen::MatrixXd::Identity(k, k);
    lu.triangularView<Eigen::Lower>().solveInPlace<Eigen::OnTheRight>(
        inv);  // X T = I (as right_divide_lower)
    const double bound = lu.norm() * inv.norm();
    if (std::isfinite(bound) && bound * rtol < 1.0) return;
  }
  const Eigen::VectorXd sv = ::ctrlkit::detail::svd(lu).values;
  CTRLKIT_REQUIRE(sv(0) > 0.0 && sv(k - 1) > rtol * sv(0), fn,
                  "u: not persistently exciting of order 2s = ", 2 * f.block_rows,
                  " (input Hankel rank deficient, ", "smallest/largest singular value ",
                  sv(0) > 0.0 ? sv(k - 1) / sv(0) : 0.0, ")");
}

/// The noise covariances behind K, as the "robust" algorithm of Van Overschee and De Moor (1996, §4.3.2)
/// and SLICOT's IB01PD compute them: with the orthogonal projections `Z_s = Y_f / [U_f; W_p]` and
/// `Z_{s+1} = Y_{s+1..2s-1} / [U_{s+1..2s-1}; W_{0..s}]` (in the row order of L, the regressors are the
/// leading rows, so each projection is a block of L), the state sequences are `X̂_s = Γ_s^+ Z_s` and
/// `X̂_{s+1} = Γ_{s-1}^+ Z_{s+1}`, and the residuals are those of
/// `[X̂_{s+1}; Y_s] = [A; C] X̂_s + K_u U_f + [w; v]` with the returned A, C and an unstructured K_u
/// (m s columns). K_u absorbs every input-driven term, so w and v are the stochastic part alone: the
/// residuals of the simulation-error B, D instead carry their input-driven misfit, which is not noise
/// (on the CD-player arm that made the predictor fit -24 / -42 % against 68 / 78 % for simulation).
/// In the Q basis U_f is the leading m s rows of L, so the residual is the part of `[X̂_{s+1}; Y_s] - [A; C]
/// X̂_s` outside its leading m s columns; `Q = w wᵀ`, `S = w vᵀ`, `Rv = v vᵀ` (H was scaled by 1/sqrt(j)).
template <class CompiledOnUse = void>
void estimate_noise(const HankelFactor& f, const SubspaceStep& st, SubspaceResult& res, double rtol) {
  const Eigen::Index m = f.inputs, p = f.outputs, s = f.block_rows, n = st.order;
  const Eigen::Index ku = m * s, kw = (m + p) * s, ky = p * s, cols = kw + p;  // columns ku .. ku+kw+p
  lti::StateSpaceModel& mod = res.model;
  namespace cd = ::ctrlkit::detail;
  // Z_s and Z_{s+1} restricted to columns ku .. ku + kw + p (beyond them both are zero).
  Eigen::MatrixXd zs = Eigen::MatrixXd::Zero(ky, cols), zs1 = Eigen::MatrixXd::Zero(ky - p, cols);
  zs.leftCols(kw) = f.L.block(ku + kw, ku, ky, kw);
  zs1 = f.L.block(ku + kw + p, ku, ky - p, kw + p);
  const Eigen::MatrixXd xs = cd::lstsq(st.gamma, zs, rtol);
  const Eigen::MatrixXd xs1 = cd::lstsq(st.gamma.topRows(ky - p), zs1, rtol);
  const Eigen::MatrixXd ys = f.L.block(ku + kw, ku, p, cols);
  const Eigen::MatrixXd w = xs1 - cd::multiply(mod.A, xs);
  const Eigen::MatrixXd v = ys - cd::multiply(mod.C, xs);
  mod.Q = cd::multiply_transposed(w, w);
  mod.S = cd::multiply_transposed(w, v);
  mod.Rv = cd::multiply_transposed(v, v);
  const double scale = std::max(f.L.block(ku + kw, 0, p, ku + kw + p).rowwise().squaredNorm().maxCoeff(),
                                std::numeric_limits<double>::min());
  Eigen::MatrixXd rl;
  const bool positive = cd::cholesky(mod.Rv, rl);
  if (!positive || mod.Rv.diagonal().minCoeff() <= 1e-12 * scale) {
    mod.K = Eigen::MatrixXd::Zero(n, p);
    mod.R = mod.Rv;
    res.noise_status = Status::singular;
    return;
  }
  const ::ctrlkit::detail::FilterRiccati ric =
      ::ctrlkit::detail::solve_filter_riccati(mod.A, mod.C, mod.Q, mod.S, mod.Rv);
  res.riccati_residual = ric.residual;
  if (!ric.converged || !ric.K.allFinite()) {
    mod.K = Eigen::MatrixXd::Zero(n, p);
    mod.R = mod.Rv;
    res.noise_status = Status::no_convergence;
    return;
  }
  mod.K = ric.K;
  mod.R = ric.Re;
  res.noise_status = Status::success;
}

/// B and D from the triangular factor (`InputEstimator::factor`), as SLICOT's IB01PX for N4SID (what
/// Octave's `n4sid` runs; Van Overschee and De Moor 1996, §4.3.2). With the state sequences of
/// `estimate_noise`, `X̂_s = Γ_s⁺ Z_s`, `X̂_{s+1} = Γ_{s-1}⁺ Z_{s+1}`, the model gives
/// `[X̂_{s+1} - A X̂_s; Y_s - C X̂_s] = 𝒦(B, D) U_f + [w; v]` with
/// `𝒦 = [[B, Γ_{s-1}⁺ H_{s-1}] - A Γ_s⁺ H_s; [D, 0] - C Γ_s⁺ H_s]`, linear in B and D (H_s: the block
/// lower-triangular Toeplitz matrix of D, C B, C A B, ...). In the Q basis U_f = L11 Q1ᵀ and w, v are
/// orthogonal to it, so the residual's first m s columns equal 𝒦(B, D) L11: (n + p) m s equations in the
/// m (n + p) unknowns, solved by `StreamedLeastSquares` (column scaling, rank decision reported). Cost
/// O((n + p)² m² s² + s p n²), independent of N. Exact on noise-free data. x0 is zero here
/// (`add_initial_state`).
template <class CompiledOnUse = void>
InputMatrices input_matrices_from_factor(const HankelFactor& f, const SubspaceStep& st, bool estimate_d,
                                         double rtol) {
  const Eigen::Index m = f.inputs, p = f.outputs, s = f.block_rows, n = st.order;
  const Eigen::Index ku = m * s, kw = (m + p) * s, ky = p * s, nd = estimate_d ? p : 0;
  namespace cd = ::ctrlkit::detail;
  const Eigen::MatrixXd g = cd::pseudo_inverse(st.gamma, rtol);                   // Γ_s⁺, n x ps
  const Eigen::MatrixXd g1 = cd::pseudo_inverse(st.gamma.topRows(ky - p), rtol);  // Γ_{s-1}⁺
  // The residual's U_f columns.
  const Eigen::MatrixXd xs = cd::multiply(g, f.L.block(ku + kw, 0, ky, ku));
  Eigen::MatrixXd res(n + p, ku);
  res.topRows(n) = cd::multiply(g1, f.L.block(ku + kw + p, 0, ky - p, ku)) - cd::multiply(st.A, xs);
  res.bottomRows(p) = f.L.block(ku + kw, 0, p, ku) - cd::multiply(st.C, xs);
  // T_c: block column c of 𝒦 as a function of one input column's (b, d): 𝒦(:, c m + j) = T_c [b_j; d_j],
  // stored as column c of tt (vec T_c, h nt values) for the product below.
  const Eigen::Index nt = n + nd, h = n + p;
  Eigen::MatrixXd tt(h * nt, s);
  // Γ_s⁺ H_s(:, c) = G_c D + N_c B with N_c = Σ_{b>c} G_b C A^{b-c-1} (G_b: block column b of Γ_s⁺); the
  // same for Γ_{s-1}⁺ H_{s-1} at block c - 1, M_c = Σ_{c<=b<=s-2} G1_b C A^{b-c}. Both by the backward
  // recurrences N_{c-1} = G_c C + N_c A, M_{c-1} = G1_{c-1} C + M_c A (n x n products, where the sums
  // over blocks were n x (s-1-c) p x n products with O_{s-1}).
  Eigen::MatrixXd nb = Eigen::MatrixXd::Zero(n, n), nb1 = Eigen::MatrixXd::Zero(n, n);  // N_{s-1}, M_{s-1}
  for (Eigen::Index c = s - 1; c >= 0; --c) {
    Eigen::Map<Eigen::MatrixXd> tc(tt.col(c).data(), h, nt);
    if (c == 0) nb1.setIdentity();  // the B of [B, Γ_{s-1}⁺ H_{s-1}]
    tc.topLeftCorner(n, n) = nb1 - cd::multiply(st.A, nb);
    tc.bottomLeftCorner(p, n) = -cd::multiply(st.C, nb);
    if (nd > 0) {
      const Eigen::MatrixXd gc = g.middleCols(c * p, p);
      Eigen::MatrixXd top = -cd::multiply(st.A, gc), bottom = -cd::multiply(st.C, gc);
      if (c > 0) top += g1.middleCols((c - 1) * p, p);
      if (c == 0) bottom.diagonal().array() += 1.0;
      tc.topRightCorner(n, p) = top;
      tc.bottomRightCorner(p, p) = bottom;
    }
    if (c > 0) nb = cd::multiply(g.middleCols(c * p, p), st.C) + cd::multiply(nb, st.A);
    if (c > 1) nb1 = cd::multiply(g1.middleCols((c - 1) * p, p), st.C) + cd::multiply(nb1, st.A);
  }
  // The equations 𝒦(B, D) L11 = residual in the data's own coordinates (vec, column-major over h x m s):
  // dividing by L11 first would weight weakly excited input directions as much as strong ones and
  // amplify their noise by L11's condition number (it did: -500 % fits on the CD-player arm).
  // Input j's columns of the system, Σ_c L11(c m + j, col) T_c for every col, are one product
  // tt L11(j::m, :) (where coefficient loops over the 12 x 12 blocks were a tenth of the stage).
  Eigen::MatrixXd sys(h * ku, m * nt + 1);
  Eigen::MatrixXd lj(s, ku);
  for (Eigen::Index j = 0; j < m; ++j) {
    for (Eigen::Index c = 0; c < s; ++c) lj.row(c) = f.L.block(c * m + j, 0, 1, ku);
    const Eigen::MatrixXd pj = cd::multiply(tt, lj);  // column col: vec of the h x nt block
    for (Eigen::Index col = 0; col < ku; ++col)
      sys.block(col * h, j * nt, h, nt) = Eigen::Map<const Eigen::MatrixXd>(pj.col(col).data(), h, nt);
  }
  for (Eigen::Index col = 0; col < ku; ++col) sys.block(col * h, m * nt, h, 1) = res.col(col);
  StreamedLeastSquares ls(m * nt);
  ls.add(sys);
  InputMatrices out;
  Eigen::VectorXd v = ls.solve(rtol, out.rank, out.singular_values);
  Eigen::MatrixXd theta = Eigen::Map<const Eigen::MatrixXd>(v.data(), nt, m);
  out.unknowns = m * nt;
  out.status = out.rank < out.unknowns ? Status::rank_deficient : Status::success;
  if (!theta.allFinite()) {
    theta.setZero();
    out.rank = 0;
    out.status = Status::not_hurwitz;
  }
  out.B = theta.topRows(n);
  out.D = nd > 0 ? Eigen::MatrixXd(theta.bottomRows(p)) : Eigen::MatrixXd::Zero(p, m);
  out.x0 = Eigen::VectorXd::Zero(n);
  return out;
}

/// Adds x0 to the factor's B, D (`InputEstimator::factor`): `feed(acc)` pushes the record into an
/// `InitialStateAccumulator`; the unknowns, rank and singular values of the x0 regression are appended
/// to those of the B/D system.
template <class Feed>
void add_initial_state(InputMatrices& bd, const Eigen::MatrixXd& a, const Eigen::MatrixXd& c, double rtol,
                       Feed&& feed) {
  InitialStateAccumulator acc(a, bd.B, c, bd.D);
  feed(acc);
  Eigen::Index rank = 0;
  Eigen::VectorXd sv;
  bd.x0 = acc.solve(rtol, rank, sv);
  const Eigen::Index n = a.rows();
  bd.unknowns += n;
  bd.rank += rank;
  Eigen::VectorXd all(bd.singular_values.size() + sv.size());
  all << bd.singular_values, sv;
  bd.singular_values = all;
  if (rank < n && bd.status == Status::success) bd.status = Status::rank_deficient;
}

/// Steps (4) and (5) of `identify_subspace`; `bd_of(step)` estimates B, D, x0 given A and C.
template <class EstimateInputMatrices>
SubspaceResult finish(const HankelFactor& f, const SubspaceOptions& o, EstimateInputMatrices&& bd_of) {
  const SubspaceStep st = subspace_step(f, o);
  SubspaceResult res;
  res.singular_values = st.singular_values;
  res.order = st.order;
  res.order_automatic = st.order_automatic;
  res.order_clear_cut = st.order_clear_cut;
  res.noise_floor = st.noise_floor;
  res.order_reason = st.order_reason;
  res.used_qr = f.used_qr;
  res.cholesky_min_pivot = f.min_pivot;
  res.stability_enforced = st.stability_enforced;
  res.model.sample_time = o.sample_time;
  res.model.A = st.A;
  res.model.C = st.C;
  const InputMatrices bd = bd_of(st);
  res.model.B = bd.B;
  res.model.D = bd.D;
  res.model.x0 = bd.x0;
  res.status = bd.status;
  res.regression_rank = bd.rank;
  res.regression_unknowns = bd.unknowns;
  res.regression_singular_values = bd.singular_values;
  res.spectral_radius = detail::spectral_radius(st.A);
  if (o.estimate_noise) estimate_noise(f, st, res, o.rank_tolerance);
  return res;
}

}  // namespace detail

/// Identifies `x_{k+1} = A x_k + B u_k + K e_k`, `y_k = C x_k + D u_k + e_k` from one I/O record.
///
/// Steps: (1) triangular factor L of the block Hankel matrix (2s block rows, order [U_f; U_p; Y_p; Y_f]);
/// (2) weighted SVD (`SubspaceMethod`) giving Γ_s and the order; (3) A, C from the shift structure;
/// (4) B, D, x0 by least squares on the simulation error; (5) K and covariances from the
/// state-sequence residuals and the filter Riccati equation.
/// \param u N x m inputs, \param y N x p outputs (**samples as rows**), \param options see `SubspaceOptions`.
/// \return model, singular values and diagnostics.
/// \throws ctrlkit::invalid_argument on inconsistent sizes, NaN/Inf, N < 2s(m+p) + 2s - 1, an order outside
/// 0..p(s-1), an input that is not persistently exciting of order 2s, or an automatic order on outputs
/// without dynamics (every singular value zero, e.g. a zero output record; see `subspace_step`).
template <class CompiledOnUse = void>
[[nodiscard]] SubspaceResult identify_subspace(Eigen::Ref<const Eigen::MatrixXd> u,
                                               Eigen::Ref<const Eigen::MatrixXd> y,
                                               const SubspaceOptions& options = {}) {
  constexpr const char* fn = "ctrlkit::identification::subspace::identify_subspace";
  detail::check_io(u, y, options, fn);
  CTRLKIT_REQUIRE(options.order >= 0 && options.order <= y.cols() * (options.block_rows - 1), fn,
                  "order: expected 0 (automatic) or 1..p(s-1) = ", y.cols() * (options.block_rows - 1),
                  ", got ", options.order);
  const HankelFactor f =
      hankel_factor(u, y, options.block_rows, options.factorization, options.cholesky_tolerance);
  detail::check_excitation(f, options.rank_tolerance, fn);
  return detail::finish(f, options, [&](const SubspaceStep& st) {
    if (options.input_estimator == InputEstimator::regression)
      return estimate_bd_x0(st.A, st.C, u, y, options.estimate_d, options.estimate_x0,
                            options.rank_tolerance);
    InputMatrices bd = detail::input_matrices_from_factor(f, st, options.estimate_d, options.rank_tolerance);
    if (options.estimate_x0)
      detail::add_initial_state(bd, st.A, st.C, options.rank_tolerance,
                                [&](InitialStateAccumulator& acc) { acc.push(u, y); });
    return bd;
  });
}

/// Unweighted N4SID (`SubspaceMethod::n4sid`: W1 = W2 = I); `identify_subspace` with `options.method`
/// overridden. Not the weighting of SLICOT's or Octave's `n4sid`, which is `moesp`.
/// \param u N x m, \param y N x p (samples as rows), \param options block rows, order, ...
/// \throws ctrlkit::invalid_argument as `identify_subspace`.
template <class CompiledOnUse = void>
[[nodiscard]] SubspaceResult n4sid(Eigen::Ref<const Eigen::MatrixXd> u, Eigen::Ref<const Eigen::MatrixXd> y,
                                   SubspaceOptions options = {}) {
  options.method = SubspaceMethod::n4sid;
  return identify_subspace<CompiledOnUse>(u, y, options);
}

/// PO-MOESP (`SubspaceMethod::moesp`: W1 = I, W2 = Π⊥_{U_f}), which is also what SLICOT's and Octave's
/// `n4sid` compute; `identify_subspace` with `options.method` overridden.
/// \throws ctrlkit::invalid_argument as `identify_subspace`.
template <class CompiledOnUse = void>
[[nodiscard]] SubspaceResult moesp(Eigen::Ref<const Eigen::MatrixXd> u, Eigen::Ref<const Eigen::MatrixXd> y,
                                   SubspaceOptions options = {}) {
  options.method = SubspaceMethod::moesp;
  return identify_subspace<CompiledOnUse>(u, y, options);
}

/// CVA (`SubspaceMethod::cva`: W1 = (Y_f Π⊥_{U_f} Y_fᵀ)^{-1/2}, W2 = Π⊥_{U_f}); `identify_subspace` with
/// `options.method` overridden.
/// \throws ctrlkit::invalid_argument as `identify_subspace`.
template <class CompiledOnUse = void>
[[nodiscard]] SubspaceResult cva(Eigen::Ref<const Eigen::MatrixXd> u, Eigen::Ref<const Eigen::MatrixXd> y,
                                 SubspaceOptions options = {}) {
  options.method = SubspaceMethod::cva;
  return identify_subspace<CompiledOnUse>(u, y, options);
}

/// Receives one chunk `(u, y)` of a record (rows = samples, in time order); see `identify_subspace_streamed`.
using ChunkSink = std::function<void(Eigen::Ref<const Eigen::MatrixXd>, Eigen::Ref<const Eigen::MatrixXd>)>;

/// `identify_subspace` for records that need not fit in memory: the data are read twice in chunks,
/// once into a `HankelCorrelation` (the triangular factor, then A, C and the noise model) and once into
/// an `InputMatrixAccumulator` (B, D, x0). Memory is O(s² (m+p)² + chunk), independent of N; time is
/// linear in N. The result equals `identify_subspace` with `Factorization::cholesky` (when the Cholesky
/// factor is accurate; otherwise this path uses an eigenvalue square root of the correlation instead of
/// QR of the data, see `hankel_factor(const HankelCorrelation&, double)`).
/// \param inputs m, \param outputs p.
/// \param for_each_chunk callable as `for_each_chunk(sink)` with a `const ChunkSink&`; it must call
/// `sink(u_chunk, y_chunk)` for the consecutive chunks of the record (any sizes), the same record both
/// times it is called.
/// \param options as `identify_subspace`; `Factorization::qr` is not available (it needs the whole record).
/// \throws ctrlkit::invalid_argument on inconsistent sizes, NaN/Inf, too few samples, passes of different
/// lengths, `Factorization::qr`, or the conditions of `identify_subspace`.
template <class ForEachChunk>
requires std::invocable<ForEachChunk&, const ChunkSink&>
[[nodiscard]] SubspaceResult identify_subspace_streamed(Eigen::Index inputs, Eigen::Index outputs,
                                                        ForEachChunk&& for_each_chunk,
                                                        const SubspaceOptions& options = {}) {
  constexpr const char* fn = "ctrlkit::identification::subspace::identify_subspace_streamed";
  CTRLKIT_REQUIRE(inputs >= 1 && outputs >= 1, fn, "inputs, outputs: expected >= 1, got ", inputs, ", ",
                  outputs);
  CTRLKIT_REQUIRE(options.block_rows >= 2, fn, "block_rows: expected >= 2, got ", options.block_rows);
  // The record's length is not known yet, so the size is capped instead: the correlation matrix is
  // 2s(m+p) square (3.2 GB at the cap). Also keeps every size product below overflow.
  constexpr Eigen::Index max_width = 20000;
  CTRLKIT_REQUIRE(inputs <= max_width && outputs <= max_width &&
                      options.block_rows <= max_width / (2 * (inputs + outputs)),
                  fn, "block_rows, inputs, outputs: expected 2s(m+p) <= ", max_width,
                  ", got s = ", options.block_rows, ", m = ", inputs, ", p = ", outputs);
  CTRLKIT_REQUIRE(options.factorization != Factorization::qr, fn,
                  "factorization: Factorization::qr needs the whole record; use identify_subspace");
  CTRLKIT_REQUIRE(options.rank_tolerance > 0.0 && options.rank_tolerance < 1.0, fn,
                  "rank_tolerance: expected in (0, 1), got ", options.rank_tolerance);
  CTRLKIT_REQUIRE(options.order >= 0 && options.order <= outputs * (options.block_rows - 1), fn,
                  "order: expected 0 (automatic) or 1..p(s-1) = ", outputs * (options.block_rows - 1),
                  ", got ", options.order);
  CTRLKIT_REQUIRE(options.sample_time > 0.0 && std::isfinite(options.sample_time), fn,
                  "sample_time: expected a finite value > 0 (a discrete-time record), got ",
                  options.sample_time);
  HankelCorrelation corr(inputs, outputs, options.block_rows);
  for_each_chunk(ChunkSink(
      [&](Eigen::Ref<const Eigen::MatrixXd> u, Eigen::Ref<const Eigen::MatrixXd> y) { corr.push(u, y); }));
  const Eigen::Index s = options.block_rows, need = 2 * s * (inputs + outputs) + 2 * s - 1;
  CTRLKIT_REQUIRE(corr.samples() >= need, fn, "too few samples for block_rows = ", s, ": expected at least ",
                  need, " (2s(m+p) + 2s - 1), got ", corr.samples());
  const HankelFactor f = hankel_factor(corr, options.cholesky_tolerance);
  detail::check_excitation(f, options.rank_tolerance, fn);
  return detail::finish(f, options, [&](const SubspaceStep& st) {
    if (options.input_estimator == InputEstimator::factor) {
      // B, D from the factor; the second pass only for x0 (none when x0 is not estimated).
      InputMatrices bd =
          detail::input_matrices_from_factor(f, st, options.estimate_d, options.rank_tolerance);
      if (options.estimate_x0)
        detail::add_initial_state(bd, st.A, st.C, options.rank_tolerance, [&](InitialStateAccumulator& acc) {
          for_each_chunk(ChunkSink([&](Eigen::Ref<const Eigen::MatrixXd> u,
                                       Eigen::Ref<const Eigen::MatrixXd> y) { acc.push(u, y); }));
          CTRLKIT_REQUIRE(acc.samples() == corr.samples(), fn, "for_each_chunk: the second pass delivered ",
                          acc.samples(), " samples, the first ", corr.samples());
        });
      return bd;
    }
    InputMatrixAccumulator acc(st.A, st.C, inputs, options.estimate_d, options.estimate_x0);
    for_each_chunk(ChunkSink(
        [&](Eigen::Ref<const Eigen::MatrixXd> u, Eigen::Ref<const Eigen::MatrixXd> y) { acc.push(u, y); }));
    CTRLKIT_REQUIRE(acc.samples() == corr.samples(), fn, "for_each_chunk: the second pass delivered ",
                    acc.samples(), " samples, the first ", corr.samples());
    return acc.solve(options.rank_tolerance);
  });
}

}  // namespace ctrlkit::identification::subspace
