// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Data-enabled predictive control (DeePC; Coulson, Lygeros, Dörfler, ECC 2019): a receding-horizon
/// controller whose prediction model is the Hankel matrix of one input/output experiment (Willems'
/// fundamental lemma) instead of a state-space model. See docs/predictive-control.md ("DeePC") for the
/// derivation.
///
/// With H_L = [U_p; Y_p; U_f; Y_f] the depth-L (L = T_ini + N) Hankel matrix of (u_d, y_d), every
/// length-L trajectory of the (noise-free) system is H_L g for some g, and at each step
///
///   minimise_{g, σ_y}  Σ_{k<N} ‖y_k − r_k‖²_Q + ‖u_k‖²_R + λ_g ‖g‖ + λ_y ‖σ_y‖
///   subject to  U_p g = u_ini,  Y_p g = y_ini + σ_y,  u = U_f g ∈ U,  y = Y_f g ∈ Y,
///
/// where (u_ini, y_ini) are the latest T_ini measured samples. The regularisation ‖g‖ is ‖g‖₂² or
/// ‖g‖₁ (split g = g⁺ − g⁻, g± ≥ 0), the slack penalty ‖σ_y‖₁ (split) or ‖σ_y‖₂², or σ_y = 0 (hard).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <ctrlkit/control/detail/mpc_terminal_weight.hpp>
#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/on_use.hpp>
#include <ctrlkit/core/status.hpp>
#include <ctrlkit/identification/behavioral/detail/pivoted_qr.hpp>
#include <ctrlkit/identification/behavioral/persistency_of_excitation.hpp>
#include <ctrlkit/identification/behavioral/trajectory_hankel.hpp>
#include <ctrlkit/optimization/qp_solver.hpp>

namespace ctrlkit::control {

/// Norm of the regulariser λ_g ‖g‖ of `Deepc`.
enum class DeepcRegularization {
  l2_squared,  ///< λ_g ‖g‖₂² (ridge; exact reduction of g to the row space of H_L, see
               ///< docs/predictive-control.md ("DeePC")).
  l1,          ///< λ_g ‖g‖₁ through g = g⁺ − g⁻, g± ≥ 0 (the QP has 2 × columns variables).
};

/// Penalty on the slack σ_y of the initial-output constraint Y_p g = y_ini + σ_y.
enum class DeepcSlack {
  none,  ///< σ_y = 0: y_ini is matched exactly (noise-free data).
  l1,  ///< λ_y ‖σ_y‖₁ through σ_y = σ⁺ − σ⁻, σ± ≥ 0 (Coulson et al.; an exact penalty).
  l2_squared,  ///< λ_y ‖σ_y‖₂².
};

/// The default QP settings of `Deepc` (warm start on). Two differ from `QpSettings`'s, for the ADMM that
/// solves the ℓ1 formulations (their P is singular): no Ruiz equilibration (it slows ADMM 2-4x there,
/// more with the ℓ1 slack: the split variables share one unit and one weight, which the equilibration
/// unbalances) and 20 000 iterations (the reference ℓ1 problems need 1 200-9 400;
/// docs/predictive-control.md, "ℓ1 regularisation"). The ℓ2 formulations use the active-set method.
inline optimization::QpSettings deepc_qp_settings() {
  optimization::QpSettings q;
  q.scaling_iterations = 0;
  q.max_iterations = 20000;
  return q;
}

/// Settings of `Deepc`. Sizes: m inputs, p outputs.
struct DeepcSettings {
  Eigen::Index t_ini = 4;     ///< T_ini >= 1: samples that fix the initial state (>= the lag of the system).
  Eigen::Index horizon = 20;  ///< N >= 1: prediction horizon.
  Eigen::MatrixXd Q;          ///< p x p symmetric positive semidefinite weight on y_k − r_k (empty: I).
  Eigen::MatrixXd R;          ///< m x m symmetric positive semidefinite weight on u_k (empty: I).
  Eigen::VectorXd u_min;      ///< m lower input bounds per sample, −∞ allowed (empty: unbounded).
  Eigen::VectorXd u_max;      ///< m upper input bounds per sample, +∞ allowed (empty: unbounded).
  Eigen::VectorXd y_min;      ///< p lower output bounds per sample, −∞ allowed (empty: unbounded).
  Eigen::VectorXd y_max;      ///< p upper output bounds per sample, +∞ allowed (empty: unbounded).
  /// Soft output bounds: y_min − s ≤ y_k ≤ y_max + s with s ≥ 0 costing `y_soft_linear` 1ᵀs +
  /// ½ `y_soft_quadratic` ‖s‖² (an exact penalty when `y_soft_linear` exceeds the multipliers of the
  /// hard problem). false: hard output bounds (the QP may then be infeasible).
  bool soft_outputs = false;
  double y_soft_linear = 1e4;     ///< > 0, linear weight of the output-bound slack.
  double y_soft_quadratic = 1.0;  ///< >= 0, quadratic weight of the output-bound slack.
  DeepcRegularization regularization = DeepcRegularization::l2_squared;  ///< Norm of ‖g‖.
  double lambda_g = 0.0;                                                 ///< λ_g >= 0.
  DeepcSlack slack = DeepcSlack::none;                                   ///< Penalty on σ_y.
  double lambda_y = 1e3;          ///< λ_y > 0 (ignored for `DeepcSlack::none`).
  Eigen::Index state_dim = -1;    ///< n for the excitation check (-1: estimated, see `DeepcDiagnostics`).
  double rank_tolerance = 1e-10;  ///< Relative threshold of the rank decisions (PE test, row space of H_L).
  /// Settings of the QP solver: `deepc_qp_settings()`.
  optimization::QpSettings qp = deepc_qp_settings();
};

/// What `Deepc` found about its data at construction.
struct DeepcDiagnostics {
  /// success, or rank_deficient when u_d is not persistently exciting of order T_ini + N + n (the
  /// fundamental lemma then does not guarantee that H_L spans every trajectory: predictions may be wrong).
  Status status = Status::success;
  bool persistently_exciting = true;  ///< u_d is persistently exciting of order `required_order`.
  Eigen::Index required_order = 0;    ///< T_ini + N + n.
  Eigen::Index state_dim =
      0;  ///< n used: the setting, else rank H_L − L m if H_L is rank deficient, else p T_ini.
  Eigen::Index hankel_rank = 0;  ///< Numerical rank of H_L (L m + n for noise-free data, L (m + p) if noisy).
  Eigen::Index columns = 0;      ///< Columns of H_L: T − L + 1.
  Eigen::Index qp_variables = 0;    ///< Variables of the QP solved at each step.
  Eigen::Index qp_constraints = 0;  ///< Constraint rows of that QP.
};

/// Outcome of one `Deepc::step`. After a failed step (`fallback` true) no field keeps the values of an
/// earlier step: `u_plan` is the fallback plan, `y_plan`, `g` and `sigma_y` are zero (there is no
/// prediction), `cost` is +∞ and `g_norm`, `slack_norm`, `output_slack` are 0.
struct DeepcResult {
  Eigen::VectorXd u;  ///< m: the input to apply now (the first of `u_plan`, or the fallback).
  /// N m: predicted inputs u_0..u_{N−1} (= U_f g), stacked by sample; after a failure the fallback plan
  /// (the last successful plan shifted by the steps since, its last sample held, or `u` held).
  Eigen::VectorXd u_plan;
  Eigen::VectorXd y_plan;   ///< N p: predicted outputs y_0..y_{N−1} (= Y_f g); 0 after a failure.
  Eigen::VectorXd g;        ///< Combination of Hankel columns; 0 after a failure.
  Eigen::VectorXd sigma_y;  ///< T_ini p: slack of the initial outputs (0 for `DeepcSlack::none`).
  /// `solved`, or the QP's failure (primal_infeasible, no_convergence, ...): then `fallback` is true.
  optimization::QpStatus status = optimization::QpStatus::no_convergence;
  /// The QP failed and `u` is the fallback: the next input of the last successful plan (shifted by the
  /// steps since then, its last sample held), or the input bounds' point nearest to 0 if none exists.
  bool fallback = false;
  int iterations = 0;       ///< Iterations of the QP solver.
  double solve_time = 0.0;  ///< Wall time of the step [s] (q and bounds update, solve, recovery).
  double cost = 0.0;  ///< The DeePC objective at the solution (all terms, rᵀQr included); +∞ on failure.
  double g_norm = 0.0;        ///< ‖g‖₂ (l2_squared) or ‖g‖₁ (l1).
  double slack_norm = 0.0;    ///< ‖σ_y‖₁.
  double output_slack = 0.0;  ///< max s of the soft output bounds (0 if hard or none).
};

/// DeePC controller built once from one experiment. Construction forms the Hankel blocks, checks
/// persistency of excitation (a diagnostic, not an exception), builds the QP and factorises its
/// Hessian; each `step` only updates the linear term and the bounds of the QP from (u_ini, y_ini, r)
/// and solves it warm-started from the previous solution, without allocating (active-set path).
template <class CompiledOnUse = void>
class BasicDeepc {
  using Matrix = on_use_t<Eigen::MatrixXd, CompiledOnUse>;
  using Vector = on_use_t<Eigen::VectorXd, CompiledOnUse>;

 public:
  /// \param ud T x m recorded inputs, \param yd T x p recorded outputs (samples as rows).
  /// \param settings horizon, weights, bounds and regularisation (see `DeepcSettings`).
  /// \throws ctrlkit::invalid_argument on inconsistent sizes, NaN/Inf, T < T_ini + N, T_ini or N < 1,
  /// asymmetric or indefinite Q or R, λ_g < 0, λ_y <= 0 with a slack, or bounds with min > max.
  BasicDeepc(Eigen::Ref<const Matrix> ud, Eigen::Ref<const Matrix> yd, const DeepcSettings& settings = {}) {
    build(ud, yd, settings);
  }

  /// Solves the DeePC problem for the initial trajectory and the reference.
  /// \param u_ini T_ini m: inputs u_{t−T_ini}..u_{t−1} stacked by sample.
  /// \param y_ini T_ini p: outputs y_{t−T_ini}..y_{t−1} stacked by sample.
  /// \param reference N p (r_0..r_{N−1} stacked) or p (constant over the horizon).
  /// \return the result, valid until the next `step`. \throws ctrlkit::invalid_argument on a size
  /// mismatch or NaN/Inf.
  const DeepcResult& step(Eigen::Ref<const Vector> u_ini, Eigen::Ref<const Vector> y_ini,
                          Eigen::Ref<const Vector> reference) {
    constexpr const char* fn = "ctrlkit::control::Deepc::step";
    CTRLKIT_REQUIRE_SIZE(u_ini, tini_ * m_, 1, fn, "u_ini");
    CTRLKIT_REQUIRE_SIZE(y_ini, tini_ * p_, 1, fn, "y_ini");
    CTRLKIT_REQUIRE_FINITE(u_ini, fn, "u_ini");
    CTRLKIT_REQUIRE_FINITE(y_ini, fn, "y_ini");
    check_reference(reference, fn);
    return solve_step(u_ini, y_ini, reference);
  }

  /// Appends one measured sample (the input applied and the output measured with it) to the internal
  /// buffer of the latest T_ini samples. \throws ctrlkit::invalid_argument on a size mismatch or NaN/Inf.
  void observe(Eigen::Ref<const Vector> u, Eigen::Ref<const Vector> y) {
    constexpr const char* fn = "ctrlkit::control::Deepc::observe";
    CTRLKIT_REQUIRE_SIZE(u, m_, 1, fn, "u");
    CTRLKIT_REQUIRE_SIZE(y, p_, 1, fn, "y");
    CTRLKIT_REQUIRE_FINITE(u, fn, "u");
    CTRLKIT_REQUIRE_FINITE(y, fn, "y");
    // Shift left by one sample (forward copy of an overlapping range), then append.
    std::copy(buf_u_.data() + m_, buf_u_.data() + buf_u_.size(), buf_u_.data());
    std::copy(buf_y_.data() + p_, buf_y_.data() + buf_y_.size(), buf_y_.data());
    buf_u_.tail(m_) = u;
    buf_y_.tail(p_) = y;
    observed_ = std::min<Eigen::Index>(observed_ + 1, tini_);
  }

  /// `step` on the buffered samples of `observe`. \throws ctrlkit::invalid_argument if fewer than
  /// T_ini samples were observed, or on a bad reference.
  const DeepcResult& step(Eigen::Ref<const Vector> reference) {
    constexpr const char* fn = "ctrlkit::control::Deepc::step";
    CTRLKIT_REQUIRE(observed_ >= tini_, fn, "expected T_ini = ", tini_, " observed samples, got ", observed_);
    check_reference(reference, fn);
    return solve_step(buf_u_, buf_y_, reference);
  }

  /// Forgets the buffered samples, the previous solution (warm start) and the fallback plan.
  void reset() noexcept {
    observed_ = 0;
    has_plan_ = false;
    solver_.cold_start();
  }

  /// Diagnostics of the data (persistency of excitation, ranks, QP size).
  [[nodiscard]] const DeepcDiagnostics& diagnostics() const noexcept { return diag_; }
  /// The result of the last step.
  [[nodiscard]] const DeepcResult& result() const noexcept { return res_; }
  /// The settings (with Q, R filled in).
  [[nodiscard]] const DeepcSettings& settings() const noexcept { return set_; }
  /// Number of inputs m.
  [[nodiscard]] Eigen::Index input_dim() const noexcept { return m_; }
  /// Number of outputs p.
  [[nodiscard]] Eigen::Index output_dim() const noexcept { return p_; }
  /// T_ini, the samples that fix the initial state.
  [[nodiscard]] Eigen::Index t_ini() const noexcept { return tini_; }
  /// The prediction horizon N.
  [[nodiscard]] Eigen::Index horizon() const noexcept { return N_; }
  /// The QP solver (its settings, last result).
  [[nodiscard]] const optimization::BasicQpSolver<CompiledOnUse>& solver() const noexcept { return solver_; }

