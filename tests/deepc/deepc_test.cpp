// SPDX-License-Identifier: BSD-3-Clause
// Deepc against independent references: a condensed predictive controller on the true model
// (model_predictive_reference.hpp) for noise-free data, the stored DeePC reference problem of
// ../shared/reference/qp (tests/data/qp/deepc, README there), closed-loop costs with noise, and the
// error paths.

#include <cmath>
#include <filesystem>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/control/deepc.hpp>
#include <deepc/model_predictive_reference.hpp>
#include <optimization/qp_problems.hpp>

namespace {

using ctrlkit::control::Deepc;
using ctrlkit::control::DeepcRegularization;
using ctrlkit::control::DeepcSettings;
using ctrlkit::control::DeepcSlack;
using ctrlkit::optimization::QpStatus;
namespace td = ctrlkit::test_deepc;

constexpr double inf = std::numeric_limits<double>::infinity();
// Noise-free DeePC and the true-model controller solve the same QP in two parametrisations; both are
// solved exactly by the active-set method, so they agree to rounding amplified by the conditioning of
// the Hankel row-space basis (observed: ~1e-12); the issue asks for 1e-6.
constexpr double equivalence_tol = 1e-6;
constexpr double constraint_tol = 1e-9;  // active-set bound violation (QpSettings::active_set_tolerance)
constexpr Eigen::Index t_ini = 4, horizon = 10;

DeepcSettings base_settings() {
  DeepcSettings s;
  s.t_ini = t_ini;
  s.horizon = horizon;
  s.Q = Eigen::MatrixXd::Identity(2, 2);
  s.R = 0.1 * Eigen::MatrixXd::Identity(2, 2);
  s.u_min = Eigen::VectorXd::Constant(2, -0.6);
  s.u_max = Eigen::VectorXd::Constant(2, 0.6);
  return s;
}

struct Experiment {
  td::Lti sys = td::test_system();
  Eigen::MatrixXd ud, yd;
};

Experiment experiment(Eigen::Index T = 150, double noise = 0.0, std::uint64_t seed = 1) {
  Experiment e;
  e.ud = td::uniform_inputs(T, 2, seed);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(4);
  e.yd = td::simulate(e.sys, x, e.ud);
  if (noise > 0) {
    std::mt19937_64 rng(seed + 100);
    std::normal_distribution<double> n01(0.0, 1.0);
    for (Eigen::Index i = 0; i < e.yd.size(); ++i) e.yd.data()[i] += noise * n01(rng);
  }
  return e;
}

td::ModelPredictive true_model_controller(const Experiment& e, const DeepcSettings& s) {
  const Eigen::VectorXd ylo = s.y_min.size() ? s.y_min : Eigen::VectorXd::Constant(2, -inf);
  const Eigen::VectorXd yhi = s.y_max.size() ? s.y_max : Eigen::VectorXd::Constant(2, inf);
  return td::ModelPredictive(e.sys, s.horizon, s.Q, s.R, s.u_min, s.u_max, ylo, yhi);
}

// Closed loops of DeePC and of the true-model controller from the same initial trajectory; returns the
// largest differences of the applied inputs and of the outputs, and checks the bounds at every step.
struct LoopComparison {
  double du = 0, dy = 0, dplan = 0, max_u = 0, max_y = -inf;
  int steps_with_active_bounds = 0;
};

LoopComparison compare_closed_loops(const Experiment& e, const DeepcSettings& s, const Eigen::VectorXd& r,
                                    int steps) {
  Deepc deepc(e.ud, e.yd, s);
  td::ModelPredictive mpc = true_model_controller(e, s);
  Eigen::VectorXd x = (Eigen::VectorXd(4) << 1.0, -0.5, 0.3, 0.8).finished();
  const Eigen::MatrixXd uini = td::uniform_inputs(t_ini, 2, 77, 0.5);
  const Eigen::MatrixXd yini = td::simulate(e.sys, x, uini);
  for (Eigen::Index k = 0; k < t_ini; ++k) deepc.observe(uini.row(k).transpose(), yini.row(k).transpose());
  Eigen::VectorXd xm = x;  // the two closed loops start from the same state
  LoopComparison c;
  const Eigen::VectorXd rstack = r.replicate(horizon, 1);
  for (int k = 0; k < steps; ++k) {
    const ctrlkit::control::DeepcResult& res = deepc.step(r);
    EXPECT_EQ(res.status, QpStatus::solved) << "step " << k;
    const Eigen::VectorXd U = mpc.plan(xm, rstack);
    EXPECT_EQ(mpc.status(), QpStatus::solved) << "step " << k;
    c.dplan = std::max(c.dplan, (res.u_plan - U).lpNorm<Eigen::Infinity>());
    c.dplan = std::max(c.dplan, (res.y_plan - mpc.predicted_outputs(xm, U)).lpNorm<Eigen::Infinity>());
    const Eigen::VectorXd ud = res.u, um = U.head(2);
    if ((ud.array().abs() > 0.6 - 1e-9).any()) ++c.steps_with_active_bounds;
    c.du = std::max(c.du, (ud - um).lpNorm<Eigen::Infinity>());
    c.max_u = std::max(c.max_u, ud.lpNorm<Eigen::Infinity>());
    const Eigen::VectorXd yd = e.sys.C * x + e.sys.D * ud, ym = e.sys.C * xm + e.sys.D * um;
    c.dy = std::max(c.dy, (yd - ym).lpNorm<Eigen::Infinity>());
    c.max_y = std::max(c.max_y, yd.maxCoeff());
    deepc.observe(ud, yd);
    x = e.sys.A * x + e.sys.B * ud;
    xm = e.sys.A * xm + e.sys.B * um;
  }
  return c;
}

TEST(Deepc, NoiseFreeFirstPlanEqualsTrueModelPredictiveControl) {
  const Experiment e = experiment();
  const DeepcSettings s = base_settings();
  Deepc deepc(e.ud, e.yd, s);
  EXPECT_EQ(deepc.diagnostics().status, ctrlkit::Status::success);
  EXPECT_TRUE(deepc.diagnostics().persistently_exciting);
  EXPECT_EQ(deepc.diagnostics().hankel_rank, (t_ini + horizon) * 2 + 4);  // L m + n: exact data
  EXPECT_EQ(deepc.diagnostics().state_dim, 4);
  Eigen::VectorXd x = (Eigen::VectorXd(4) << 1.0, -0.5, 0.3, 0.8).finished();
  const Eigen::MatrixXd uini = td::uniform_inputs(t_ini, 2, 5, 0.5);
  const Eigen::MatrixXd yini = td::simulate(e.sys, x, uini);
  const Eigen::VectorXd r = (Eigen::VectorXd(2) << 1.5, -1.0).finished();
  const ctrlkit::control::DeepcResult& res = deepc.step(td::stack(uini), td::stack(yini), r);
  ASSERT_EQ(res.status, QpStatus::solved);
  EXPECT_FALSE(res.fallback);
  td::ModelPredictive mpc = true_model_controller(e, s);
  const Eigen::VectorXd xt = td::state_after(e.sys, td::stack(uini), td::stack(yini));
  EXPECT_LT((xt - x).lpNorm<Eigen::Infinity>(), 1e-10);  // the reference's state estimate is exact
  const Eigen::VectorXd U = mpc.plan(xt, r.replicate(horizon, 1));
  ASSERT_EQ(mpc.status(), QpStatus::solved);
  EXPECT_LT((res.u_plan - U).lpNorm<Eigen::Infinity>(), equivalence_tol);
  EXPECT_LT((res.y_plan - mpc.predicted_outputs(xt, U)).lpNorm<Eigen::Infinity>(), equivalence_tol);
  EXPECT_GT((res.u_plan.array().abs() > 0.6 - 1e-9).count(), 0);  // the input bounds are active
  EXPECT_LE(res.u_plan.lpNorm<Eigen::Infinity>(), 0.6 + constraint_tol);
  // The cost reported is the DeePC objective: recompute it from the plan.
  const Eigen::VectorXd ey = res.y_plan - r.replicate(horizon, 1);
  EXPECT_NEAR(res.cost, ey.squaredNorm() + 0.1 * res.u_plan.squaredNorm(), 1e-9 * res.cost);
}

TEST(Deepc, NoiseFreeClosedLoopEqualsTrueModelPredictiveControl) {
  const Experiment e = experiment();
  const LoopComparison c =
      compare_closed_loops(e, base_settings(), (Eigen::VectorXd(2) << 1.5, -1.0).finished(), 30);
  EXPECT_LT(c.du, equivalence_tol);
  EXPECT_LT(c.dy, equivalence_tol);
  EXPECT_LT(c.dplan, equivalence_tol);
  EXPECT_LE(c.max_u, 0.6 + constraint_tol);  // zero violations of the input bounds
  EXPECT_GT(c.steps_with_active_bounds, 0);
}

TEST(Deepc, NoiseFreeClosedLoopWithHardOutputBoundEqualsTrueModel) {
  const Experiment e = experiment();
  DeepcSettings s = base_settings();
  s.y_max = Eigen::VectorXd::Constant(2, 1.2);  // below the reference 1.5 of y_1: active
  const LoopComparison c = compare_closed_loops(e, s, (Eigen::VectorXd(2) << 1.5, -1.0).finished(), 30);
  EXPECT_LT(c.du, equivalence_tol);
  EXPECT_LT(c.dy, equivalence_tol);
  EXPECT_LT(c.dplan, equivalence_tol);
  EXPECT_LE(c.max_u, 0.6 + constraint_tol);
  EXPECT_LE(c.max_y, 1.2 + 1e-8);
  EXPECT_GT(c.max_y, 1.2 - 1e-6);  // the output bound is reached
}

TEST(Deepc, SoftOutputBoundsWithExactPenaltyEqualHardOnes) {
  const Experiment e = experiment();
  DeepcSettings s = base_settings();
  s.y_max = Eigen::VectorXd::Constant(2, 1.2);
  s.soft_outputs = true;
  s.y_soft_linear = 1e4;  // exceeds the multipliers of the hard problem: the penalty is exact
  const LoopComparison c = compare_closed_loops(e, s, (Eigen::VectorXd(2) << 1.5, -1.0).finished(), 15);
  EXPECT_LT(c.du, equivalence_tol);
  EXPECT_LT(c.dy, equivalence_tol);
  EXPECT_LE(c.max_y, 1.2 + 1e-8);
}

TEST(Deepc, L1SlackWithLargeWeightIsExactOnNoiseFreeData) {
  // ‖σ_y‖₁ is an exact penalty: with λ_y above the multipliers of Y_p g = y_ini, σ_y = 0 and the plan is
  // the hard one (solved by ADMM with polishing: P is singular in σ±).
  const Experiment e = experiment();
  DeepcSettings s = base_settings();
  s.slack = DeepcSlack::l1;
  s.lambda_y = 1e4;
  Deepc soft(e.ud, e.yd, s);
  Deepc hard(e.ud, e.yd, base_settings());
  Eigen::VectorXd x = (Eigen::VectorXd(4) << 1.0, -0.5, 0.3, 0.8).finished();
  const Eigen::MatrixXd uini = td::uniform_inputs(t_ini, 2, 5, 0.5);
  const Eigen::MatrixXd yini = td::simulate(e.sys, x, uini);
  const Eigen::VectorXd r = (Eigen::VectorXd(2) << 1.5, -1.0).finished();
  const ctrlkit::control::DeepcResult& a = soft.step(td::stack(uini), td::stack(yini), r);
  const ctrlkit::control::DeepcResult& b = hard.step(td::stack(uini), td::stack(yini), r);
  ASSERT_EQ(a.status, QpStatus::solved);
  ASSERT_EQ(b.status, QpStatus::solved);
  EXPECT_LT((a.u_plan - b.u_plan).lpNorm<Eigen::Infinity>(), equivalence_tol);
  EXPECT_LT(a.slack_norm, 1e-6);
}

TEST(Deepc, ReproducesTheStoredReferenceProblem) {
  // ../shared/reference/qp/deepc (copied to tests/data/qp/deepc, README there): λ_g‖g‖₂², λ_y‖σ_y‖₂²,
  // |u| <= 1; zref from Octave's qp, confirmed by two solvers to ~1e-12. g is unique (λ_g > 0).
  const std::filesystem::path dir = std::filesystem::path(CTRLKIT_TEST_DATA_DIR) / "qp" / "deepc";
  const ctrlkit::test_qp::DeepcData d = ctrlkit::test_qp::load_deepc(dir);
  ASSERT_FALSE(d.empty());
  const Eigen::MatrixXd ud = ctrlkit::test_qp::read_matrix(dir / "ud.txt");
  const Eigen::MatrixXd yd = ctrlkit::test_qp::read_matrix(dir / "yd.txt");
  DeepcSettings s;
  s.t_ini = 4;
  s.horizon = 20;
  s.Q = d.Qy;
  s.R = d.Ru;
  s.u_min = d.umin.head(2);
  s.u_max = d.umax.head(2);
  s.lambda_g = d.lambda_g;
  s.slack = DeepcSlack::l2_squared;
  s.lambda_y = d.lambda_y;
  Deepc deepc(ud, yd, s);
  EXPECT_EQ(deepc.diagnostics().columns, 177);
  EXPECT_EQ(deepc.diagnostics().hankel_rank, 24 * 4);  // noisy data: full row rank
  const ctrlkit::control::DeepcResult& res = deepc.step(d.uini, d.yini, d.r);
  ASSERT_EQ(res.status, QpStatus::solved);
  const Eigen::Index ng = 177;
  EXPECT_LT((res.g - d.zref.head(ng)).lpNorm<Eigen::Infinity>(), 1e-8);
  EXPECT_LT((res.sigma_y - d.zref.tail(8)).lpNorm<Eigen::Infinity>(), 1e-8);
  const Eigen::VectorXd uref = d.Uf * d.zref.head(ng);
  EXPECT_LT((res.u_plan - uref).lpNorm<Eigen::Infinity>(), 1e-8);
  // objref omits rᵀQ̄r (README of tests/data/qp).
  EXPECT_NEAR(res.cost - d.r.squaredNorm(), d.objref, 1e-9 * std::abs(d.objref));
}

// Closed-loop cost Σ ‖y_k − r‖² + 0.1 ‖u_k‖² on the true outputs.
double loop_cost(const Experiment& e, const DeepcSettings& s, double noise, int steps, double* max_u,
                 double* final_error) {
  Deepc deepc(e.ud, e.yd, s);
  std::mt19937_64 rng(99);
  std::normal_distribution<double> n01(0.0, 1.0);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(4);
  const Eigen::VectorXd r = (Eigen::VectorXd(2) << 1.0, -0.5).finished();
  Eigen::VectorXd u = Eigen::VectorXd::Zero(2), y(2), ym(2);
  double J = 0;
  *max_u = 0;
  for (int k = 0; k < steps + t_ini; ++k) {
    if (k >= t_ini) {
      const ctrlkit::control::DeepcResult& res = deepc.step(r);
      u = res.u;
      *max_u = std::max(*max_u, u.lpNorm<Eigen::Infinity>());
    }
    y = e.sys.C * x + e.sys.D * u;
    if (k >= t_ini) J += (y - r).squaredNorm() + 0.1 * u.squaredNorm();
    *final_error = (y - r).lpNorm<Eigen::Infinity>();
    for (Eigen::Index i = 0; i < 2; ++i) ym(i) = y(i) + noise * n01(rng);
    deepc.observe(u, ym);
    x = e.sys.A * x + e.sys.B * u;
  }
  return J;
}

TEST(Deepc, RegularizedTracksWithBoundedCostUnderMeasurementNoise) {
  const double noise = 0.02;
  const Experiment e = experiment(150, noise, 3);
  DeepcSettings s = base_settings();
  double mu = 0, ef = 0;
  const double J_exact = loop_cost(experiment(), s, 0.0, 40, &mu, &ef);  // = true-model MPC (tests above)
  s.lambda_g = 1.0;
  s.slack = DeepcSlack::l2_squared;
  s.lambda_y = 1e3;
  const double J_reg = loop_cost(e, s, noise, 40, &mu, &ef);
  EXPECT_LE(mu, 0.6 + constraint_tol);  // hard input bounds hold at every step
  EXPECT_LT(J_reg, 1.3 * J_exact);  // bounded cost: within 30 % of the noise-free optimum (observed 3.7 %)
  EXPECT_LT(ef, 0.1);               // tracks: final error of the order of the noise, not of r
}

TEST(Deepc, L1RegularizationWithSmallWeightGivesTheNoiseFreePlan) {
  // λ_g ‖g‖₁ (split g = g⁺ − g⁻, ADMM with polishing): with a small λ_g the plan
  // moves by O(λ_g) from the unregularised one, which equals the true-model plan.
  const Experiment e = experiment(60);  // 47 columns, 94 split variables: a short ADMM solve
  DeepcSettings s = base_settings();
  s.regularization = DeepcRegularization::l1;
  s.lambda_g = 1e-6;
  // Noise-free data and a negligible λ_g: g is nearly free along the null space of H_L and ADMM meets
  // its tolerance without identifying the active set (no polish); 10 000 iterations suffice for 1e-4.
  s.qp.max_iterations = 10000;
  Deepc l1(e.ud, e.yd, s);
  Deepc plain(e.ud, e.yd, base_settings());
  Eigen::VectorXd x = (Eigen::VectorXd(4) << 1.0, -0.5, 0.3, 0.8).finished();
  const Eigen::MatrixXd uini = td::uniform_inputs(t_ini, 2, 5, 0.5);
  const Eigen::MatrixXd yini = td::simulate(e.sys, x, uini);
  const Eigen::VectorXd r = (Eigen::VectorXd(2) << 1.5, -1.0).finished();
  const ctrlkit::control::DeepcResult& a = l1.step(td::stack(uini), td::stack(yini), r);
  const ctrlkit::control::DeepcResult& b = plain.step(td::stack(uini), td::stack(yini), r);
  ASSERT_EQ(a.status, QpStatus::solved);
  EXPECT_LT((a.u_plan - b.u_plan).lpNorm<Eigen::Infinity>(), 1e-4);
  EXPECT_NEAR(a.g_norm, a.g.lpNorm<1>(), 1e-12);
  EXPECT_LE(a.u_plan.lpNorm<Eigen::Infinity>(), 0.6 + 1e-6);
}

TEST(Deepc, StepDoesNotAllocate) {
  const Experiment e = experiment();
  Deepc deepc(e.ud, e.yd, base_settings());
  Eigen::VectorXd x = Eigen::VectorXd::Zero(4), xn(4), u = Eigen::VectorXd::Zero(2), y(2);
  const Eigen::VectorXd r = (Eigen::VectorXd(2) << 1.5, -1.0).finished();
  for (int k = 0; k < t_ini; ++k) {
    y = e.sys.C * x;
    deepc.observe(u, y);
  }
  ASSERT_EQ(deepc.step(r).status, QpStatus::solved);  // the first solve sizes the solver's workspace
  bool solved = true;
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < 20; ++k) {
    const ctrlkit::control::DeepcResult& res = deepc.step(r);
    solved = solved && res.status == QpStatus::solved;
    u = res.u;
    y.noalias() = e.sys.C * x;
    deepc.observe(u, y);
    xn.noalias() = e.sys.A * x;  // products into preallocated vectors: no allocation by the test itself
    xn.noalias() += e.sys.B * u;
    x = xn;
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(solved);
}

TEST(Deepc, ReportsDataThatAreNotPersistentlyExciting) {
  // A sum of two sinusoids per input is persistently exciting of order 4 only, far below
  // T_ini + N + n = 18: a status, no exception.
  Experiment e;
  const Eigen::Index T = 150;
  e.ud.resize(T, 2);
  for (Eigen::Index k = 0; k < T; ++k) {
    e.ud(k, 0) = std::sin(0.3 * double(k)) + 0.5 * std::sin(1.1 * double(k));
    e.ud(k, 1) = std::cos(0.7 * double(k));
  }
  Eigen::VectorXd x = Eigen::VectorXd::Zero(4);
  e.yd = td::simulate(e.sys, x, e.ud);
  DeepcSettings s = base_settings();
  s.state_dim = 4;
  Deepc deepc(e.ud, e.yd, s);
  EXPECT_EQ(deepc.diagnostics().status, ctrlkit::Status::rank_deficient);
  EXPECT_FALSE(deepc.diagnostics().persistently_exciting);
  EXPECT_EQ(deepc.diagnostics().required_order, t_ini + horizon + 4);
  Deepc fine(experiment().ud, experiment().yd, s);
  EXPECT_EQ(fine.diagnostics().status, ctrlkit::Status::success);
}

TEST(Deepc, InfeasibleOutputBoundsGiveStatusAndFallback) {
  const Experiment e = experiment();
  DeepcSettings s = base_settings();
  s.y_max = Eigen::VectorXd::Constant(2, -20.0);  // unreachable with |u| <= 0.6 from near zero
  Deepc deepc(e.ud, e.yd, s);
  const Eigen::VectorXd uini = Eigen::VectorXd::Zero(t_ini * 2), yini = Eigen::VectorXd::Zero(t_ini * 2);
  const ctrlkit::control::DeepcResult& res = deepc.step(uini, yini, Eigen::VectorXd::Zero(2));
  EXPECT_EQ(res.status, QpStatus::primal_infeasible);
  EXPECT_TRUE(res.fallback);
  EXPECT_EQ(res.u, Eigen::VectorXd::Zero(2));  // no earlier plan: the bounded point nearest to 0
}

TEST(Deepc, FallbackUsesTheShiftedLastPlan) {
  const Experiment e = experiment();
  DeepcSettings s = base_settings();
  s.y_max = Eigen::VectorXd::Constant(2, 1.2);
  Deepc deepc(e.ud, e.yd, s);
  const Eigen::VectorXd uini = Eigen::VectorXd::Zero(t_ini * 2), yini = Eigen::VectorXd::Zero(t_ini * 2);
  const Eigen::VectorXd plan = deepc.step(uini, yini, Eigen::VectorXd::Constant(2, 1.0)).u_plan;
  ASSERT_EQ(deepc.result().status, QpStatus::solved);
  const Eigen::VectorXd bad_y = Eigen::VectorXd::Constant(t_ini * 2, 50.0);  // y_0 far above y_max
  const ctrlkit::control::DeepcResult& res = deepc.step(uini, bad_y, Eigen::VectorXd::Constant(2, 1.0));
  EXPECT_EQ(res.status, QpStatus::primal_infeasible);
  EXPECT_TRUE(res.fallback);
  EXPECT_EQ(res.u, plan.segment(2, 2));
  // No value of the solved step survives (docs/errors.md §9, gap 15): u_plan is the fallback plan, the
  // solved one shifted by a sample with its last sample held; no prediction; cost +∞.
  for (Eigen::Index k = 0; k < horizon; ++k)
    EXPECT_EQ(res.u_plan.segment(2 * k, 2), plan.segment(2 * std::min<Eigen::Index>(k + 1, horizon - 1), 2))
        << k;
  EXPECT_EQ(res.y_plan, Eigen::VectorXd::Zero(2 * horizon));
  EXPECT_EQ(res.g, Eigen::VectorXd::Zero(res.g.size()));
  EXPECT_EQ(res.sigma_y, Eigen::VectorXd::Zero(res.sigma_y.size()));
  EXPECT_EQ(res.cost, inf);
  EXPECT_EQ(res.g_norm, 0.0);
  // A second failure shifts the plan once more.
  const ctrlkit::control::DeepcResult& again = deepc.step(uini, bad_y, Eigen::VectorXd::Constant(2, 1.0));
  EXPECT_TRUE(again.fallback);
  EXPECT_EQ(again.u, plan.segment(4, 2));
  EXPECT_EQ(again.u_plan.tail(2), plan.tail(2));
}

template <class F>
void expect_invalid(F&& f, const std::string& fragment) {
  try {
    f();
    ADD_FAILURE() << "expected ctrlkit::invalid_argument containing '" << fragment << "'";
  } catch (const ctrlkit::invalid_argument& ex) {
    EXPECT_NE(std::string(ex.what()).find(fragment), std::string::npos) << ex.what();
  }
}

TEST(Deepc, RejectsBrokenPreconditionsWithMessages) {
  const Experiment e = experiment();
  const DeepcSettings s = base_settings();
  expect_invalid([&] { Deepc d(e.ud, e.yd.topRows(100), s); }, "same number of samples");
  expect_invalid([&] { Deepc d(e.ud.topRows(10), e.yd.topRows(10), s); }, "at least T_ini + N = 14 samples");
  DeepcSettings bad = s;
  bad.t_ini = 0;
  expect_invalid([&] { Deepc d(e.ud, e.yd, bad); }, "t_ini: expected >= 1, got 0");
  bad = s;
  bad.Q = (Eigen::MatrixXd(2, 2) << 1, 0.5, 0, 1).finished();
  expect_invalid([&] { Deepc d(e.ud, e.yd, bad); }, "Q: expected symmetric");
  bad = s;
  bad.R = -Eigen::MatrixXd::Identity(2, 2);
  expect_invalid([&] { Deepc d(e.ud, e.yd, bad); }, "R: expected positive semidefinite");
  bad = s;
  bad.Q = Eigen::MatrixXd::Identity(3, 3);
  expect_invalid([&] { Deepc d(e.ud, e.yd, bad); }, "Q: expected 2x2, got 3x3");
  bad = s;
  bad.lambda_g = -1;
  expect_invalid([&] { Deepc d(e.ud, e.yd, bad); }, "lambda_g");
  bad = s;
  bad.slack = DeepcSlack::l1;
  bad.lambda_y = 0;
  expect_invalid([&] { Deepc d(e.ud, e.yd, bad); }, "lambda_y: expected finite > 0");
  bad = s;
  bad.u_min = Eigen::VectorXd::Constant(2, 1.0);
  expect_invalid([&] { Deepc d(e.ud, e.yd, bad); }, "u_min, u_max: expected min <= max");
  bad = s;
  bad.y_max = Eigen::VectorXd::Constant(3, 1.0);
  expect_invalid([&] { Deepc d(e.ud, e.yd, bad); }, "y_min, y_max: expected 2 lower and upper bounds");
  Eigen::MatrixXd ynan = e.yd;
  ynan(3, 1) = std::nan("");
  expect_invalid([&] { Deepc d(e.ud, ynan, s); }, "yd: expected finite entries, got nan at (3, 1)");

  Deepc d(e.ud, e.yd, s);
  const Eigen::VectorXd z8 = Eigen::VectorXd::Zero(8);
  expect_invalid([&] { (void)d.step(Eigen::VectorXd::Zero(6), z8, Eigen::VectorXd::Zero(2)); },
                 "u_ini: expected 8x1, got 6x1");
  expect_invalid([&] { (void)d.step(z8, z8, Eigen::VectorXd::Zero(3)); },
                 "reference: expected 20 (N p) or 2 (p)");
  expect_invalid([&] { (void)d.step(Eigen::VectorXd::Zero(2)); },
                 "expected T_ini = 4 observed samples, got 0");
  expect_invalid([&] { d.observe(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(2)); }, "u: expected 2x1");
}

}  // namespace
