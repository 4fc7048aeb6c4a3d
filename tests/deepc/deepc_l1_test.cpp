// SPDX-License-Identifier: BSD-3-Clause
// ℓ1-regularised Deepc (λ_g‖g‖₁, and λ_y‖σ_y‖₁) against the stored references of tests/data/deepc_l1
// (README there: CVXOPT's interior point on the epigraph form, an exact active-set finish, the KKT
// conditions checked), at default settings; the KKT conditions of the ℓ1 problem recomputed from the
// raw data at the returned point; what a failed first step returns.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/control/deepc.hpp>
#include <optimization/qp_problems.hpp>

namespace {
namespace deepc_l1 {

using ctrlkit::control::Deepc;
using ctrlkit::control::DeepcRegularization;
using ctrlkit::control::DeepcResult;
using ctrlkit::control::DeepcSettings;
using ctrlkit::control::DeepcSlack;
using ctrlkit::optimization::QpStatus;
namespace tq = ctrlkit::test_qp;

// The references are KKT points to ~1e-15 relative (kkt.txt) and unique (reduced Hessian positive
// definite); Deepc's ADMM ends with a polishing KKT solve on the identified active set, so both are exact
// to rounding amplified by the KKT condition number (~1e7, kkt.txt): observed 1e-12 in u.
constexpr double plan_tol = 1e-8;
constexpr double cost_rel_tol = 1e-10;
// Stationarity relative to the largest gradient term; primal feasibility; the subgradient bound |ξ| <= 1.
constexpr double kkt_tol = 1e-9;

struct Instance {
  tq::DeepcData d;  // Up, Yp, Uf, Yf built here from ud, yd (test_qp::block_hankel_rows)
  Eigen::MatrixXd ud, yd;
  DeepcSettings settings;
  Eigen::VectorXd u_plan, y_plan, g, sigma_y;
  double cost = 0.0;
};

// The small instance of gen_reference.py: the first 100 samples, T_ini = 4, N = 10, the first N
// samples of r and of the bounds, λ_g = 1, λ_y = 1000.
Instance small_instance(const std::string& name, DeepcSlack slack) {
  const std::filesystem::path data = std::filesystem::path(CTRLKIT_TEST_DATA_DIR) / "qp" / "deepc";
  const std::filesystem::path ref = std::filesystem::path(CTRLKIT_TEST_DATA_DIR) / "deepc_l1" / name;
  Instance x;
  x.ud = tq::read_matrix(data / "ud.txt").topRows(100);
  x.yd = tq::read_matrix(data / "yd.txt").topRows(100);
  const int t_ini = 4, horizon = 10;
  tq::DeepcData full = tq::load_deepc(data, t_ini, horizon);
  x.d = full;
  const Eigen::MatrixXd Hu = tq::block_hankel_rows(x.ud, t_ini + horizon);
  const Eigen::MatrixXd Hy = tq::block_hankel_rows(x.yd, t_ini + horizon);
  x.d.Up = Hu.topRows(2 * t_ini);
  x.d.Uf = Hu.bottomRows(2 * horizon);
  x.d.Yp = Hy.topRows(2 * t_ini);
  x.d.Yf = Hy.bottomRows(2 * horizon);
  x.d.r = full.r.head(2 * horizon);
  x.d.umin = full.umin.head(2 * horizon);
  x.d.umax = full.umax.head(2 * horizon);
  DeepcSettings& s = x.settings;  // everything else at its default
  s.t_ini = t_ini;
  s.horizon = horizon;
  s.Q = full.Qy;
  s.R = full.Ru;
  s.u_min = full.umin.head(2);
  s.u_max = full.umax.head(2);
  s.regularization = DeepcRegularization::l1;
  s.lambda_g = 1.0;
  s.slack = slack;
  s.lambda_y = 1000.0;
  x.u_plan = tq::read_vector(ref / "u_plan.txt");
  x.y_plan = tq::read_vector(ref / "y_plan.txt");
  x.g = tq::read_vector(ref / "g.txt");
  x.sigma_y = tq::read_vector(ref / "sigma_y.txt");
  x.cost = tq::read_matrix(ref / "cost.txt")(0, 0);
  return x;
}

// The subgradient condition of λ‖z‖₁ at z with subgradient ξ: ξ = sign(z) on the support (violation
// weighted by `weight`), |ξ| ≤ 1 off it. Returns the largest violation.
double l1_subgradient_violation(const Eigen::VectorXd& z, const Eigen::VectorXd& xi, double weight) {
  double v = 0.0;
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    if (std::abs(z(i)) > 1e-10)
      v = std::max(v, std::abs(xi(i) - (z(i) > 0 ? 1.0 : -1.0)) * weight);
    else
      v = std::max(v, std::abs(xi(i)) - 1.0);
  }
  return v;
}

// KKT conditions of  min ‖Yf g − r‖²_Q̄ + ‖Uf g‖²_R̄ + λ_g‖g‖₁ + λ_y‖σ‖₁  s.t.  Up g = u_ini,
// Yp g − σ = y_ini, u_min ≤ Uf g ≤ u_max  at the returned (g, σ), recomputed from the Hankel blocks. The
// multipliers are the QP solver's (rows: Up, Yp, then the input bounds; y_i > 0 at an upper bound), the
// subgradients ξ (of ‖g‖₁) and ζ (of ‖σ‖₁) follow from stationarity and must lie in [−1, 1], equal to
// sign(·) on the support. Returns the largest violation, relative where stated.
double kkt_violation(const Instance& x, const Deepc& deepc, const DeepcResult& res) {
  const tq::DeepcData& d = x.d;
  const Eigen::Index N = x.settings.horizon, mu_rows = d.Up.rows(), ns = d.Yp.rows(), nb = d.Uf.rows();
  Eigen::MatrixXd Qbar = Eigen::MatrixXd::Zero(2 * N, 2 * N), Rbar = Eigen::MatrixXd::Zero(2 * N, 2 * N);
  for (Eigen::Index k = 0; k < N; ++k) {
    Qbar.block(2 * k, 2 * k, 2, 2) = d.Qy;
    Rbar.block(2 * k, 2 * k, 2, 2) = d.Ru;
  }
  const Eigen::VectorXd& g = res.g;
  const Eigen::VectorXd u = d.Uf * g, y = d.Yf * g;
  const Eigen::VectorXd& yq = deepc.solver().result().y;
  const Eigen::VectorXd nu1 = yq.head(mu_rows), nu2 = yq.segment(mu_rows, ns),
                        mu = yq.segment(mu_rows + ns, nb);
  const Eigen::VectorXd grad_f =
      2.0 * (d.Yf.transpose() * (Qbar * (y - d.r)) + d.Uf.transpose() * (Rbar * u));
  const Eigen::VectorXd lag =
      grad_f + d.Up.transpose() * nu1 + d.Yp.transpose() * nu2 + d.Uf.transpose() * mu;
  const double scale =
      std::max({1.0, grad_f.lpNorm<Eigen::Infinity>(), (d.Yp.transpose() * nu2).lpNorm<Eigen::Infinity>()});
  double v = 0.0;
  const double lg = x.settings.lambda_g, ly = x.settings.lambda_y;
  v = std::max(v, l1_subgradient_violation(g, -lag / lg, lg / scale));  // lag + λ_g ξ = 0
  if (x.settings.slack == DeepcSlack::l1) {
    v = std::max(v, l1_subgradient_violation(res.sigma_y, nu2 / ly, ly / scale));  // −ν2 + λ_y ζ = 0
  } else {                                                                         // 2 λ_y σ − ν2 = 0
    v = std::max(v, (2.0 * ly * res.sigma_y - nu2).lpNorm<Eigen::Infinity>() / scale);
  }
  v = std::max(v, (d.Up * g - d.uini).lpNorm<Eigen::Infinity>());
  v = std::max(v, (d.Yp * g - res.sigma_y - d.yini).lpNorm<Eigen::Infinity>());
  for (Eigen::Index i = 0; i < nb; ++i) {
    v = std::max({v, u(i) - d.umax(i), d.umin(i) - u(i)});
    // Multiplier signs and complementarity: μ_i > 0 only at the upper bound, < 0 only at the lower one.
    if (mu(i) > 0) v = std::max(v, mu(i) * (d.umax(i) - u(i)) / scale);
    if (mu(i) < 0) v = std::max(v, -mu(i) * (u(i) - d.umin(i)) / scale);
  }
  return v;
}

void expect_reference(const Instance& x, const Deepc& deepc, const DeepcResult& res) {
  ASSERT_EQ(res.status, QpStatus::solved);
  EXPECT_FALSE(res.fallback);
  EXPECT_LT((res.u_plan - x.u_plan).lpNorm<Eigen::Infinity>(), plan_tol);
  EXPECT_LT((res.y_plan - x.y_plan).lpNorm<Eigen::Infinity>(), plan_tol);
  EXPECT_LT((res.g - x.g).lpNorm<Eigen::Infinity>(), plan_tol);  // g is unique (kkt.txt)
  EXPECT_LT((res.sigma_y - x.sigma_y).lpNorm<Eigen::Infinity>(), plan_tol);
  EXPECT_NEAR(res.cost, x.cost, cost_rel_tol * std::abs(x.cost));
  EXPECT_NEAR(res.g_norm, x.g.lpNorm<1>(), plan_tol * double(x.g.size()));
  EXPECT_LT(kkt_violation(x, deepc, res), kkt_tol);
}

TEST(DeepcL1, RegularizedGMatchesTheStoredReferenceAndSatisfiesKkt) {
  const Instance x = small_instance("small_l1g_l2slack", DeepcSlack::l2_squared);
  ASSERT_EQ(x.u_plan.size(), 20);
  Deepc deepc(x.ud, x.yd, x.settings);
  const DeepcResult& res = deepc.step(x.d.uini, x.d.yini, x.d.r);
  expect_reference(x, deepc, res);
}

TEST(DeepcL1, RegularizedGAndSlackMatchTheStoredReferenceAndSatisfyKkt) {
  const Instance x = small_instance("small_l1g_l1slack", DeepcSlack::l1);
  ASSERT_EQ(x.u_plan.size(), 20);
  Deepc deepc(x.ud, x.yd, x.settings);
  const DeepcResult& res = deepc.step(x.d.uini, x.d.yini, x.d.r);
  expect_reference(x, deepc, res);
  EXPECT_NEAR(res.slack_norm, x.sigma_y.lpNorm<1>(), plan_tol);
}

TEST(DeepcL1, FailedFirstStepReturnsTheBoundedZeroPlanAndNoPrediction) {
  // ADMM stopped after 5 iterations, no earlier plan: the bounded input nearest to 0, held over the
  // horizon, no prediction, cost +∞.
  Instance x = small_instance("small_l1g_l2slack", DeepcSlack::l2_squared);
  DeepcSettings s = x.settings;
  s.qp.max_iterations = 5;
  Deepc limited(x.ud, x.yd, s);
  const DeepcResult& first = limited.step(x.d.uini, x.d.yini, x.d.r);
  ASSERT_EQ(first.status, QpStatus::no_convergence);
  EXPECT_TRUE(first.fallback);
  EXPECT_EQ(first.u, Eigen::VectorXd::Zero(2));
  EXPECT_EQ(first.u_plan, Eigen::VectorXd::Zero(first.u_plan.size()));
  EXPECT_EQ(first.g, Eigen::VectorXd::Zero(first.g.size()));
  EXPECT_EQ(first.cost, std::numeric_limits<double>::infinity());

  // After a solved step: Deepc.FallbackUsesTheShiftedLastPlan (deepc_test.cpp).
}

}  // namespace deepc_l1
}  // namespace
