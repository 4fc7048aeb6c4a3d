// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Dense convex QP solver: minimise ½ xᵀPx + qᵀx subject to l ≤ Ax ≤ u, with a Goldfarb–Idnani dual
/// active-set method for positive definite P and an OSQP-type ADMM (with infeasibility certificates
/// and polishing) for positive semidefinite P. See docs/optimization.md.

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/on_use.hpp>
#include <ctrlkit/optimization/detail/dense_ldlt.hpp>
#include <ctrlkit/optimization/qp_result.hpp>

namespace ctrlkit::optimization {

/// Convex QP  minimise ½ xᵀPx + qᵀx  subject to  l ≤ Ax ≤ u  (P: n x n symmetric PSD, A: m x n;
/// equalities as l_i = u_i, bounds as rows of A, ±∞ allowed in l and u).
///
/// The object keeps its factorisations and workspace: call `setup` once, then `update_q` /
/// `update_bounds` and `solve` in a receding-horizon loop; the active-set path does not allocate after
/// the first solve, and each solve warm-starts from the previous solution (`QpSettings::warm_start`).
///
/// Algorithms (`QpSettings::method`):
/// - dual active set (Goldfarb & Idnani, Math. Prog. 27, 1983) with the Cholesky factor L of P cached
///   and the working-set Gram matrix (L⁻¹N)ᵀ(L⁻¹N) factorised row by row: exact (to rounding) KKT
///   solutions, primal infeasibility with a Farkas certificate; needs P positive definite;
/// - ADMM (Stellato et al., OSQP, Math. Prog. Comp. 12, 2020) on the Ruiz-scaled problem with the
///   factor of P + σI + Aᵀdiag(ρ)A cached, ρ adaptation, primal and dual infeasibility certificates, and
///   a polishing KKT solve on the guessed active set with primal-dual active-set corrections.
/// `automatic` uses the active set when P is positive definite and ADMM otherwise or as a fallback.
/// `QpSolver` is `BasicQpSolver<>`; the parameter only defers compiling the solver to the programs that
/// use it (`ctrlkit::on_use_t`).
template <class CompiledOnUse = void>
class BasicQpSolver {
  using Matrix = on_use_t<Eigen::MatrixXd, CompiledOnUse>;
  using Vector = on_use_t<Eigen::VectorXd, CompiledOnUse>;
  using SparseMatrix = on_use_t<Eigen::SparseMatrix<double>, CompiledOnUse>;

 public:
  BasicQpSolver() = default;

  /// Stores and checks the problem, factorises P (and lazily the ADMM matrix).
  /// \param P n x n symmetric positive semidefinite (symmetrised as ½(P + Pᵀ)).
  /// \param q n.
  /// \param A m x n (m may be 0).
  /// \param l m lower bounds, l ≤ u, l_i < +∞.
  /// \param u m upper bounds, u_i > −∞.
  /// \throws ctrlkit::invalid_argument on size mismatch, non-finite P, q or A, NaN bounds, l > u,
  /// an asymmetric P, invalid settings, or `QpMethod::active_set` with P not positive definite.
  void setup(Eigen::Ref<const Matrix> P, Eigen::Ref<const Vector> q, Eigen::Ref<const Matrix> A,
             Eigen::Ref<const Vector> l, Eigen::Ref<const Vector> u, const QpSettings& settings = {}) {
    constexpr const char* fn = "ctrlkit::optimization::QpSolver::setup";
    const Eigen::Index n = P.rows(), m = A.rows();
    CTRLKIT_REQUIRE(n >= 1, fn, "P: expected at least 1x1, got ", P.rows(), "x", P.cols());
    CTRLKIT_REQUIRE_SIZE(P, n, n, fn, "P");
    CTRLKIT_REQUIRE_SIZE(q, n, 1, fn, "q");
    CTRLKIT_REQUIRE_SIZE(A, m, n, fn, "A");
    CTRLKIT_REQUIRE_SIZE(l, m, 1, fn, "l");
    CTRLKIT_REQUIRE_SIZE(u, m, 1, fn, "u");
    CTRLKIT_REQUIRE_FINITE(P, fn, "P");
    CTRLKIT_REQUIRE_FINITE(A, fn, "A");
    double pmax = 0.0, asym = 0.0;
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i <= j; ++i) {
        pmax = std::max(pmax, std::abs(P(i, j)));
        asym = std::max(asym, std::abs(P(i, j) - P(j, i)));
      }
    CTRLKIT_REQUIRE(asym <= 1e-9 * std::max(1.0, pmax), fn,
                    "P: expected symmetric, got max |P - P^T| = ", asym);
    check_settings(settings, fn);
    settings_ = settings;
    n_ = n;
    m_ = m;
    P_.resize(n, n);
    for (Eigen::Index j = 0; j < n; ++j)  // ½(P + Pᵀ), upper triangle mirrored
      for (Eigen::Index i = 0; i <= j; ++i) P_(i, j) = P_(j, i) = 0.5 * (P(i, j) + P(j, i));
    A_ = A;
    q_.resize(n);
    l_.resize(m);
    u_.resize(m);
    set_q(q, fn);
    set_bounds(l, u, fn);
    row_norm_.resize(m);
    if (m > 0) row_norm_ = A_.cwiseAbs().rowwise().maxCoeff().cwiseMax(1e-300);

    // Active set: Cholesky of P and its workspace.
    llt_P_.compute(P_);
    const double dmin = llt_P_.info() == Eigen::Success ? llt_P_.matrixLLT().diagonal().minCoeff() : 0.0;
    p_definite_ = llt_P_.info() == Eigen::Success && dmin * dmin > 1e-13 * std::max(pmax, 1e-300);
    CTRLKIT_REQUIRE(p_definite_ || settings_.method != QpMethod::active_set, fn,
                    "QpMethod::active_set: expected P positive definite, got a singular or indefinite P "
                    "(use QpMethod::admm or automatic)");
    M_.resize(n, m);
    m_ready_.assign(static_cast<std::size_t>(m), 0);
    G_.resize(n, n);
    R_.resize(n, n);
    w_row_.assign(static_cast<std::size_t>(n), 0);
    w_sign_.assign(static_cast<std::size_t>(n), 0);
    w_eq_.assign(static_cast<std::size_t>(n), 0);
    in_w_.assign(static_cast<std::size_t>(m), 0);
    lambda_.resize(n);
    gv_.resize(n);
    hv_.resize(n);
    rv_.resize(n);
    cv_.resize(n);
    wv_.resize(n);
    zv_.resize(n);
    xa_.resize(n);
    sv_.resize(m);

