// SPDX-License-Identifier: BSD-3-Clause
#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include <ctrlkit/identification/subspace.hpp>
#include <ctrlkit/lti.hpp>
#include <identification/subspace/subspace_data.hpp>
#include <support/test_support.hpp>

namespace {

namespace id = ctrlkit::identification::subspace;
namespace lti = ctrlkit::lti;
using id::SubspaceMethod;

// A stable system of known order n (rotations of radius 0.6..0.9, one real pole 0.5 for odd n) with
// random B, C, D = 0, white inputs and white output noise of `noise` times each output's deviation.
struct Record {
  Eigen::MatrixXd u, y;
};
Record known_order(int n, int m, int p, double noise, Eigen::Index samples, std::uint64_t seed) {
  auto gen = ctrlkit::testing::rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  lti::StateSpaceModel sys;
  sys.A = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i + 1 < n; i += 2) {
    const double r = 0.6 + 0.3 * i / n, th = 0.3 + 0.5 * i;
    sys.A(i, i) = sys.A(i + 1, i + 1) = r * std::cos(th);
    sys.A(i, i + 1) = r * std::sin(th);
    sys.A(i + 1, i) = -sys.A(i, i + 1);
  }
  if (n % 2) sys.A(n - 1, n - 1) = 0.5;
  sys.B = Eigen::MatrixXd::NullaryExpr(n, m, [&] { return nd(gen); });
  sys.C = Eigen::MatrixXd::NullaryExpr(p, n, [&] { return nd(gen); });
  sys.D = Eigen::MatrixXd::Zero(p, m);
  const Eigen::MatrixXd u = Eigen::MatrixXd::NullaryExpr(samples, m, [&] { return nd(gen); });
  Eigen::MatrixXd y = lti::simulate(sys, u);
  for (Eigen::Index j = 0; j < p; ++j) {
    const double sd = std::sqrt((y.col(j).array() - y.col(j).mean()).square().mean());
    for (Eigen::Index k = 0; k < samples; ++k) y(k, j) += noise * sd * nd(gen);
  }
  return {u, y};
}

// Known order with noise: the rule finds n and calls it clear-cut, for every weighting. Measured (seed 5
// sequence, 2000 samples, s = 10): 6 states / 6 outputs / 5 % noise: gap σ6/σ7 = 14.5 (N4SID, MOESP), 23 (CVA
// on σ/sqrt(1-σ²)), next largest 2.0–2.5; 8 states / 4 outputs / 10 % noise: σ8/σ9 = 5.9–7.0, next 1.8–2.1.
// The rule it replaces searched every value and took the largest gap anywhere, including the noise tail.
TEST(SubspaceOrder, KnownOrderWithNoiseIsFoundAndClearCut) {
  struct Case {
    int n, m, p;
    double noise;
    std::uint64_t seed;
  };
  for (const Case c : {Case{6, 2, 6, 0.05, 51}, Case{8, 2, 4, 0.10, 52}}) {
    const Record r = known_order(c.n, c.m, c.p, c.noise, 2000, c.seed);
    for (auto method : {SubspaceMethod::n4sid, SubspaceMethod::moesp, SubspaceMethod::cva}) {
      id::SubspaceOptions o;
      o.method = method;
      const auto res = id::identify_subspace(r.u, r.y, o);
      EXPECT_TRUE(res.order_automatic);
      EXPECT_EQ(res.order, c.n) << "n = " << c.n << ", method " << int(method) << ": " << res.order_reason;
      EXPECT_TRUE(res.order_clear_cut) << res.order_reason;
      EXPECT_GT(res.noise_floor, 0.0);
      EXPECT_NE(res.order_reason.find("largest gap"), std::string::npos);
    }
  }
}

// sys4 with 5 % output noise (the project's SLICOT comparison record, N = 10⁴, s = 10): n = 4.
TEST(SubspaceOrder, Sys4RecordGivesFour) {
  const auto est = ctrlkit::testing::sys4_record("est_1e4.csv");
  for (auto method : {SubspaceMethod::n4sid, SubspaceMethod::moesp, SubspaceMethod::cva}) {
    id::SubspaceOptions o;
    o.method = method;
    const auto res = id::identify_subspace(est.u, est.y, o);
    EXPECT_EQ(res.order, 4) << "method " << int(method) << ": " << res.order_reason;
  }
}

// A given order is reported as given.
TEST(SubspaceOrder, GivenOrderIsReported) {
  const auto est = ctrlkit::testing::sys4_record("est_1e4.csv", 1000);
  id::SubspaceOptions o;
  o.order = 3;
  const auto res = id::identify_subspace(est.u, est.y, o);
  EXPECT_FALSE(res.order_automatic);
  EXPECT_EQ(res.order, 3);
  EXPECT_NE(res.order_reason.find("given"), std::string::npos);
}

// A zero output record has no dynamics (SLICOT's n4sid reports n = 0): an automatic order is refused with
// a message that says why, for the in-memory and the streamed path, while a given order still identifies
// (a zero model). Before, the rule returned n = 1 silently.
TEST(SubspaceOrder, ZeroOutputRecordRefusesAnAutomaticOrder) {
  const Record r = known_order(2, 1, 2, 0.0, 400, 9);
  const Eigen::MatrixXd y = Eigen::MatrixXd::Zero(r.u.rows(), 2);
  id::SubspaceOptions o;
  o.block_rows = 5;
  const std::string expected =
      "ctrlkit::identification::subspace::subspace_step: y: expected outputs that depend on the past";
  try {
    (void)id::identify_subspace(r.u, y, o);
    ADD_FAILURE() << "no exception";
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("got all 10 singular values zero"), std::string::npos) << e.what();
  }
  const auto chunks = [&](const id::ChunkSink& sink) { sink(r.u, y); };
  EXPECT_THROW((void)id::identify_subspace_streamed(1, 2, chunks, o), ctrlkit::invalid_argument);
  o.order = 2;
  const id::SubspaceResult given = id::identify_subspace(r.u, y, o);
  EXPECT_EQ(given.order, 2);
  EXPECT_EQ(given.singular_values.cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace
