// SPDX-License-Identifier: BSD-3-Clause
// The paper's closed loop on the five-link biped (feedback linearization, eps = 0.1 and 0.2, disturbance
// 0.1 sin t on th1'') against the analytic states of ../shared/reference/biped_closed_loop.json
// (tests/data/biped_closed_loop_reference.hpp); the AD Jacobian of the closed loop against central
// differences; actuator saturation reported.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <span>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <ctrlkit/control/feedback_linearization.hpp>
#include <ctrlkit/control/reference.hpp>
#include <ctrlkit/control/tracking_gains.hpp>
#include <ctrlkit/models/additive_disturbance.hpp>
#include <ctrlkit/models/biped5.hpp>
#include <ctrlkit/models/first_order.hpp>
#include <ctrlkit/simulation/closed_loop.hpp>
#include <support/test_support.hpp>

#include "data/biped_closed_loop_reference.hpp"

namespace {

using ctrlkit::Matrix;
using ctrlkit::Vector;
namespace sim = ctrlkit::simulation;
namespace control = ctrlkit::control;
namespace models = ctrlkit::models;
namespace ref = ctrlkit::testing::biped_closed_loop_reference;

using Nominal = models::FirstOrder<models::Biped5, models::StateLayout::interleaved>;
using Plant = models::AdditiveDisturbance<Nominal, 1>;
using Controller = control::FeedbackLinearization<2, Nominal, control::ConstantReference<5>>;

/// q_noise_1 = (0, 0.1, 0, ..., 0): 0.1 sin t enters th1'' (paper (50)-(51)).
Plant plant() {
  Matrix<double, 10, 1> Q = Matrix<double, 10, 1>::Zero();
  Q(1) = 0.1;
  return Plant(Nominal{}, Q);
}

struct SinT {
  Vector<double, 1> operator()(double t) const { return Vector<double, 1>(std::sin(t)); }
};

Controller controller(double eps, control::FeedbackLinearizationOptions options = {}) {
  return Controller(Nominal{}, Eigen::Matrix<int, 5, 1>::Constant(2),
                    control::TrackingGains::uniform(5, Eigen::Vector2d(ref::alpha1, ref::alpha2), eps),
                    control::ConstantReference<5>(Vector<double, 5>::Zero()), std::move(options));
}

Vector<double, 10> to_vector(const double (&x)[10]) { return Eigen::Map<const Vector<double, 10>>(x); }

sim::Options tolerances(double rtol, double atol) {
  sim::Options o;
  o.rtol = rtol;
  o.atol = atol;
  return o;
}

/// Simulates one reference run on the grid {0, sample times...} and compares every sample and the final
/// state with the analytic values. The bound on each component is C (rtol |x_exact| + atol): CVODE
/// controls the local error per step at rtol |x| + atol, and the error dynamics of this loop are
/// contracting (every joint error obeys a linear ODE with poles at -alpha2/eps...), so the global error
/// stays a small multiple of the local one. Observed worst ratios: 5.2 at rtol 1e-3 (a few hundred
/// steps), 42 at rtol 1e-10 (many more steps, so more local errors add up in the transient before the
/// contraction removes them). C = 20 and C = 200 give a factor ~4-5 of margin over those.
void check_run(const ref::Run& run, double rtol, double atol, double C) {
  const Plant p = plant();
  const Controller u = controller(run.eps);
  std::vector<double> grid{0.0};
  for (const auto& s : run.samples) grid.push_back(s.t);
  const auto r = sim::simulate_closed_loop(p, u, SinT{}, to_vector(ref::x0), grid, tolerances(rtol, atol));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.jacobian_by_ad);
  ASSERT_EQ(r.x.size(), grid.size());
  double worst_ratio = 0;
  for (std::size_t k = 0; k < run.samples.size(); ++k) {
    const Vector<double, 10> exact = to_vector(run.samples[k].x);
    const Vector<double, 10>& x = r.x[k + 1];
    for (int i = 0; i < 10; ++i) {
      const double bound = rtol * std::abs(exact(i)) + atol;
      worst_ratio = std::max(worst_ratio, std::abs(x(i) - exact(i)) / bound);
      EXPECT_LE(std::abs(x(i) - exact(i)), C * bound)
          << "eps = " << run.eps << ", t = " << run.samples[k].t << ", component " << i << ": " << x(i)
          << " vs " << exact(i);
    }
  }
  const Vector<double, 10> final_exact = to_vector(run.exact_final_state);
  for (int i = 0; i < 10; ++i)
    EXPECT_LE(std::abs(r.x.back()(i) - final_exact(i)), C * (rtol * std::abs(final_exact(i)) + atol))
        << "final component " << i;
  ::testing::Test::RecordProperty("worst_error_over_local_tolerance", std::to_string(worst_ratio));
  std::printf("eps %g rtol %g: worst error / local tolerance %.3g\n", run.eps, rtol, worst_ratio);
}

TEST(BipedClosedLoop, ReferenceHasTheExpectedRuns) {
  ASSERT_EQ(ref::runs.size(), 2u);
  EXPECT_EQ(ref::runs[0].eps, 0.1);
  EXPECT_EQ(ref::runs[1].eps, 0.2);
  EXPECT_EQ(ref::runs[0].samples.back().t, ref::tf);
}

TEST(BipedClosedLoop, PaperTolerancesMatchAnalyticSolution) {
  for (const auto& run : ref::runs) check_run(run, 1e-3, 1e-6, 20);
}

TEST(BipedClosedLoop, TightTolerancesMatchAnalyticSolution) {
  for (const auto& run : ref::runs) check_run(run, 1e-10, 1e-12, 200);
}

TEST(BipedClosedLoop, InitialTorqueMatchesReference) {
  // Same formula evaluated by two independent derivations (AD of the model vs sympy): 1e-9 relative
  // covers the cancellation in D v + H + G with |D v| ~ 1e6 and |H + G| ~ 1e2.
  for (const auto& run : ref::runs) {
    const auto step = controller(run.eps).evaluate(0.0, to_vector(ref::x0));
    EXPECT_EQ(step.status, ctrlkit::Status::success);
    EXPECT_FALSE(step.saturated);
    const Vector<double, 5> tau = Eigen::Map<const Vector<double, 5>>(run.tau_at_t0);
    EXPECT_TRUE(ctrlkit::testing::near(step.u, tau, 1e-9 * tau.cwiseAbs().maxCoeff())) << "eps = " << run.eps;
  }
}

TEST(BipedClosedLoop, AdJacobianEqualsCentralDifferences) {
  const Plant p = plant();
  const Controller u = controller(0.1);
  const SinT w;
  const sim::detail::StaticLoopRhs<Plant, Controller, SinT> rhs{p, u, w};
  static_assert(sim::ad_differentiable<decltype(rhs), 10>);
  auto gen = ctrlkit::testing::rng(4);
  Vector<double, 10> x;
  for (int i = 0; i < 5; ++i) {
    x(2 * i) = std::uniform_real_distribution<double>(-0.4, 0.4)(gen);
    x(2 * i + 1) = std::uniform_real_distribution<double>(-1.0, 1.0)(gen);
  }
  const double t = 0.7;
  const Matrix<double, 10, 10> J = sim::rhs_jacobian<10>(rhs, t, x);
  Matrix<double, 10, 10> Jfd;
  const double h = ctrlkit::testing::tol::fd_step;
  for (int j = 0; j < 10; ++j) {
    Vector<double, 10> xp = x, xm = x;
    xp(j) += h;
    xm(j) -= h;
    Jfd.col(j) = (rhs(t, xp) - rhs(t, xm)) / (2 * h);
  }
  // Relative to the largest entry (alpha1/eps^2 = 1e5): rounding |f| eps_mach / h ~ 1e4 * 1e-16 / 1e-6 =
  // 1e-6 absolute, truncation h^2 f''' ~ 1e-12 * 1e5; so 1e-9 relative to 1e5 is the central-difference
  // envelope (testing::tol::finite_diff is the same bound for O(1) entries).
  const double scale = J.cwiseAbs().maxCoeff();
  EXPECT_GT(scale, 0.9e5);
  EXPECT_TRUE(ctrlkit::testing::near(J, Jfd, ctrlkit::testing::tol::finite_diff * 1e-3 * scale));
  // The closed loop is linear in the transformed coordinates: d(th_i'')/d(th_i) = -alpha1/eps^2 for the
  // nominal plant (the disturbance does not depend on x).
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(J(2 * i + 1, 2 * i), -ref::alpha1 / 0.01, 1e-9 * 1e5);
    EXPECT_NEAR(J(2 * i + 1, 2 * i + 1), -ref::alpha2 / 0.1, 1e-9 * 1e5);
  }
}

TEST(BipedClosedLoop, SaturatedLoopReportsSaturation) {
  control::FeedbackLinearizationOptions o;
  o.u_max = Eigen::VectorXd::Constant(5, 300.0);
  const Controller u = controller(0.1, o);
  const auto step0 = u.evaluate(0.0, to_vector(ref::x0));
  EXPECT_TRUE(step0.saturated);
  const Vector<double, 5> tau = Eigen::Map<const Vector<double, 5>>(ref::runs[0].tau_at_t0);
  EXPECT_NEAR(step0.clipped, tau.cwiseAbs().maxCoeff() - 300.0, 1e-9 * tau.cwiseAbs().maxCoeff());
  EXPECT_LE(step0.u.cwiseAbs().maxCoeff(), 300.0);
  EXPECT_TRUE(ctrlkit::testing::near(step0.u_unsaturated, tau, 1e-9 * tau.cwiseAbs().maxCoeff()));

  const auto grid = sim::time_grid(0.0, 2.0, 201);
  const auto r =
      sim::simulate_closed_loop(plant(), u, SinT{}, to_vector(ref::x0), grid, tolerances(1e-6, 1e-8));
  ASSERT_TRUE(r.ok()) << r.message;
  long saturated = 0;
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    EXPECT_LE(r.u[k].cwiseAbs().maxCoeff(), 300.0 * (1 + 1e-15));
    if (u.evaluate(r.t[k], r.x[k]).saturated) ++saturated;
  }
  EXPECT_GT(saturated, 0);
  // Saturation slows the transient: at t = 0.2 s the unlimited loop is at 0.027 rad (reference), the
  // limited one is still farther from the origin.
  EXPECT_GT(std::abs(r.x[20](0)), ref::runs[0].samples[2].x[0]);
}

}  // namespace