    // ADMM: factorised on first use.
    admm_ready_ = false;
    xs_.resize(n);
    zs_.resize(m);
    ys_.resize(m);
    x_prev_.resize(n);
    y_prev_.resize(m);
    xt_.resize(n);
    zt_.resize(m);
    rhs_.resize(n);
    tmp_m_.resize(m);
    tmp_n_.resize(n);

    res_.x = Vector::Zero(n);
    res_.y = Vector::Zero(m);
    warm_x_ = Vector::Zero(n);
    warm_y_ = Vector::Zero(m);
    has_warm_ = false;
    setup_done_ = true;
  }

  /// Sparse input: the matrices are stored densely (the algorithms are dense).
  void setup(const SparseMatrix& P, Eigen::Ref<const Vector> q, const SparseMatrix& A,
             Eigen::Ref<const Vector> l, Eigen::Ref<const Vector> u, const QpSettings& settings = {}) {
    const Matrix Pd = Matrix(P), Ad = Matrix(A);
    setup(Pd, q, Ad, l, u, settings);
  }

  /// Replaces q (n). Keeps every factorisation. \throws ctrlkit::invalid_argument on a size mismatch or
  /// non-finite q.
  void update_q(Eigen::Ref<const Vector> q) {
    constexpr const char* fn = "ctrlkit::optimization::QpSolver::update_q";
    require_setup(fn);
    CTRLKIT_REQUIRE_SIZE(q, n_, 1, fn, "q");
    set_q(q, fn);
  }

  /// Replaces l and u (m each). Keeps the factorisations unless a row changes between equality and
  /// inequality. \throws ctrlkit::invalid_argument on a size mismatch, NaN, or l > u.
  void update_bounds(Eigen::Ref<const Vector> l, Eigen::Ref<const Vector> u) {
    constexpr const char* fn = "ctrlkit::optimization::QpSolver::update_bounds";
    require_setup(fn);
    CTRLKIT_REQUIRE_SIZE(l, m_, 1, fn, "l");
    CTRLKIT_REQUIRE_SIZE(u, m_, 1, fn, "u");
    set_bounds(l, u, fn);
  }

  /// Replaces A (m x n, the shape given to `setup`). Keeps the factorisation of P and the warm start:
  /// the active set recomputes its cached columns L⁻¹aᵢ as it needs them, ADMM refactorises on its
  /// next use. Allocates nothing. \throws ctrlkit::invalid_argument on a size mismatch or non-finite A.
  void update_constraint_matrix(Eigen::Ref<const Matrix> A) {
    constexpr const char* fn = "ctrlkit::optimization::QpSolver::update_constraint_matrix";
    require_setup(fn);
    CTRLKIT_REQUIRE_SIZE(A, m_, n_, fn, "A");
    CTRLKIT_REQUIRE_FINITE(A, fn, "A");
    A_ = A;
    if (m_ > 0) row_norm_ = A_.cwiseAbs().rowwise().maxCoeff().cwiseMax(1e-300);
    std::fill(m_ready_.begin(), m_ready_.end(), char{0});
    admm_ready_ = false;
  }

  /// Replaces the settings (tolerances, method, ρ, ...). ADMM refactorises on its next use.
  /// \throws ctrlkit::invalid_argument on invalid settings or `active_set` with P not positive definite.
  void update_settings(const QpSettings& settings) {
    constexpr const char* fn = "ctrlkit::optimization::QpSolver::update_settings";
    require_setup(fn);
    check_settings(settings, fn);
    CTRLKIT_REQUIRE(p_definite_ || settings.method != QpMethod::active_set, fn,
                    "QpMethod::active_set: expected P positive definite");
    settings_ = settings;
    admm_ready_ = false;
  }

  /// Starts the next solve from (x, y): y's signs give the active set (y_i > 0: upper bound, y_i < 0:
  /// lower bound), ADMM starts from x, Ax and y. \param x n, \param y m (sign convention of `QpResult`).
  void warm_start(Eigen::Ref<const Vector> x, Eigen::Ref<const Vector> y) {
    constexpr const char* fn = "ctrlkit::optimization::QpSolver::warm_start";
    require_setup(fn);
    CTRLKIT_REQUIRE_SIZE(x, n_, 1, fn, "x");
    CTRLKIT_REQUIRE_SIZE(y, m_, 1, fn, "y");
    CTRLKIT_REQUIRE_FINITE(x, fn, "x");
    CTRLKIT_REQUIRE_FINITE(y, fn, "y");
    warm_x_ = x;
    warm_y_ = y;
    has_warm_ = true;
  }

  /// Forgets the previous solution: the next solve starts cold.
  void cold_start() noexcept { has_warm_ = false; }

  /// Solves the current problem. The reference stays valid until the next `solve` or `setup`.
  /// \throws ctrlkit::invalid_argument if `setup` was not called.
  const QpResult& solve() {
    require_setup("ctrlkit::optimization::QpSolver::solve");
    if (!settings_.warm_start) has_warm_ = false;
    bool done = false;
    if (settings_.method != QpMethod::admm && p_definite_) {
      done = solve_active_set();
      if (!done && settings_.method == QpMethod::active_set) {
        active_set_point();  // the last iterate
        res_.status = QpStatus::no_convergence;
        done = true;
      }
      if (!done) {  // fall back to ADMM from the active-set iterate
        warm_x_ = xa_;
        warm_y_.setZero();
        has_warm_ = true;
      }
    }
    if (!done) solve_admm();
    finish();
    return res_;
  }

  /// The result of the last solve.
  [[nodiscard]] const QpResult& result() const noexcept { return res_; }
  /// Number of variables n.
  [[nodiscard]] Eigen::Index num_variables() const noexcept { return n_; }
  /// Number of constraint rows m.
  [[nodiscard]] Eigen::Index num_constraints() const noexcept { return m_; }
  /// Current settings.
  [[nodiscard]] const QpSettings& settings() const noexcept { return settings_; }
  /// Whether P is positive definite (the active-set method is available).
  [[nodiscard]] bool hessian_positive_definite() const noexcept { return p_definite_; }

