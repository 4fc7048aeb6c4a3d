// SPDX-License-Identifier: BSD-3-Clause
//
// The convergence certificate against the simulated biped closed loop (the paper's design:
// alpha = (1000, 1000), eps = 0.1 and 0.2, 0.1 sin t on th1'', th_i(0) = 0.2 rad, th_i'(0) = 0).
// The scaled error of joint i is e_bar_i = (th_i, eps th_i') (108); ||e_bar|| stacks all five.
// Three statements are checked along the trajectory:
//  1. the certificate as the paper sets it up (Young weight c = 1/46, k = 200 sqrt(eps)) certifies
//     nothing for this design (P < 0): no bound to compare, the simulation converges anyway;
//  2. the same certificate with the Young weight chosen to minimise the radius (c = 2 d(1)/a, which
//     makes P = a/2 > 0; see docs/paper-reproduction.md) is valid although S S2 <= 1: the simulated
//     ||e_bar(t)|| stays below the (A121) bound sqrt(L(0)/Q_min) exp(-output_rate t) + ultimate_bound;
//  3. the direct bound of the same Lyapunov function V_i = e_bar_i' E_L e_bar_i without the Young
//     split (V(t) <= max(V(0) e^{-gamma t}, lambda_max (2 beta/theta)^2), beta = ||E_L phi|| w_bar,
//     gamma = (1 - theta)/(eps lambda_max), theta = 1/2) holds, and the observed decay rate and
//     ultimate bound respect it.
#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <ctrlkit/analysis/convergence_certificate.hpp>
#include <ctrlkit/analysis/disturbance_gains.hpp>
#include <ctrlkit/control/feedback_linearization.hpp>
#include <ctrlkit/control/reference.hpp>
#include <ctrlkit/models/additive_disturbance.hpp>
#include <ctrlkit/models/biped5.hpp>
#include <ctrlkit/models/first_order.hpp>
#include <ctrlkit/simulation/closed_loop.hpp>

namespace {

using namespace ctrlkit;
using Nominal = models::FirstOrder<models::Biped5, models::StateLayout::interleaved>;
using Plant = models::AdditiveDisturbance<Nominal, 1>;
using Reference = control::ConstantReference<5>;
using Controller = control::FeedbackLinearization<2, Nominal, Reference>;

// CVODE runs with rtol 1e-9, atol 1e-11: the global error of this contracting loop is a small
// multiple of atol (the biped_fl demo checks 100 atol against the analytic solution), so 1e-8 is
// a safe allowance added to every bound; the bounds themselves are >= 1e-4 here.
constexpr double integration_allowance = 1e-8;

struct SimRun {
  std::vector<double> t;
  std::vector<Eigen::Matrix<double, 2, 5>> ebar;  // column i = (th_i, eps th_i')
  std::vector<double> norm;                       // ||e_bar(t)||
};

SimRun simulate(double eps) {
  Matrix<double, 10, 1> Q = Matrix<double, 10, 1>::Zero();
  Q(1) = 0.1;
  const Plant plant(Nominal{}, Q);
  const Controller controller(Nominal{}, Eigen::Matrix<int, 5, 1>::Constant(2),
                              control::TrackingGains::uniform(5, Eigen::Vector2d(1000, 1000), eps),
                              Reference(Vector<double, 5>::Zero()));
  const auto w = [](double t) { return Vector<double, 1>(std::sin(t)); };
  const Vector<double, 5> q0 = Vector<double, 5>::Constant(0.2), qd0 = Vector<double, 5>::Zero();
  const Vector<double, 10> x0 = Nominal::state(q0, qd0);
  std::vector<double> grid;
  for (int k = 0; k <= 4000; ++k) grid.push_back(10.0 * k / 4000.0);
  simulation::Options opt;
  opt.rtol = 1e-9;
  opt.atol = 1e-11;
  const auto tr =
      simulation::simulate_closed_loop(plant, controller, w, x0, std::span<const double>(grid), opt);
  EXPECT_EQ(tr.status, Status::success);
  SimRun r;
  r.t = tr.t;
  for (const auto& x : tr.x) {
    Eigen::Matrix<double, 2, 5> e;
    for (int i = 0; i < 5; ++i) e.col(i) = Eigen::Vector2d(x(2 * i), eps * x(2 * i + 1));
    r.ebar.push_back(e);
    r.norm.push_back(e.norm());
  }
  return r;
}

analysis::CertificateDesign biped_design() {
  Matrix<double, 10, 1> Q = Matrix<double, 10, 1>::Zero();
  Q(1) = 0.1;
  const Plant plant(Nominal{}, Q);
  const auto g = analysis::disturbance_gains<2>(plant, Eigen::Matrix<int, 5, 1>::Constant(2),
                                                {Vector<double, 10>::Constant(0.1)});
  return analysis::make_certificate_design(std::vector<Eigen::VectorXd>(5, Eigen::Vector2d(1000, 1000)), g,
                                           1.0);
}

class CertificateSimulation : public ::testing::TestWithParam<double> {};

}  // namespace

TEST_P(CertificateSimulation, CertificatesHoldAlongTheSimulatedTrajectory) {
  const double eps = GetParam(), k = 200 * std::sqrt(eps);
  const SimRun run = simulate(eps);
  ASSERT_GT(run.t.size(), 100u);

  // 1. The paper's certificate: P < 0, nothing certified.
  analysis::CertificateDesign design = biped_design();
  const analysis::ConvergenceCertificate paper = analysis::certify_convergence(design, eps, k);
  EXPECT_LT(paper.P, 0.0);
  EXPECT_FALSE(paper.condition_holds);
  EXPECT_TRUE(std::isinf(paper.ultimate_bound));

  // 2. Young weight minimising the radius: P(c) = a - d(1)/c, radius^2 ~ c/P(c), minimum at c = 2 d(1)/a.
  design.young_weight = 1.0;
  const analysis::ConvergenceCertificate unit = analysis::certify_convergence(design, eps, k);
  double d1 = 0;
  for (double d : unit.disturbance_penalty) d1 += d;
  const double a = 1.0 / (eps * unit.lambda_max_star);
  design.young_weight = 2 * d1 / a;
  const analysis::ConvergenceCertificate best = analysis::certify_convergence(design, eps, k);
  EXPECT_NEAR(best.P, a / 2, 1e-9 * a);
  EXPECT_GT(best.S, 0.0);
  EXPECT_LT(best.S_times_S2, 1.0);  // the theorem's condition still fails; the bound needs only S > 0
  const Eigen::Matrix2d E = best.E_L[0];
  double L0 = 0;
  for (int i = 0; i < 5; ++i) L0 += 0.5 * k * run.ebar[0].col(i).dot(E * run.ebar[0].col(i));
  for (std::size_t n = 0; n < run.t.size(); ++n) {
    const double bound =
        std::sqrt(L0 / best.Q_min) * std::exp(-best.output_rate * run.t[n]) + best.ultimate_bound;
    ASSERT_LE(run.norm[n], bound + integration_allowance) << "t = " << run.t[n];
  }

  // 3. The direct Lyapunov bound, per output (only joint 1 is disturbed: beta_1 = ||E phi^1|| w_bar).
  const double lmax = best.lambda_max[0], lmin = best.lambda_min[0], theta = 0.5;
  const Eigen::Vector2d phi1(0.0, 0.1 * eps * eps);  // diag(eps, eps^2) Phi^1
  const double beta = (E * phi1).norm(), gamma = (1 - theta) / (eps * lmax);
  const double vfloor = lmax * std::pow(2 * beta / theta, 2);
  double observed_tail = 0;
  for (std::size_t n = 0; n < run.t.size(); ++n) {
    double bound2 = 0;
    for (int i = 0; i < 5; ++i) {
      const double v0 = run.ebar[0].col(i).dot(E * run.ebar[0].col(i));
      const double vt = std::max(v0 * std::exp(-gamma * run.t[n]), i == 0 ? vfloor : 0.0);
      bound2 += vt / lmin;
    }
    ASSERT_LE(run.norm[n], std::sqrt(bound2) + integration_allowance) << "t = " << run.t[n];
    if (run.t[n] >= 5.0) observed_tail = std::max(observed_tail, run.norm[n]);
  }
  const double ultimate = std::sqrt(vfloor / lmin);
  EXPECT_LE(observed_tail, ultimate);
  // The observed steady error: the forced response of e'' + (a2/eps) e' + (a1/eps^2) e = 0.1 sin t
  // has amplitude ~ 0.1 eps^2/a1 (1e-6 at eps = 0.1), far inside both certified balls.
  EXPECT_NEAR(observed_tail, 0.1 * eps * eps / 1000, 0.05 * 0.1 * eps * eps / 1000);

  // Decay rate: between t = 0.3 s and 0.8 s the error is dominated by the slow pole -1.001/eps; the
  // forced part (~1e-6) perturbs the fitted rate by < 0.2 % at eps = 0.1 (|e_bar(0.8)| ~ 1.5e-4), hence
  // the 1 % tolerance. The fitted rate must exceed every certified rate of ||e_bar||.
  auto at = [&](double t) {
    const auto it = std::lower_bound(run.t.begin(), run.t.end(), t);
    return static_cast<std::size_t>(it - run.t.begin());
  };
  const std::size_t n1 = at(0.3), n2 = at(0.8);
  const double observed_rate = -std::log(run.norm[n2] / run.norm[n1]) / (run.t[n2] - run.t[n1]);
  const double slow_pole = (1000 - std::sqrt(1000.0 * 1000 - 4 * 1000)) / 2 / eps;  // 1.001/eps
  EXPECT_NEAR(observed_rate, slow_pole, 1e-2 * slow_pole);
  EXPECT_GT(observed_rate, gamma / 2);
  EXPECT_GT(observed_rate, best.output_rate);
}

INSTANTIATE_TEST_SUITE_P(PaperEps, CertificateSimulation, ::testing::Values(0.1, 0.2));
