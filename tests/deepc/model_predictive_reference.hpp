// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The independent reference of the DeePC tests: a discrete LTI system x⁺ = Ax + Bu, y = Cx + Du, its
// simulation, the state consistent with an initial trajectory (u_ini, y_ini), and a condensed
// model-based predictive controller on the true model (the QP in U = (u_0..u_{N−1}) solved by QpSolver).

#include <random>

#include <Eigen/Core>
#include <Eigen/QR>

#include <ctrlkit/optimization/qp_solver.hpp>

namespace ctrlkit::test_deepc {

struct Lti {
  Eigen::MatrixXd A, B, C, D;
  [[nodiscard]] Eigen::Index n() const { return A.rows(); }
  [[nodiscard]] Eigen::Index m() const { return B.cols(); }
  [[nodiscard]] Eigen::Index p() const { return C.rows(); }
};

// Two inputs, two outputs, four states; eigenvalues 0.9 ± 0.2i, 0.7, 0.5; observable with lag 2.
inline Lti test_system() {
  Lti s;
  s.A.resize(4, 4);
  s.A << 0.9, 0.2, 0.0, 0.0, -0.2, 0.9, 0.0, 0.0, 0.0, 0.0, 0.7, 0.3, 0.0, 0.0, 0.0, 0.5;
  s.B.resize(4, 2);
  s.B << 1.0, 0.0, 0.0, 0.5, 0.3, 1.0, 0.5, -0.4;
  s.C.resize(2, 4);
  s.C << 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.5;
  s.D = Eigen::MatrixXd::Zero(2, 2);
  return s;
}

// y_k = C x_k + D u_k, x_{k+1} = A x_k + B u_k for the rows u_k of u (T x m); returns y (T x p), x updated.
inline Eigen::MatrixXd simulate(const Lti& s, Eigen::VectorXd& x, const Eigen::MatrixXd& u) {
  Eigen::MatrixXd y(u.rows(), s.p());
  for (Eigen::Index k = 0; k < u.rows(); ++k) {
    const Eigen::VectorXd uk = u.row(k).transpose();
    y.row(k) = (s.C * x + s.D * uk).transpose();
    x = s.A * x + s.B * uk;
  }
  return y;
}

inline Eigen::MatrixXd uniform_inputs(Eigen::Index T, Eigen::Index m, std::uint64_t seed,
                                      double amplitude = 1.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> dist(-amplitude, amplitude);
  Eigen::MatrixXd u(T, m);
  for (Eigen::Index k = 0; k < T; ++k)
    for (Eigen::Index j = 0; j < m; ++j) u(k, j) = dist(rng);
  return u;
}

// Stacked samples (row-major) of a T x d signal: [s_0; s_1; ...].
inline Eigen::VectorXd stack(const Eigen::MatrixXd& s) {
  Eigen::VectorXd v(s.size());
  for (Eigen::Index k = 0; k < s.rows(); ++k) v.segment(k * s.cols(), s.cols()) = s.row(k).transpose();
  return v;
}

// The state at the end of an initial trajectory: y_ini = O x_0 + T u_ini fixes x_0 (O has full column
// rank for T_ini >= lag), then x_{T_ini} = A^{T_ini} x_0 + Σ A^{T_ini−1−j} B u_j.
inline Eigen::VectorXd state_after(const Lti& s, const Eigen::VectorXd& u_ini, const Eigen::VectorXd& y_ini) {
  const Eigen::Index m = s.m(), p = s.p(), n = s.n(), T = u_ini.size() / m;
  Eigen::MatrixXd O(T * p, n);
  Eigen::VectorXd rhs = y_ini;
  Eigen::MatrixXd Ak = Eigen::MatrixXd::Identity(n, n);
  for (Eigen::Index k = 0; k < T; ++k) {
    O.middleRows(k * p, p) = s.C * Ak;
    Ak = s.A * Ak;
  }
  for (Eigen::Index k = 0; k < T; ++k) {  // subtract the forced response
    Eigen::VectorXd xf = Eigen::VectorXd::Zero(n);
    for (Eigen::Index j = 0; j < k; ++j) xf = s.A * xf + s.B * u_ini.segment(j * m, m);
    rhs.segment(k * p, p) -= s.C * xf + s.D * u_ini.segment(k * m, m);
  }
  Eigen::VectorXd x = O.colPivHouseholderQr().solve(rhs);
  for (Eigen::Index j = 0; j < T; ++j) x = s.A * x + s.B * u_ini.segment(j * m, m);
  return x;
}

// Condensed predictive controller on a model: Y = O_N x + T_N U, cost ‖Y − r‖²_Q̄ + ‖U‖²_R̄, box bounds
// on every u_k and y_k (hard). P = 2(T_NᵀQ̄T_N + R̄), q = 2 T_NᵀQ̄(O_N x − r).
class ModelPredictive {
 public:
  ModelPredictive(const Lti& s, Eigen::Index N, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                  const Eigen::VectorXd& umin, const Eigen::VectorXd& umax, const Eigen::VectorXd& ymin,
                  const Eigen::VectorXd& ymax)
      : m_(s.m()), p_(s.p()), N_(N) {
    const Eigen::Index n = s.n(), m = m_, p = p_;
    O_.resize(N * p, n);
    Tn_ = Eigen::MatrixXd::Zero(N * p, N * m);
    Eigen::MatrixXd Ak = Eigen::MatrixXd::Identity(n, n);
    for (Eigen::Index k = 0; k < N; ++k) {
      O_.middleRows(k * p, p) = s.C * Ak;
      Ak = s.A * Ak;
    }
    for (Eigen::Index k = 0; k < N; ++k) {  // block (k, j) = C A^(k−1−j) B for j < k, D for j = k
      Tn_.block(k * p, k * m, p, m) = s.D;
      for (Eigen::Index j = 0; j < k; ++j) Tn_.block(k * p, j * m, p, m) = s.C * power(s.A, k - 1 - j) * s.B;
    }
    Qbar_ = Eigen::MatrixXd::Zero(N * p, N * p);
    Eigen::MatrixXd Rbar = Eigen::MatrixXd::Zero(N * m, N * m);
    for (Eigen::Index k = 0; k < N; ++k) {
      Qbar_.block(k * p, k * p, p, p) = Q;
      Rbar.block(k * m, k * m, m, m) = R;
    }
    Eigen::MatrixXd P = 2.0 * (Tn_.transpose() * Qbar_ * Tn_ + Rbar);
    P = 0.5 * (P + P.transpose()).eval();
    A_.resize(N * (m + p), N * m);
    A_ << Eigen::MatrixXd::Identity(N * m, N * m), Tn_;
    l_.resize(N * (m + p));
    u_.resize(N * (m + p));
    ylo_ = ymin.replicate(N, 1);
    yhi_ = ymax.replicate(N, 1);
    l_.head(N * m) = umin.replicate(N, 1);
    u_.head(N * m) = umax.replicate(N, 1);
    l_.tail(N * p) = ylo_;
    u_.tail(N * p) = yhi_;
    optimization::QpSettings set;
    set.method = optimization::QpMethod::active_set;
    solver_.setup(P, Eigen::VectorXd::Zero(N * m), A_, l_, u_, set);
  }