 private:
  static constexpr double inf_ = std::numeric_limits<double>::infinity();
  static constexpr double dependence_tol_ =
      1e-10;  // ‖w‖² ≤ tol ‖L⁻¹n_p‖²: n_p in the span of the working set

  template <class V>
  static double norm_inf(const Eigen::MatrixBase<V>& v) {  // an expression: no temporary
    return v.size() ? v.template lpNorm<Eigen::Infinity>() : 0.0;
  }

  void require_setup(const char* fn) const { CTRLKIT_REQUIRE(setup_done_, fn, "expected setup() first"); }

  static void check_settings(const QpSettings& s, const char* fn) {
    CTRLKIT_REQUIRE(s.eps_abs >= 0.0 && s.eps_rel >= 0.0 && s.eps_abs + s.eps_rel > 0.0, fn,
                    "eps_abs, eps_rel: expected >= 0 and not both 0, got ", s.eps_abs, ", ", s.eps_rel);
    CTRLKIT_REQUIRE(s.eps_primal_infeasible > 0.0 && s.eps_dual_infeasible > 0.0, fn,
                    "eps_primal_infeasible, eps_dual_infeasible: expected > 0");
    CTRLKIT_REQUIRE(s.max_iterations >= 1 && s.check_interval >= 1 && s.active_set_max_iterations >= 1, fn,
                    "max_iterations, check_interval, active_set_max_iterations: expected >= 1");
    CTRLKIT_REQUIRE(s.rho > 0.0 && s.sigma > 0.0, fn, "rho, sigma: expected > 0, got ", s.rho, ", ", s.sigma);
    CTRLKIT_REQUIRE(s.alpha > 0.0 && s.alpha < 2.0, fn, "alpha: expected in (0, 2), got ", s.alpha);
    CTRLKIT_REQUIRE(s.scaling_iterations >= 0 && s.polish_refinements >= 0, fn,
                    "scaling_iterations, polish_refinements: expected >= 0");
    CTRLKIT_REQUIRE(s.active_set_tolerance > 0.0, fn, "active_set_tolerance: expected > 0, got ",
                    s.active_set_tolerance);
  }

  void set_q(Eigen::Ref<const Vector> q, const char* fn) {
    CTRLKIT_REQUIRE_FINITE(q, fn, "q");
    q_ = q;
  }

  void set_bounds(Eigen::Ref<const Vector> l, Eigen::Ref<const Vector> u, const char* fn) {
    for (Eigen::Index i = 0; i < l.size(); ++i) {
      CTRLKIT_REQUIRE(!std::isnan(l(i)) && !std::isnan(u(i)), fn, "l, u: NaN in row ", i);
      CTRLKIT_REQUIRE(l(i) <= u(i), fn, "l <= u: expected, got l = ", l(i), " > u = ", u(i), " in row ", i);
      CTRLKIT_REQUIRE(l(i) < inf_ && u(i) > -inf_, fn, "l < +inf and u > -inf: expected, got l = ", l(i),
                      ", u = ", u(i), " in row ", i);
    }
    l_ = l;
    u_ = u;
  }

  [[nodiscard]] bool is_eq(Eigen::Index i) const { return l_(i) == u_(i); }

  // ---- dual active set -------------------------------------------------------------------------

  // Column i of M = L⁻¹Aᵀ, computed on first use.
  void ensure_m(Eigen::Index i) {
    if (m_ready_[static_cast<std::size_t>(i)]) return;
    auto col = M_.col(i);
    col = A_.row(i).transpose();
    llt_P_.matrixL().solveInPlace(col);
    m_ready_[static_cast<std::size_t>(i)] = 1;
  }

  [[nodiscard]] double oriented_bound(Eigen::Index i, int sign) const { return sign > 0 ? l_(i) : -u_(i); }

  // g_j = n_jᵀ P⁻¹ n_p for the working set, into gv_.head(k_).
  void gram_row(Eigen::Index p, int sign) {
    for (Eigen::Index j = 0; j < k_; ++j) {
      const auto sj = static_cast<std::size_t>(j);
      gv_(j) = double(sign * w_sign_[sj]) * M_.col(w_row_[sj]).dot(M_.col(p));
    }
  }

  // Appends (p, sign) given gv_ (Gram row) and hv_ = R⁻¹gv_, with pivot² d2 > 0.
  void append(Eigen::Index p, int sign, double d2, double lam) {
    const Eigen::Index k = k_;
    const auto sk = static_cast<std::size_t>(k);
    G_.row(k).head(k) = gv_.head(k).transpose();
    G_.col(k).head(k) = gv_.head(k);
    G_(k, k) = M_.col(p).squaredNorm();
    R_.row(k).head(k) = hv_.head(k).transpose();
    R_(k, k) = std::sqrt(d2);
    w_row_[sk] = static_cast<int>(p);
    w_sign_[sk] = sign;
    w_eq_[sk] = is_eq(p) ? 1 : 0;
    in_w_[static_cast<std::size_t>(p)] = 1;
    lambda_(k) = lam;
    ++k_;
  }

  // Tries to add (p, sign) to the working set; false if n_p is (nearly) in the span of the set.
  bool try_append(Eigen::Index p, int sign) {
    if (k_ >= n_) return false;  // n independent rows already span every normal
    ensure_m(p);
    gram_row(p, sign);
    hv_.head(k_) = gv_.head(k_);
    R_.topLeftCorner(k_, k_).template triangularView<Eigen::Lower>().solveInPlace(hv_.head(k_));
    const double mm = M_.col(p).squaredNorm();
    const double d2 = mm - hv_.head(k_).squaredNorm();
    if (!(d2 > dependence_tol_ * mm)) return false;
    append(p, sign, d2, 0.0);
    return true;
  }

  // Removes working-set entry j and refactorises the Gram matrix from row j.
  bool drop(Eigen::Index j) {
    const Eigen::Index k = k_;
    in_w_[static_cast<std::size_t>(w_row_[static_cast<std::size_t>(j)])] = 0;
    for (Eigen::Index t = j; t + 1 < k; ++t) {
      const auto st = static_cast<std::size_t>(t);
      w_row_[st] = w_row_[st + 1];
      w_sign_[st] = w_sign_[st + 1];
      w_eq_[st] = w_eq_[st + 1];
      lambda_(t) = lambda_(t + 1);
    }
    for (Eigen::Index a = j; a + 1 < k; ++a) G_.row(a).head(k) = G_.row(a + 1).head(k);  // shift up, in place
    for (Eigen::Index b = j; b + 1 < k; ++b) G_.col(b).head(k - 1) = G_.col(b + 1).head(k - 1);
    --k_;
    return detail::cholesky_rows(G_, R_, j, k_);
  }