 private:
  static constexpr double inf_ = std::numeric_limits<double>::infinity();

  static void check_weight(const Matrix& W, Eigen::Index n, const char* fn, const char* name) {
    CTRLKIT_REQUIRE_SIZE(W, n, n, fn, name);
    CTRLKIT_REQUIRE_FINITE(W, fn, name);
    const double asym = (W - W.transpose()).cwiseAbs().maxCoeff();
    CTRLKIT_REQUIRE(asym <= 1e-12 * std::max(1.0, W.cwiseAbs().maxCoeff()), fn, name,
                    ": expected symmetric, got max |W - W^T| = ", asym);
    // Cholesky of W + 1e-10 max|W| I (the decomposition the QP solver compiles anyway).
    CTRLKIT_REQUIRE(ctrlkit::detail::cholesky_definite<CompiledOnUse>(W, false), fn, name,
                    ": expected positive semidefinite");
  }

  static void check_bounds(Vector& lo, Vector& hi, Eigen::Index n, const char* fn, const char* name) {
    if (lo.size() == 0) lo = Vector::Constant(n, -inf_);
    if (hi.size() == 0) hi = Vector::Constant(n, inf_);
    CTRLKIT_REQUIRE(lo.size() == n && hi.size() == n, fn, name, ": expected ", n,
                    " lower and upper bounds, got ", lo.size(), " and ", hi.size());
    for (Eigen::Index i = 0; i < n; ++i) {
      CTRLKIT_REQUIRE(!std::isnan(lo(i)) && !std::isnan(hi(i)), fn, name, ": NaN bound in component ", i);
      CTRLKIT_REQUIRE(lo(i) <= hi(i) && lo(i) < inf_ && hi(i) > -inf_, fn, name,
                      ": expected min <= max (finite on the inner side), got ", lo(i), " and ", hi(i),
                      " in component ", i);
    }
  }

  void check_reference(const Eigen::Ref<const Vector>& r, const char* fn) const {
    CTRLKIT_REQUIRE(r.size() == N_ * p_ || r.size() == p_, fn, "reference: expected ", N_ * p_, " (N p) or ",
                    p_, " (p) entries, got ", r.size());
    CTRLKIT_REQUIRE_FINITE(r, fn, "reference");
  }

  void build(Eigen::Ref<const Matrix> ud, Eigen::Ref<const Matrix> yd, const DeepcSettings& s) {
    constexpr const char* fn = "ctrlkit::control::Deepc";
    set_ = s;
    m_ = ud.cols();
    p_ = yd.cols();
    tini_ = s.t_ini;
    N_ = s.horizon;
    CTRLKIT_REQUIRE(m_ >= 1 && p_ >= 1, fn, "ud, yd: expected at least one input and one output, got ", m_,
                    " and ", p_);
    CTRLKIT_REQUIRE(ud.rows() == yd.rows(), fn, "ud, yd: expected the same number of samples, got ",
                    ud.rows(), " and ", yd.rows());
    CTRLKIT_REQUIRE(tini_ >= 1, fn, "t_ini: expected >= 1, got ", tini_);
    CTRLKIT_REQUIRE(N_ >= 1, fn, "horizon: expected >= 1, got ", N_);
    const Eigen::Index L = tini_ + N_, T = ud.rows();
    CTRLKIT_REQUIRE(T >= L, fn, "ud: expected at least T_ini + N = ", L, " samples, got ", T);
    CTRLKIT_REQUIRE_FINITE(ud, fn, "ud");
    CTRLKIT_REQUIRE_FINITE(yd, fn, "yd");
    if (set_.Q.size() == 0) set_.Q = Matrix::Identity(p_, p_);
    if (set_.R.size() == 0) set_.R = Matrix::Identity(m_, m_);
    check_weight(set_.Q, p_, fn, "Q");
    check_weight(set_.R, m_, fn, "R");
    check_bounds(set_.u_min, set_.u_max, m_, fn, "u_min, u_max");
    check_bounds(set_.y_min, set_.y_max, p_, fn, "y_min, y_max");
    CTRLKIT_REQUIRE(s.lambda_g >= 0.0 && std::isfinite(s.lambda_g), fn,
                    "lambda_g: expected finite >= 0, got ", s.lambda_g);
    CTRLKIT_REQUIRE(s.slack == DeepcSlack::none || (s.lambda_y > 0.0 && std::isfinite(s.lambda_y)), fn,
                    "lambda_y: expected finite > 0, got ", s.lambda_y);
    CTRLKIT_REQUIRE(!s.soft_outputs || (s.y_soft_linear > 0.0 && std::isfinite(s.y_soft_linear) &&
                                        s.y_soft_quadratic >= 0.0 && std::isfinite(s.y_soft_quadratic)),
                    fn, "y_soft_linear, y_soft_quadratic: expected finite > 0 and >= 0, got ",
                    s.y_soft_linear, " and ", s.y_soft_quadratic);
    CTRLKIT_REQUIRE(s.rank_tolerance > 0.0 && s.rank_tolerance < 1.0, fn,
                    "rank_tolerance: expected in (0, 1), got ", s.rank_tolerance);
    CTRLKIT_REQUIRE(s.state_dim >= -1, fn, "state_dim: expected >= 0 or -1 (estimate), got ", s.state_dim);

    // Hankel blocks of depth L.
    const Matrix hu = identification::subspace::block_hankel(ud, L),
                 hy = identification::subspace::block_hankel(yd, L);
    const Eigen::Index ng = hu.cols();
    Matrix H(L * (m_ + p_), ng);  // [U_p; Y_p; U_f; Y_f]
    H << hu.topRows(tini_ * m_), hy.topRows(tini_ * p_), hu.bottomRows(N_ * m_), hy.bottomRows(N_ * p_);

    // Diagnostics: rank of H_L and persistency of excitation of order T_ini + N + n.
    const Matrix Ht = H.transpose();
    const ctrlkit::detail::BasicPivotedQr<CompiledOnUse> qr(Ht, s.rank_tolerance);
    const Eigen::Index rank = qr.rank();
    diag_ = {};
    diag_.columns = ng;
    diag_.hankel_rank = rank;
    if (s.state_dim >= 0)
      diag_.state_dim = s.state_dim;
    else if (rank < std::min(H.rows(), ng))
      diag_.state_dim = std::max<Eigen::Index>(rank - L * m_, 0);
    else
      diag_.state_dim = p_ * tini_;  // T_ini >= lag and n <= p lag
    diag_.required_order = L + diag_.state_dim;
    diag_.persistently_exciting =
        T >= diag_.required_order &&
        identification::behavioral::is_persistently_exciting(ud, diag_.required_order, s.rank_tolerance);
    diag_.status = diag_.persistently_exciting ? Status::success : Status::rank_deficient;

    // Parametrisation of g by the QP variables z_g: g = W z_g, and H_L W.
    Matrix HW;
    if (s.regularization == DeepcRegularization::l2_squared) {
      // The constraints and the tracking cost depend on g only through H_L g, and ‖g‖² = ‖V α‖² + ‖g⊥‖²:
      // the optimal g lies in the row space of H_L, g = V α with V an orthonormal basis of it: the
      // first r columns of Q in H_Lᵀ P = Q R. Then H_L V = P Rᵀ Qᵀ V = P R_rᵀ (R_r the first r rows of
      // R): row perm(j) of H_L V is column j of R_r, without a product.
      const Eigen::Index r = std::max<Eigen::Index>(rank, 1);
      W_ = qr.householder_q() * Matrix::Identity(ng, r);
      HW = Matrix::Zero(H.rows(), r);
      const Matrix& f = qr.matrix_qr();
      for (Eigen::Index j = 0; j < H.rows(); ++j) {
        const Eigen::Index len = std::min(j + 1, r);
        HW.row(qr.permutation()[static_cast<std::size_t>(j)]).head(len) = f.col(j).head(len).transpose();
      }
    } else {
      W_.resize(0, 0);  // g = z⁺ − z⁻
      HW.resize(H.rows(), 2 * ng);
      HW << H, -H;
    }
    const Eigen::Index nzg = HW.cols();
    const Eigen::Index nsy = tini_ * p_;
    const Eigen::Index nzs = s.slack == DeepcSlack::none         ? 0
                             : s.slack == DeepcSlack::l2_squared ? nsy
                                                                 : 2 * nsy;
    const bool y_bounded = (set_.y_min.array() > -inf_).any() || (set_.y_max.array() < inf_).any();
    const bool u_bounded = (set_.u_min.array() > -inf_).any() || (set_.u_max.array() < inf_).any();
    const Eigen::Index nsoft = s.soft_outputs && y_bounded ? N_ * p_ : 0;
    nzg_ = nzg;
    nzs_ = nzs;
    nsoft_ = nsoft;
    const Eigen::Index nz = nzg + nzs + nsoft;
    const Matrix Up = HW.topRows(tini_ * m_);
    const Matrix Yp = HW.middleRows(tini_ * m_, nsy);
    const Matrix Uf = HW.middleRows(tini_ * (m_ + p_), N_ * m_);
    const Matrix Yf = HW.bottomRows(N_ * p_);
    Uf_ = Uf;
    Yf_ = Yf;

    // Rows: equalities (U_p, Y_p), input bounds, output bounds (two sets when soft), sign rows.
    const Eigen::Index ne = tini_ * (m_ + p_);
    const Eigen::Index nu_rows = u_bounded ? N_ * m_ : 0;
    const Eigen::Index ny_rows = y_bounded ? (nsoft > 0 ? 2 : 1) * N_ * p_ : 0;
    const Eigen::Index nsign = (s.regularization == DeepcRegularization::l1 ? nzg : 0) +
                               (s.slack == DeepcSlack::l1 ? nzs : 0) + nsoft;
    const Eigen::Index nrows = ne + nu_rows + ny_rows + nsign;
    Matrix A = Matrix::Zero(nrows, nz);
    l_ = Vector::Zero(nrows);
    u_ = Vector::Zero(nrows);
    A.topLeftCorner(tini_ * m_, nzg) = Up;
    A.block(tini_ * m_, 0, nsy, nzg) = Yp;
    if (s.slack == DeepcSlack::l2_squared)
      A.block(tini_ * m_, nzg, nsy, nsy) = -Matrix::Identity(nsy, nsy);
    else if (s.slack == DeepcSlack::l1) {
      A.block(tini_ * m_, nzg, nsy, nsy) = -Matrix::Identity(nsy, nsy);
      A.block(tini_ * m_, nzg + nsy, nsy, nsy) = Matrix::Identity(nsy, nsy);
    }
    Eigen::Index row = ne;
    if (u_bounded) {
      A.block(row, 0, N_ * m_, nzg) = Uf;
      l_.segment(row, N_ * m_) = set_.u_min.replicate(N_, 1);
      u_.segment(row, N_ * m_) = set_.u_max.replicate(N_, 1);
      row += N_ * m_;
    }
    if (y_bounded && nsoft == 0) {
      A.block(row, 0, N_ * p_, nzg) = Yf;
      l_.segment(row, N_ * p_) = set_.y_min.replicate(N_, 1);
      u_.segment(row, N_ * p_) = set_.y_max.replicate(N_, 1);
      row += N_ * p_;
    } else if (y_bounded) {  // y + s >= y_min and y − s <= y_max
      const Eigen::Index np = N_ * p_;
      A.block(row, 0, np, nzg) = Yf;
      A.block(row, nzg + nzs, np, np) = Matrix::Identity(np, np);
      l_.segment(row, np) = set_.y_min.replicate(N_, 1);
      u_.segment(row, np).setConstant(inf_);
      row += np;
      A.block(row, 0, np, nzg) = Yf;
      A.block(row, nzg + nzs, np, np) = -Matrix::Identity(np, np);
      l_.segment(row, np).setConstant(-inf_);
      u_.segment(row, np) = set_.y_max.replicate(N_, 1);
      row += np;
    }
    auto sign_rows = [&](Eigen::Index col, Eigen::Index count) {
      A.block(row, col, count, count) = Matrix::Identity(count, count);
      l_.segment(row, count).setZero();
      u_.segment(row, count).setConstant(inf_);
      row += count;
    };
    if (s.regularization == DeepcRegularization::l1) sign_rows(0, nzg);
    if (s.slack == DeepcSlack::l1) sign_rows(nzg, nzs);
    if (nsoft > 0) sign_rows(nzg + nzs, nsoft);

    // Cost ½ zᵀPz + qᵀz = the DeePC objective − rᵀQ̄r.
    Matrix Qbar = Matrix::Zero(N_ * p_, N_ * p_), Rbar = Matrix::Zero(N_ * m_, N_ * m_);
    for (Eigen::Index k = 0; k < N_; ++k) {
      Qbar.block(k * p_, k * p_, p_, p_) = set_.Q;
      Rbar.block(k * m_, k * m_, m_, m_) = set_.R;
    }
    Matrix P = Matrix::Zero(nz, nz);
    // Every product through the one dense multiply of the MPC set-up (compile cost).
    const Matrix YtQ =
                     ctrlkit::detail::mpc_mul<CompiledOnUse>(ctrlkit::detail::mpc_t<CompiledOnUse>(Yf), Qbar),
                 UtR =
                     ctrlkit::detail::mpc_mul<CompiledOnUse>(ctrlkit::detail::mpc_t<CompiledOnUse>(Uf), Rbar);
    P.topLeftCorner(nzg, nzg) = 2.0 * (ctrlkit::detail::mpc_mul<CompiledOnUse>(YtQ, Yf) +
                                       ctrlkit::detail::mpc_mul<CompiledOnUse>(UtR, Uf));
    q0_ = Vector::Zero(nz);
    if (s.regularization == DeepcRegularization::l2_squared)
      P.topLeftCorner(nzg, nzg).diagonal().array() += 2.0 * s.lambda_g;
    else
      q0_.head(nzg).setConstant(s.lambda_g);
    if (s.slack == DeepcSlack::l2_squared)
      P.block(nzg, nzg, nzs, nzs).diagonal().setConstant(2.0 * s.lambda_y);
    else if (s.slack == DeepcSlack::l1)
      q0_.segment(nzg, nzs).setConstant(s.lambda_y);
    if (nsoft > 0) {
      P.bottomRightCorner(nsoft, nsoft).diagonal().setConstant(s.y_soft_quadratic);
      q0_.tail(nsoft).setConstant(s.y_soft_linear);
    }
    Fr_ = -2.0 * YtQ;  // q_g += F_r r
    Qbar_ = Qbar;
    Rbar_ = Rbar;
    // Augmented Lagrangian term ½ρ‖E z − b‖² of the equality rows: zero on the feasible set, so the
    // solution is unchanged, but P + ρ EᵀE is positive definite (active-set method) whenever the
    // tracking cost is only semidefinite (λ_g = 0, noise-free data; docs/predictive-control.md ("DeePC")).
    // Not with a split variable (ℓ1 g or ℓ1 σ_y): P stays singular along (v, v) in (z⁺, z⁻) whatever ρ,
    // and the term (ρ ~ max diag P) only ill-conditions the QP and inflates q, the norm that the
    // relative stopping test of ADMM scales with.
    const Matrix E = A.topRows(ne);
    const double pscale = P.diagonal().cwiseAbs().maxCoeff();
    const bool split = s.regularization == DeepcRegularization::l1 || s.slack == DeepcSlack::l1;
    const double rho = split ? 0.0 : std::max(1.0, pscale);
    if (!split)
      P += rho * ctrlkit::detail::mpc_mul<CompiledOnUse>(ctrlkit::detail::mpc_t<CompiledOnUse>(E), E);
    P = 0.5 * (P + P.transpose()).eval();
    Fb_ = -rho * E.transpose();  // q += F_b b, b = [u_ini; y_ini]

    q_ = q0_;
    rstack_ = Vector::Zero(N_ * p_);
    zg_ = Vector::Zero(nzg);
    b_ = Vector::Zero(ne);
    solver_.setup(P, q_, A, l_, u_, s.qp);
    diag_.qp_variables = nz;
    diag_.qp_constraints = nrows;

    buf_u_ = Vector::Zero(tini_ * m_);
    buf_y_ = Vector::Zero(tini_ * p_);
    observed_ = 0;
    res_.u = Vector::Zero(m_);
    res_.u_plan = Vector::Zero(N_ * m_);
    res_.y_plan = Vector::Zero(N_ * p_);
    res_.g = Vector::Zero(ng);
    res_.sigma_y = Vector::Zero(nsy);
    plan_ = Vector::Zero(N_ * m_);
    ey_ = Vector::Zero(N_ * p_);
    wy_ = Vector::Zero(N_ * p_);
    wu_ = Vector::Zero(N_ * m_);
    has_plan_ = false;
    plan_age_ = 0;
  }

