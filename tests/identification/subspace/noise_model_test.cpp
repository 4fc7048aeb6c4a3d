// SPDX-License-Identifier: BSD-3-Clause
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include <ctrlkit/identification/subspace.hpp>
#include <ctrlkit/lti.hpp>
#include <data/subspace/sys4.hpp>
#include <support/test_support.hpp>

namespace {

namespace id = ctrlkit::identification::subspace;
namespace lti = ctrlkit::lti;

// sys4 with process noise w ~ N(0, q² I) and measurement noise v ~ N(0, r² I), independent: the true
// steady-state Kalman gain K and innovation covariance Re follow from the filter Riccati equation with
// (Q, S, R) = (q² I, 0, r² I). The identified model is in another state basis, so the test compares the
// similarity invariants C A^k K (k = 0..9, the noise model's impulse response) and Re.
//
// Tolerances: the estimates are averages over N = 20 000 samples, so their statistical error is of order
// c / sqrt(N) = c 0.0071. Measured on this record (seed 11): relative error of [C A^k K] 0.029 (0.085 at
// N = 5000, 0.0071 at N = 10⁵: it falls as 1/sqrt(N), no bias at s = 10 since ρ(A - KC)^s = 0.626^10 =
// 0.009), Re within 1.3 % on the diagonal (a variance estimate has a relative standard error sqrt(2/N) = 1
// %). The bounds are twice these: 0.06 for [C A^k K] and 3 % for Re (0.05 of Re(0,0) for the off-diagonal
// term).
TEST(NoiseModel, KalmanGainMatchesTheTrueOneOnSimulatedData) {
  const lti::StateSpaceModel sys = ctrlkit::testing::sys4();
  const double q = 0.05, r = 0.1;
  const Eigen::MatrixXd qw = q * q * Eigen::MatrixXd::Identity(4, 4);
  const Eigen::MatrixXd rv = r * r * Eigen::MatrixXd::Identity(2, 2);
  const auto truth = ctrlkit::detail::solve_filter_riccati(sys.A, sys.C, qw, Eigen::MatrixXd::Zero(4, 2), rv);
  ASSERT_TRUE(truth.converged);
  const Eigen::Index n_samples = 20000;
  auto gen = ctrlkit::testing::rng(11);
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::MatrixXd u(n_samples, 2), y(n_samples, 2);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(4);
  for (Eigen::Index k = 0; k < n_samples; ++k) {
    u.row(k) << nd(gen), nd(gen);
    const Eigen::Vector2d v(r * nd(gen), r * nd(gen));
    const Eigen::Vector4d w(q * nd(gen), q * nd(gen), q * nd(gen), q * nd(gen));
    y.row(k) = (sys.C * x + sys.D * u.row(k).transpose() + v).transpose();
    x = sys.A * x + sys.B * u.row(k).transpose() + w;
  }
  for (auto method : {id::SubspaceMethod::n4sid, id::SubspaceMethod::moesp, id::SubspaceMethod::cva}) {
    id::SubspaceOptions o;
    o.method = method;
    o.order = 4;
    o.block_rows = 10;
    const auto res = id::identify_subspace(u, y, o);
    ASSERT_EQ(res.noise_status, ctrlkit::Status::success);
    Eigen::MatrixXd h_true(20, 2), h_est(20, 2), at = Eigen::MatrixXd::Identity(4, 4), ae = at;
    for (Eigen::Index k = 0; k < 10; ++k) {
      h_true.middleRows(2 * k, 2) = sys.C * at * truth.K;
      h_est.middleRows(2 * k, 2) = res.model.C * ae * res.model.K;
      at = at * sys.A;
      ae = ae * res.model.A;
    }
    EXPECT_LT((h_est - h_true).norm() / h_true.norm(), 0.06) << "method " << int(method);
    EXPECT_NEAR(res.model.R(0, 0) / truth.Re(0, 0), 1.0, 0.03) << "method " << int(method);
    EXPECT_NEAR(res.model.R(1, 1) / truth.Re(1, 1), 1.0, 0.03) << "method " << int(method);
    EXPECT_NEAR((res.model.R(0, 1) - truth.Re(0, 1)) / truth.Re(0, 0), 0.0, 0.05) << "method " << int(method);
  }
}

}  // namespace