  // x = argmin ½xᵀPx + qᵀx s.t. n_jᵀx = b_j (working set), λ its multipliers: Gλ = b + (L⁻¹N)ᵀL⁻¹q,
  // x = L⁻ᵀ(L⁻¹Nλ − L⁻¹q).
  void solve_eqp() {
    for (Eigen::Index j = 0; j < k_; ++j) {
      const auto sj = static_cast<std::size_t>(j);
      const Eigen::Index i = w_row_[sj];
      lambda_(j) = oriented_bound(i, w_sign_[sj]) + double(w_sign_[sj]) * M_.col(i).dot(cv_);
    }
    const auto R = R_.topLeftCorner(k_, k_);
    R.template triangularView<Eigen::Lower>().solveInPlace(lambda_.head(k_));
    R.template triangularView<Eigen::Lower>().transpose().solveInPlace(lambda_.head(k_));
    xa_ = -cv_;
    for (Eigen::Index j = 0; j < k_; ++j) {
      const auto sj = static_cast<std::size_t>(j);
      xa_.noalias() += (double(w_sign_[sj]) * lambda_(j)) * M_.col(w_row_[sj]);
    }
    llt_P_.matrixU().solveInPlace(xa_);
  }

  // Most violated constraint outside the working set (normalised by the row norm); -1 if none.
  Eigen::Index most_violated(int& sign) const {
    Eigen::Index p = -1;
    double best = 0.0;
    const double tol = settings_.active_set_tolerance;
    for (Eigen::Index i = 0; i < m_; ++i) {
      if (in_w_[static_cast<std::size_t>(i)]) continue;
      const double lo = l_(i) - sv_(i), up = sv_(i) - u_(i);
      if (lo > tol * std::max(1.0, std::abs(l_(i))) && lo / row_norm_(i) > best) {
        best = lo / row_norm_(i);
        p = i;
        sign = 1;
      }
      if (up > tol * std::max(1.0, std::abs(u_(i))) && up / row_norm_(i) > best) {
        best = up / row_norm_(i);
        p = i;
        sign = -1;
      }
    }
    return p;
  }

  // Goldfarb–Idnani. Returns true when res_ holds a final answer (solved or primal infeasible).
  bool solve_active_set() {
    res_.method = QpMethod::active_set;
    res_.polished = false;
    int iterations = 0;
    const int max_it = settings_.active_set_max_iterations;
    cv_ = q_;
    llt_P_.matrixL().solveInPlace(cv_);
    for (Eigen::Index j = 0; j < k_; ++j)
      in_w_[static_cast<std::size_t>(w_row_[static_cast<std::size_t>(j)])] = 0;
    k_ = 0;
    // Start: equality rows, then the warm-start active set, minimised over as equalities; rows whose
    // multiplier comes out negative are dropped until the start is dual feasible.
    for (Eigen::Index i = 0; i < m_; ++i)
      if (is_eq(i)) try_append(i, 1);
    if (has_warm_) {
      for (Eigen::Index i = 0; i < m_ && k_ < n_; ++i) {
        if (is_eq(i)) continue;
        if (warm_y_(i) > 0.0 && u_(i) < inf_)
          try_append(i, -1);
        else if (warm_y_(i) < 0.0 && l_(i) > -inf_)
          try_append(i, 1);
      }
    } else if (settings_.active_set_initial_guess && m_ > 0) {
      // Cold: guess the rows that the equality-constrained minimiser violates.
      solve_eqp();
      sv_.noalias() = A_ * xa_;
      const double tol = settings_.active_set_tolerance;
      for (Eigen::Index i = 0; i < m_ && k_ < n_; ++i) {
        if (is_eq(i)) continue;
        if (sv_(i) - u_(i) > tol * std::max(1.0, std::abs(u_(i))))
          try_append(i, -1);
        else if (l_(i) - sv_(i) > tol * std::max(1.0, std::abs(l_(i))))
          try_append(i, 1);
      }
    }
    solve_eqp();
    for (;;) {
      Eigen::Index jmin = -1;
      double lmin = 0.0;
      for (Eigen::Index j = 0; j < k_; ++j)
        if (!w_eq_[static_cast<std::size_t>(j)] && lambda_(j) < lmin) {
          lmin = lambda_(j);
          jmin = j;
        }
      if (jmin < 0) break;
      if (!drop(jmin)) return false;
      solve_eqp();
      ++iterations;
    }

    bool refreshed = true;  // x is the exact minimiser over the working set
    for (;;) {
      sv_.noalias() = A_ * xa_;
      int sign = 1;
      const Eigen::Index p = most_violated(sign);
      if (p < 0) {
        if (refreshed) break;
        solve_eqp();  // recompute x and λ from the final working set, removing accumulated rounding
        refreshed = true;
        continue;
      }
      refreshed = false;
      ensure_m(p);
      double s_p = sign > 0 ? sv_(p) - l_(p) : u_(p) - sv_(p);  // < 0
      double lam_p = 0.0;
      for (;;) {
        if (++iterations > max_it) {
          res_.iterations = iterations;
          return false;
        }
        gram_row(p, sign);
        hv_.head(k_) = gv_.head(k_);
        const auto R = R_.topLeftCorner(k_, k_);
        R.template triangularView<Eigen::Lower>().solveInPlace(hv_.head(k_));
        rv_.head(k_) = hv_.head(k_);
        R.template triangularView<Eigen::Lower>().transpose().solveInPlace(rv_.head(k_));
        wv_ = double(sign) * M_.col(p);
        for (Eigen::Index j = 0; j < k_; ++j) {
          const auto sj = static_cast<std::size_t>(j);
          wv_.noalias() -= (rv_(j) * double(w_sign_[sj])) * M_.col(w_row_[sj]);
        }
        const double ww = wv_.squaredNorm(), mm = M_.col(p).squaredNorm();
        const bool dependent = k_ >= n_ || !(ww > dependence_tol_ * mm);
        double t1 = inf_;
        Eigen::Index jb = -1;
        for (Eigen::Index j = 0; j < k_; ++j)
          if (!w_eq_[static_cast<std::size_t>(j)] && rv_(j) > 0.0 && lambda_(j) / rv_(j) < t1) {
            t1 = lambda_(j) / rv_(j);
            jb = j;
          }
        const double t2 = dependent ? inf_ : -s_p / ww;
        const double t = std::min(t1, t2);
        if (!(t < inf_)) return primal_certificate(p, sign, iterations);
        if (!dependent) {
          zv_ = wv_;
          llt_P_.matrixU().solveInPlace(zv_);
          xa_.noalias() += t * zv_;
          s_p += t * ww;
        }
        lambda_.head(k_).noalias() -= t * rv_.head(k_);
        lam_p += t;
        if (!dependent && t2 <= t1) {
          append(p, sign, ww, lam_p);
          break;
        }
        if (!drop(jb)) return false;
      }
    }
    active_set_point();
    res_.iterations = iterations;
    res_.status = QpStatus::solved;
    return true;
  }