  // The optimal U for the state x and the stacked reference r (N p); status in `status()`.
  Eigen::VectorXd plan(const Eigen::VectorXd& x, const Eigen::VectorXd& r) {
    const Eigen::VectorXd free = O_ * x;
    solver_.update_q(2.0 * Tn_.transpose() * Qbar_ * (free - r));
    l_.tail(N_ * p_) = ylo_ - free;
    u_.tail(N_ * p_) = yhi_ - free;
    solver_.update_bounds(l_, u_);
    const optimization::QpResult& res = solver_.solve();
    status_ = res.status;
    return res.x;
  }
  [[nodiscard]] Eigen::VectorXd predicted_outputs(const Eigen::VectorXd& x, const Eigen::VectorXd& U) const {
    return O_ * x + Tn_ * U;
  }
  [[nodiscard]] optimization::QpStatus status() const { return status_; }

 private:
  static Eigen::MatrixXd power(const Eigen::MatrixXd& A, Eigen::Index k) {
    Eigen::MatrixXd M = Eigen::MatrixXd::Identity(A.rows(), A.cols());
    for (Eigen::Index i = 0; i < k; ++i) M = A * M;
    return M;
  }
  Eigen::Index m_, p_, N_;
  Eigen::MatrixXd O_, Tn_, Qbar_, A_;
  Eigen::VectorXd l_, u_, ylo_, yhi_;
  optimization::QpSolver solver_;
  optimization::QpStatus status_ = optimization::QpStatus::no_convergence;
};

}  // namespace ctrlkit::test_deepc