  const DeepcResult& solve_step(const Eigen::Ref<const Vector>& u_ini, const Eigen::Ref<const Vector>& y_ini,
                                const Eigen::Ref<const Vector>& reference) {
    const auto t0 = std::chrono::steady_clock::now();
    const Eigen::Index ne = b_.size(), nsy = tini_ * p_;
    if (reference.size() == p_)
      for (Eigen::Index k = 0; k < N_; ++k) rstack_.segment(k * p_, p_) = reference;
    else
      rstack_ = reference;
    b_.head(tini_ * m_) = u_ini;
    b_.tail(nsy) = y_ini;
    q_ = q0_;
    zg_.noalias() = Fr_ * rstack_;  // matrix-vector products into plain vectors: one product type
    q_.head(nzg_) += zg_;
    q_.noalias() += Fb_ * b_;
    l_.head(ne) = b_;
    u_.head(ne) = b_;
    solver_.update_q(q_);
    solver_.update_bounds(l_, u_);
    const optimization::QpResult& qr = solver_.solve();
    DeepcResult& r = res_;
    r.status = qr.status;
    r.iterations = qr.iterations;
    r.fallback = qr.status != optimization::QpStatus::solved;
    if (!r.fallback) {
      zg_ = qr.x.head(nzg_);
      if (set_.regularization == DeepcRegularization::l2_squared)
        r.g.noalias() = W_ * zg_;
      else
        r.g = zg_.head(nzg_ / 2) - zg_.tail(nzg_ / 2);
      r.u_plan.noalias() = Uf_ * zg_;
      r.y_plan.noalias() = Yf_ * zg_;
      if (set_.slack == DeepcSlack::l2_squared)
        r.sigma_y = qr.x.segment(nzg_, nsy);
      else if (set_.slack == DeepcSlack::l1)
        r.sigma_y = qr.x.segment(nzg_, nsy) - qr.x.segment(nzg_ + nsy, nsy);
      else
        r.sigma_y.setZero();
      r.output_slack = nsoft_ > 0 ? std::max(0.0, qr.x.tail(nsoft_).maxCoeff()) : 0.0;
      const bool l1g = set_.regularization == DeepcRegularization::l1;
      r.g_norm = l1g ? r.g.lpNorm<1>() : r.g.norm();
      r.slack_norm = r.sigma_y.lpNorm<1>();
      ey_ = r.y_plan - rstack_;
      wy_.noalias() = Qbar_ * ey_;
      wu_.noalias() = Rbar_ * r.u_plan;
      r.cost = ey_.dot(wy_) + r.u_plan.dot(wu_);
      r.cost += set_.lambda_g * (l1g ? r.g_norm : r.g_norm * r.g_norm);
      if (set_.slack == DeepcSlack::l1) r.cost += set_.lambda_y * r.slack_norm;
      if (set_.slack == DeepcSlack::l2_squared) r.cost += set_.lambda_y * r.sigma_y.squaredNorm();
      if (nsoft_ > 0)
        r.cost += set_.y_soft_linear * qr.x.tail(nsoft_).sum() +
                  0.5 * set_.y_soft_quadratic * qr.x.tail(nsoft_).squaredNorm();
      r.u = r.u_plan.head(m_);
      plan_ = r.u_plan;
      has_plan_ = true;
      plan_age_ = 0;
    } else {
      // Fallback: the next input of the last successful plan, else the bounded point nearest to 0. No
      // field keeps the previous step's values: u_plan is the fallback plan (the last plan shifted, its
      // last sample held), and there is no prediction (y_plan, g, σ_y zero, cost +∞).
      if (has_plan_) {
        plan_age_ = std::min<Eigen::Index>(plan_age_ + 1, N_ - 1);
        for (Eigen::Index k = 0; k < N_; ++k)
          r.u_plan.segment(k * m_, m_) = plan_.segment(std::min(plan_age_ + k, N_ - 1) * m_, m_);
        r.u = r.u_plan.head(m_);
      } else {
        r.u.setZero();
        r.u = r.u.cwiseMax(set_.u_min).cwiseMin(set_.u_max);
        for (Eigen::Index k = 0; k < N_; ++k) r.u_plan.segment(k * m_, m_) = r.u;
      }
      r.y_plan.setZero();
      r.g.setZero();
      r.sigma_y.setZero();
      r.cost = inf_;
      r.g_norm = 0.0;
      r.slack_norm = 0.0;
      r.output_slack = 0.0;
      solver_.cold_start();
    }
    r.solve_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }

  DeepcSettings set_;
  DeepcDiagnostics diag_;
  DeepcResult res_;
  optimization::BasicQpSolver<CompiledOnUse> solver_;
  Eigen::Index m_ = 0, p_ = 0, tini_ = 0, N_ = 0, nzg_ = 0, nzs_ = 0, nsoft_ = 0;
  Matrix W_, Uf_, Yf_, Fr_, Fb_, Qbar_, Rbar_;
  Vector q0_, q_, l_, u_, rstack_, zg_, b_, buf_u_, buf_y_, plan_, ey_, wy_, wu_;
  Eigen::Index observed_ = 0, plan_age_ = 0;
  bool has_plan_ = false;
};

/// The DeePC controller (`BasicDeepc`, compiled where used).
using Deepc = BasicDeepc<>;

}  // namespace ctrlkit::control