  // x and y (y_i = −sign λ on the working set) of the current active-set iterate, into res_.
  void active_set_point() {
    res_.x = xa_;
    res_.y.setZero();
    for (Eigen::Index j = 0; j < k_; ++j) {
      const auto sj = static_cast<std::size_t>(j);
      res_.y(w_row_[sj]) = -double(w_sign_[sj]) * lambda_(j);
    }
  }

  // n_p = Σ r_j n_j with r_j ≤ 0 on inequalities: μ = (1 at p, −r on W) is a Farkas certificate.
  bool primal_certificate(Eigen::Index p, int sign, int iterations) {
    res_.y.setZero();
    res_.y(p) = -double(sign);
    for (Eigen::Index j = 0; j < k_; ++j) {
      const auto sj = static_cast<std::size_t>(j);
      res_.y(w_row_[sj]) += double(w_sign_[sj]) * rv_(j);
    }
    res_.y /= norm_inf(res_.y);
    res_.x = xa_;
    res_.iterations = iterations;
    if (!certificate_holds(res_.y)) return false;
    res_.status = QpStatus::primal_infeasible;
    return true;
  }

  // ‖Aᵀy‖∞ ≤ ε ‖A‖ and uᵀy₊ + lᵀy₋ < 0 (with ‖y‖∞ = 1).
  bool certificate_holds(const Vector& y) {
    tmp_n_.noalias() = A_.transpose() * y;
    double support = 0.0;
    for (Eigen::Index i = 0; i < m_; ++i) {
      if (y(i) > 0.0) support += u_(i) * y(i);
      if (y(i) < 0.0) support += l_(i) * y(i);
    }
    const double anorm = std::max(A_.cwiseAbs().maxCoeff(), 1e-300);
    return std::isfinite(support) && support < 0.0 &&
           norm_inf(tmp_n_) <= 1e-6 * anorm * std::max(1.0, std::abs(support));
  }

  // ---- ADMM --------------------------------------------------------------------------------------

  void admm_rho_vector(Vector& rho_vec, double rho) const {
    rho_vec.resize(m_);
    for (Eigen::Index i = 0; i < m_; ++i) {
      if (l_(i) == -inf_ && u_(i) == inf_)
        rho_vec(i) = 1e-6;
      else if (is_eq(i))
        rho_vec(i) = 1e3 * rho;
      else
        rho_vec(i) = rho;
    }
  }

  // Ruiz equilibration of [P Aᵀ; A 0] (D, E) and cost scaling c (OSQP, §5.1).
  void admm_scale() {
    D_ = Vector::Ones(n_);
    E_ = Vector::Ones(m_);
    Ps_ = P_;
    As_ = A_;
    auto clampd = [](double v) { return v < 1e-4 ? 1.0 : std::clamp(1.0 / std::sqrt(v), 1e-4, 1e4); };
    Vector d(n_), e(m_);
    for (int it = 0; it < settings_.scaling_iterations; ++it) {
      for (Eigen::Index j = 0; j < n_; ++j) {
        double v = Ps_.col(j).cwiseAbs().maxCoeff();
        if (m_ > 0) v = std::max(v, As_.col(j).cwiseAbs().maxCoeff());
        d(j) = clampd(v);
      }
      for (Eigen::Index i = 0; i < m_; ++i) e(i) = clampd(As_.row(i).cwiseAbs().maxCoeff());
      Ps_ = d.asDiagonal() * Ps_ * d.asDiagonal();
      As_ = e.asDiagonal() * As_ * d.asDiagonal();
      D_.array() *= d.array();
      E_.array() *= e.array();
    }
    double pmean = 0.0;
    for (Eigen::Index j = 0; j < n_; ++j) pmean += Ps_.col(j).cwiseAbs().maxCoeff();
    pmean /= double(n_);
    const double qn = (D_.array() * q_.array()).abs().maxCoeff();
    const double cn = std::max(pmean, qn);
    c_ = cn < 1e-4 ? 1.0 : std::clamp(1.0 / cn, 1e-4, 1e4);
    Ps_ *= c_;
  }

  bool admm_factor() {
    K_ = Ps_;
    K_.diagonal().array() += settings_.sigma;
    // Preallocated: refactorising in the loop does not allocate. The transpose is stored so that the
    // product is column-major by column-major, the one matrix product the callers compile as well.
    As_rho_ = rho_vec_.cwiseSqrt().asDiagonal() * As_;
    As_rho_t_ = As_rho_.transpose();
    K_.noalias() += As_rho_t_ * As_rho_;
    llt_K_.compute(K_);
    return llt_K_.info() == Eigen::Success;
  }

  void solve_admm() {
    res_.method = QpMethod::admm;
    res_.polished = false;
    Vector& rho_now = rho_now_;
    admm_rho_vector(rho_now, rho_);
    if (!admm_ready_) {
      admm_scale();
      rho_ = settings_.rho;
      admm_rho_vector(rho_vec_, rho_);
      if (!admm_factor()) {
        res_.status = QpStatus::non_convex;
        res_.x.setZero();
        res_.y.setZero();
        res_.iterations = 0;
        return;
      }
      admm_ready_ = true;
    } else if (rho_now != rho_vec_) {  // a row changed between equality and inequality
      rho_vec_ = rho_now;
      if (!admm_factor()) {
        res_.status = QpStatus::non_convex;
        return;
      }
    }
    Vector &qs = qs_, &ls = ls_, &us = us_;
    qs = c_ * D_.cwiseProduct(q_);
    ls = E_.cwiseProduct(l_);
    us = E_.cwiseProduct(u_);
    if (has_warm_) {
      xs_ = warm_x_.cwiseQuotient(D_);
      zs_.noalias() = As_ * xs_;
      zs_ = zs_.cwiseMax(ls).cwiseMin(us);
      ys_ = c_ * warm_y_.cwiseQuotient(E_);
    } else {
      xs_.setZero();
      zs_.setZero();
      zs_ = zs_.cwiseMax(ls).cwiseMin(us);
      ys_.setZero();
    }
    int it = 1;
    double eps_factor = 1.0;  // tightened by 1e-2 when polishing fails, up to twice
    const QpStatus status = admm_iterate(it, eps_factor);
    res_.iterations = std::min(it, settings_.max_iterations);
    res_.status = status;
    if (status == QpStatus::primal_infeasible) {
      res_.x = D_.cwiseProduct(xs_);
      res_.y = (ys_ - y_prev_).cwiseProduct(E_) / c_;
      project_certificate(res_.y);
      res_.y /= std::max(norm_inf(res_.y), 1e-300);
      return;
    }
    if (status == QpStatus::dual_infeasible) {
      res_.x = D_.cwiseProduct(xs_ - x_prev_);
      res_.x /= std::max(norm_inf(res_.x), 1e-300);
      res_.y.setZero();
      return;
    }
    res_.x = D_.cwiseProduct(xs_);
    res_.y = ys_.cwiseProduct(E_) / c_;
    if (status == QpStatus::non_convex) return;
    if (settings_.polish) {
      tmp_m_ = zs_.cwiseQuotient(E_);  // unscaled z
      polish();
      // The active set was not identified: iterate on to a tighter tolerance and polish again.
      while (!res_.polished && status == QpStatus::solved && eps_factor > 1e-4 &&
             it < settings_.max_iterations) {
        eps_factor *= 1e-2;
        ++it;
        const QpStatus retry = admm_iterate(it, eps_factor);
        res_.iterations = std::min(it, settings_.max_iterations);
        // The looser tolerance was met before: still `solved`, with the point that met it (the later
        // iterates passed no test, and ADMM residuals are not monotone).
        if (retry != QpStatus::solved) break;
        res_.x = D_.cwiseProduct(xs_);
        res_.y = ys_.cwiseProduct(E_) / c_;
        tmp_m_ = zs_.cwiseQuotient(E_);
        polish();
      }
    }
  }

  // ADMM iterations from the current state until the tolerances (times eps_factor) hold, an
  // infeasibility test succeeds, or the limit; `it` is the running iteration count.
  QpStatus admm_iterate(int& it, double eps_factor) {
    const Vector &qs = qs_, &ls = ls_, &us = us_;
    const double alpha = settings_.alpha, sigma = settings_.sigma;
    QpStatus status = QpStatus::no_convergence;
    for (; it <= settings_.max_iterations; ++it) {
      x_prev_ = xs_;
      y_prev_ = ys_;
      tmp_m_ = rho_vec_.cwiseProduct(zs_) - ys_;
      rhs_.noalias() = As_.transpose() * tmp_m_;
      rhs_ += sigma * xs_ - qs;
      xt_ = rhs_;
      llt_K_.solveInPlace(xt_);
      zt_.noalias() = As_ * xt_;
      xs_ = alpha * xt_ + (1.0 - alpha) * xs_;
      tmp_m_ = alpha * zt_ + (1.0 - alpha) * zs_;  // relaxed z̃
      zs_ = (tmp_m_ + ys_.cwiseQuotient(rho_vec_)).cwiseMax(ls).cwiseMin(us);
      ys_ += rho_vec_.cwiseProduct(tmp_m_ - zs_);
      if (it % settings_.check_interval != 0 && it != settings_.max_iterations) continue;

      // Residuals of the unscaled problem.
      tmp_m_.noalias() = As_ * xs_;  // scaled Ax
      const double ax_n = norm_inf(tmp_m_.cwiseQuotient(E_)), z_n = norm_inf(zs_.cwiseQuotient(E_));
      const double r_prim = norm_inf((tmp_m_ - zs_).cwiseQuotient(E_));
      const double r_prim_s = norm_inf(tmp_m_ - zs_), prim_ref_s = std::max(norm_inf(tmp_m_), norm_inf(zs_));
      tmp_n_.noalias() = Ps_ * xs_;
      rhs_.noalias() = As_.transpose() * ys_;
      const double px_n = norm_inf(tmp_n_.cwiseQuotient(D_)) / c_,
                   aty_n = norm_inf(rhs_.cwiseQuotient(D_)) / c_;
      const double q_n = norm_inf(q_);
      const double dual_ref_s = std::max({norm_inf(tmp_n_), norm_inf(rhs_), norm_inf(qs)});
      tmp_n_ += rhs_ + qs;
      const double r_dual = norm_inf(tmp_n_.cwiseQuotient(D_)) / c_;
      const double r_dual_s = norm_inf(tmp_n_);
      const double eps_prim = eps_factor * (settings_.eps_abs + settings_.eps_rel * std::max(ax_n, z_n));
      const double eps_dual =
          eps_factor * (settings_.eps_abs + settings_.eps_rel * std::max({px_n, aty_n, q_n}));
      if (r_prim <= eps_prim && r_dual <= eps_dual) {
        status = QpStatus::solved;
        break;
      }
      if (admm_primal_infeasible(ls, us)) {
        status = QpStatus::primal_infeasible;
        break;
      }
      if (admm_dual_infeasible(qs, ls, us)) {
        status = QpStatus::dual_infeasible;
        break;
      }
      if (settings_.adaptive_rho && it % (5 * settings_.check_interval) == 0 && r_dual_s > 0.0 &&
          prim_ref_s > 0.0 && dual_ref_s > 0.0) {
        const double ratio = (r_prim_s / prim_ref_s) / (r_dual_s / dual_ref_s);
        const double rho_new = std::clamp(rho_ * std::sqrt(ratio), 1e-6, 1e6);
        if (rho_new > 5.0 * rho_ || rho_new < 0.2 * rho_) {
          rho_ = rho_new;
          admm_rho_vector(rho_vec_, rho_);
          if (!admm_factor()) {
            status = QpStatus::non_convex;
            break;
          }
        }
      }
    }
    return status;
  }

  // Zero the components of a primal-infeasibility certificate that infinite bounds forbid.
  void project_certificate(Vector& y) const {
    for (Eigen::Index i = 0; i < m_; ++i) {
      if (u_(i) == inf_) y(i) = std::min(y(i), 0.0);
      if (l_(i) == -inf_) y(i) = std::max(y(i), 0.0);
    }
  }

  // OSQP (§3.4): δy with ‖Aᵀδy‖∞ ≤ ε‖δy‖∞ and uᵀδy₊ + lᵀδy₋ ≤ −ε‖δy‖∞ (unscaled).
  bool admm_primal_infeasible(const Vector& ls, const Vector& us) {
    if (m_ == 0) return false;
    tmp_m_ = ys_ - y_prev_;  // scaled δȳ; unscaled δy = E δȳ / c
    for (Eigen::Index i = 0; i < m_; ++i) {
      if (us(i) == inf_) tmp_m_(i) = std::min(tmp_m_(i), 0.0);
      if (ls(i) == -inf_) tmp_m_(i) = std::max(tmp_m_(i), 0.0);
    }
    const double dy_n = norm_inf(tmp_m_.cwiseProduct(E_)) / c_;
    if (!(dy_n > 1e-30)) return false;
    const double eps = settings_.eps_primal_infeasible * dy_n;
    double support = 0.0;
    for (Eigen::Index i = 0; i < m_; ++i) {  // uᵀδy = ūᵀδȳ / c
      if (tmp_m_(i) > 0.0) support += us(i) * tmp_m_(i);
      if (tmp_m_(i) < 0.0) support += ls(i) * tmp_m_(i);
    }
    support /= c_;
    if (!(support < -eps)) return false;
    tmp_n_.noalias() = As_.transpose() * tmp_m_;  // Aᵀδy = D⁻¹ Āᵀ δȳ / c
    return norm_inf(tmp_n_.cwiseQuotient(D_)) / c_ <= eps;
  }

  // OSQP (§3.4): δx with ‖Pδx‖∞ ≤ ε‖δx‖∞, qᵀδx ≤ −ε‖δx‖∞, Aδx in the recession cone of [l, u].
  bool admm_dual_infeasible(const Vector& qs, const Vector& ls, const Vector& us) {
    rhs_ = xs_ - x_prev_;  // scaled δx̄; unscaled δx = D δx̄
    const double dx_n = norm_inf(rhs_.cwiseProduct(D_));
    if (!(dx_n > 1e-30)) return false;
    const double eps = settings_.eps_dual_infeasible * dx_n;
    if (!(qs.dot(rhs_) / c_ < -eps)) return false;
    tmp_n_.noalias() = Ps_ * rhs_;
    if (norm_inf(tmp_n_.cwiseQuotient(D_)) / c_ > eps) return false;
    tmp_m_.noalias() = As_ * rhs_;
    for (Eigen::Index i = 0; i < m_; ++i) {
      const double adx = tmp_m_(i) / E_(i);
      if (us(i) < inf_ && adx > eps) return false;
      if (ls(i) > -inf_ && adx < -eps) return false;
    }
    return true;
  }

  // Polishing (OSQP §4.2) with primal-dual active-set corrections: solve the KKT system of the guessed
  // active set, regularised by δ and refined against the exact one; if a constraint is violated or a
  // multiplier has the wrong sign, correct the set and repeat. tmp_m_ holds z (unscaled).
  void polish() {
    constexpr double delta = 1e-7;
    constexpr int max_passes = 8;
    std::vector<int>& side = polish_side_;  // 0 inactive, +1 lower, -1 upper (as in the active set)
    side.assign(static_cast<std::size_t>(m_), 0);
    for (Eigen::Index i = 0; i < m_; ++i) {
      const auto si = static_cast<std::size_t>(i);
      if (is_eq(i))
        side[si] = 1;
      else if (l_(i) > -inf_ && tmp_m_(i) - l_(i) < -res_.y(i))
        side[si] = 1;
      else if (u_(i) < inf_ && u_(i) - tmp_m_(i) < res_.y(i))
        side[si] = -1;
    }
    if (polish_K_.rows() != n_ + m_) {
      polish_K_.resize(n_ + m_, n_ + m_);
      polish_K0_.resize(n_ + m_, n_ + m_);
      polish_rhs_.resize(n_ + m_);
      polish_sol_.resize(n_ + m_);
      polish_res_.resize(n_ + m_);
      polish_rows_.resize(static_cast<std::size_t>(m_));
      polish_y_.resize(m_);
    }
    const double tol = 1e-9;
    for (int pass = 0; pass < max_passes; ++pass) {
      Eigen::Index k = 0;
      for (Eigen::Index i = 0; i < m_; ++i)
        if (side[static_cast<std::size_t>(i)] != 0)
          polish_rows_[static_cast<std::size_t>(k++)] = static_cast<int>(i);
      const Eigen::Index s = n_ + k;
      auto K0 = polish_K0_.topLeftCorner(s, s);
      K0.topLeftCorner(n_, n_) = P_;
      for (Eigen::Index j = 0; j < k; ++j) {
        const Eigen::Index i = polish_rows_[static_cast<std::size_t>(j)];
        K0.row(n_ + j).head(n_) = A_.row(i);
        K0.col(n_ + j).head(n_) = A_.row(i).transpose();
        polish_rhs_(n_ + j) = side[static_cast<std::size_t>(i)] > 0 ? l_(i) : u_(i);
      }
      K0.bottomRightCorner(k, k).setZero();
      polish_rhs_.head(n_) = -q_;
      polish_K_.topLeftCorner(s, s) = K0;
      polish_K_.topLeftCorner(n_, n_).diagonal().array() += delta;
      for (Eigen::Index j = 0; j < k; ++j) polish_K_(n_ + j, n_ + j) = -delta;
      if (!detail::ldlt_in_place(polish_K_, s)) return;
      auto sol = polish_sol_.head(s);
      sol = polish_rhs_.head(s);
      detail::ldlt_solve_in_place(polish_K_, s, sol);
      for (int r = 0; r < settings_.polish_refinements; ++r) {
        auto resid = polish_res_.head(s);
        resid = polish_rhs_.head(s);
        resid.noalias() -= K0 * sol;  // K0 is stored in full
        detail::ldlt_solve_in_place(polish_K_, s, resid);
        sol += resid;
      }
      if (!sol.allFinite()) return;
      // Check primal feasibility and multiplier signs; correct the set (primal-dual active set).
      polish_y_.setZero();
      for (Eigen::Index j = 0; j < k; ++j) polish_y_(polish_rows_[static_cast<std::size_t>(j)]) = sol(n_ + j);
      sv_.noalias() = A_ * sol.head(n_);
      bool ok = true;
      for (Eigen::Index i = 0; i < m_; ++i) {
        const auto si = static_cast<std::size_t>(i);
        if (is_eq(i)) continue;
        const double yi = polish_y_(i);
        const double scale = tol * std::max(1.0, norm_inf(polish_y_));
        if (side[si] == 1 && yi > scale) {
          side[si] = 0;
          ok = false;
        } else if (side[si] == -1 && yi < -scale) {
          side[si] = 0;
          ok = false;
        } else if (side[si] == 0 && sv_(i) < l_(i) - tol * std::max(1.0, std::abs(l_(i)))) {
          side[si] = 1;
          ok = false;
        } else if (side[si] == 0 && sv_(i) > u_(i) + tol * std::max(1.0, std::abs(u_(i)))) {
          side[si] = -1;
          ok = false;
        }
      }
      if (ok) {
        res_.x = sol.head(n_);
        res_.y = polish_y_;
        res_.polished = true;
        res_.status = QpStatus::solved;
        return;
      }
    }
  }

  // Residuals, objective, active count; remember the solution for the next warm start.
  void finish() {
    QpResult& r = res_;
    // A solution that is not finite, or whose own check is not (data near the double range, where Px or
    // Ax overflow), is not `solved`: it comes back as `no_convergence`, with +inf for what overflowed.
    if (!r.x.allFinite() || !r.y.allFinite()) {
      if (r.status == QpStatus::solved) r.status = QpStatus::no_convergence;
      if (!r.x.allFinite()) r.x.setZero();
      if (!r.y.allFinite()) r.y.setZero();
    }
    // The active set leaves sv_ = Ax of its final check and a sparse y; otherwise recompute.
    const bool from_active_set = r.method == QpMethod::active_set && r.status == QpStatus::solved;
    if (!from_active_set) sv_.noalias() = A_ * r.x;
    double rp = 0.0;
    for (Eigen::Index i = 0; i < m_; ++i) rp = std::max({rp, l_(i) - sv_(i), sv_(i) - u_(i)});
    if (!sv_.allFinite()) rp = inf_;  // std::max would drop a NaN
    tmp_n_.noalias() = P_ * r.x;
    r.objective = 0.5 * r.x.dot(tmp_n_) + q_.dot(r.x);
    tmp_n_ += q_;
    if (from_active_set) {
      for (Eigen::Index j = 0; j < k_; ++j) {
        const Eigen::Index i = w_row_[static_cast<std::size_t>(j)];
        tmp_n_.noalias() += r.y(i) * A_.row(i).transpose();
      }
    } else {
      tmp_n_.noalias() += A_.transpose() * r.y;
    }
    r.primal_residual = rp;
    r.dual_residual = tmp_n_.allFinite() ? norm_inf(tmp_n_) : inf_;
    r.active_constraints = static_cast<int>((r.y.array() != 0.0).count());
    if (!(std::isfinite(r.primal_residual) && std::isfinite(r.dual_residual) && std::isfinite(r.objective))) {
      if (r.status == QpStatus::solved) r.status = QpStatus::no_convergence;
      if (!std::isfinite(r.primal_residual)) r.primal_residual = inf_;
      if (!std::isfinite(r.dual_residual)) r.dual_residual = inf_;
      if (!std::isfinite(r.objective)) r.objective = inf_;
    }
    if (r.status == QpStatus::primal_infeasible) r.objective = inf_;
    if (r.status == QpStatus::dual_infeasible) r.objective = -inf_;
    if (r.status == QpStatus::solved) {
      warm_x_ = r.x;
      warm_y_ = r.y;
      has_warm_ = true;
    } else {
      has_warm_ = false;
    }
  }

  QpSettings settings_{};
  Eigen::Index n_ = 0, m_ = 0;
  bool setup_done_ = false;
  Matrix P_, A_;
  Vector q_, l_, u_, row_norm_;

  // Active set.
  // Constructed factorised (of a 0x0 matrix): a default LLT leaves its info() uninitialised, and copying
  // a solver whose factorisation never ran would read it (UBSan: invalid enum load).
  Eigen::LLT<Matrix> llt_P_{Matrix()};
  bool p_definite_ = false;
  Matrix M_, G_, R_;
  std::vector<char> m_ready_, w_eq_, in_w_;
  std::vector<int> w_row_, w_sign_;
  Eigen::Index k_ = 0;
  Vector lambda_, gv_, hv_, rv_, cv_, wv_, zv_, xa_, sv_;

  // ADMM.
  bool admm_ready_ = false;
  double rho_ = 0.1, c_ = 1.0;
  Vector D_, E_, rho_vec_, rho_now_, qs_, ls_, us_;
  Matrix Ps_, As_, As_rho_, As_rho_t_, K_;
  Eigen::LLT<Matrix> llt_K_{Matrix()};  // as llt_P_
  Vector xs_, zs_, ys_, x_prev_, y_prev_, xt_, zt_, rhs_, tmp_m_, tmp_n_;
  Matrix polish_K_, polish_K0_;
  Vector polish_rhs_, polish_sol_, polish_res_, polish_y_;
  std::vector<int> polish_rows_, polish_side_;

  // Warm start (unscaled) and result.
  Vector warm_x_, warm_y_;
  bool has_warm_ = false;
  QpResult res_;
};

/// The QP solver (see `BasicQpSolver`).
using QpSolver = BasicQpSolver<>;

/// One-shot convenience: sets up a `QpSolver` and solves. Arguments as in `QpSolver::setup`.
/// \throws ctrlkit::invalid_argument as `QpSolver::setup`.
template <class CompiledOnUse = void>
[[nodiscard]] QpResult solve_qp(Eigen::Ref<const Eigen::MatrixXd> P, Eigen::Ref<const Eigen::VectorXd> q,
                                Eigen::Ref<const Eigen::MatrixXd> A, Eigen::Ref<const Eigen::VectorXd> l,
                                Eigen::Ref<const Eigen::VectorXd> u, const QpSettings& settings = {}) {
  BasicQpSolver<CompiledOnUse> solver;
  solver.setup(P, q, A, l, u, settings);
  return solver.solve();
}

}  // namespace ctrlkit::optimization
