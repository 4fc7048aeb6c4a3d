// SPDX-License-Identifier: BSD-3-Clause
// B, D, x0 and the initial state: the streamed QR regression, its rank decision and its arithmetic.
#include <cfenv>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include <ctrlkit/identification/subspace.hpp>
#include <ctrlkit/lti.hpp>
#include <data/subspace/sys4.hpp>
#include <identification/subspace/subspace_data.hpp>
#include <support/test_support.hpp>

namespace {

namespace id = ctrlkit::identification::subspace;
namespace lti = ctrlkit::lti;

// Two lightly coupled resonances at almost the same frequency (0.95 e^{±0.1i} and 0.95 e^{±(0.1+1e-6)i}),
// SISO, driven by low-pass noise (pole 0.99, a poorly exciting input): the column-scaled B/D/x0 regressor
// has condition about 1.2e6 (computed by an explicit SVD of the 2000 x 9 regressor while building this
// test), so its normal equations have condition 1.5e12. Solving those with the 1e-10 rank tolerance kept
// rank 5 of 9 and missed θ by 90 %; an orthogonal factorisation loses only cond * eps ~ 3e-10 relative.
struct IllConditioned {
  lti::StateSpaceModel sys;
  Eigen::MatrixXd u, y;
};
IllConditioned ill_conditioned_case(Eigen::Index samples, std::uint64_t seed, double input_pole) {
  IllConditioned c;
  const double r = 0.95, w1 = 0.1, w2 = 0.1 + 1e-6;
  c.sys.A = Eigen::MatrixXd::Zero(4, 4);
  c.sys.A.block(0, 0, 2, 2) << r * std::cos(w1), -r * std::sin(w1), r * std::sin(w1), r * std::cos(w1);
  c.sys.A.block(2, 2, 2, 2) << r * std::cos(w2), -r * std::sin(w2), r * std::sin(w2), r * std::cos(w2);
  c.sys.C.resize(1, 4);
  c.sys.C << 1.0, 0.0, 0.5, 0.3;
  c.sys.B.resize(4, 1);
  c.sys.B << 1.0, -0.5, 0.2, 0.7;
  c.sys.D = Eigen::MatrixXd::Constant(1, 1, 0.3);
  c.sys.x0.resize(4);
  c.sys.x0 << 1.0, 2.0, -1.0, 0.5;
  auto gen = ctrlkit::testing::rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  c.u.resize(samples, 1);
  double f = 0.0;
  for (Eigen::Index k = 0; k < samples; ++k) {
    f = input_pole * f + nd(gen);
    c.u(k, 0) = f;
  }
  c.y = lti::simulate(c.sys, c.u, c.sys.x0);
  return c;
}

// Noise-free data and the true A, C: B, D, x0 are the exact solution of a consistent regression, so the
// estimate must equal them up to cond * eps * (growth of the QR of 2000 rows) ≈ 1.2e6 * 2.2e-16 * 45 ≈ 1e-8;
// the tolerance 1e-6 leaves a factor 100. The rank decision keeps all 9 directions (smallest scaled
// singular value ~1e-6 of the largest, far above 1e-10) and says so.
TEST(InputMatrices, IllConditionedRegressionIsSolvedOrthogonally) {
  const auto c = ill_conditioned_case(2000, 3, 0.99);
  const auto bd = id::estimate_bd_x0(c.sys.A, c.sys.C, c.u, c.y);
  EXPECT_EQ(bd.status, ctrlkit::Status::success);
  EXPECT_EQ(bd.unknowns, 9);
  EXPECT_EQ(bd.rank, 9);
  ASSERT_EQ(bd.singular_values.size(), 9);
  const double cond = bd.singular_values(0) / bd.singular_values(8);
  EXPECT_GT(cond, 1e5);  // the case is as ill-conditioned as intended
  EXPECT_LT(cond, 1e8);
  EXPECT_TRUE(ctrlkit::testing::near_rel(bd.B, c.sys.B, 1e-6));
  EXPECT_TRUE(ctrlkit::testing::near_rel(bd.D, c.sys.D, 1e-6));
  EXPECT_TRUE(ctrlkit::testing::near_rel(bd.x0, c.sys.x0, 1e-6));
  // The estimated model predicts a differently excited (white) validation input as the true one does.
  const auto val = ill_conditioned_case(2000, 11, 0.0);
  lti::StateSpaceModel est = c.sys;
  est.B = bd.B;
  est.D = bd.D;
  const Eigen::VectorXd fit = lti::fit_percent(val.y, lti::simulate(est, val.u, val.sys.x0));
  EXPECT_GT(fit(0), 99.999);
  // The initial state alone (B, D known) by the same route.
  EXPECT_TRUE(ctrlkit::testing::near_rel(id::estimate_initial_state(c.sys, c.u, c.y), c.sys.x0, 1e-6));
}

// An exactly rank-deficient regression: two identical decoupled modes seen through C = [1 1] make the two
// x0 columns and the two B columns equal (q = 5, rank 3). The rank is reported, the status says so, and the
// minimum-norm solution splits the identifiable sums evenly: x0 = (x01 + x02)/2 (1, 1), B likewise.
TEST(InputMatrices, RankDeficiencyIsReportedWithTheMinimumNormSolution) {
  lti::StateSpaceModel sys;
  sys.A = 0.9 * Eigen::MatrixXd::Identity(2, 2);
  sys.B = Eigen::MatrixXd(2, 1);
  sys.B << 1.0, 0.5;
  sys.C = Eigen::MatrixXd::Ones(1, 2);
  sys.D = Eigen::MatrixXd::Constant(1, 1, -0.2);
  sys.x0 = Eigen::Vector2d(2.0, -1.0);
  auto gen = ctrlkit::testing::rng(5);
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::MatrixXd u(500, 1);
  for (Eigen::Index k = 0; k < u.rows(); ++k) u(k, 0) = nd(gen);
  const Eigen::MatrixXd y = lti::simulate(sys, u, sys.x0);
  const auto bd = id::estimate_bd_x0(sys.A, sys.C, u, y);
  EXPECT_EQ(bd.status, ctrlkit::Status::rank_deficient);
  EXPECT_EQ(bd.unknowns, 5);
  EXPECT_EQ(bd.rank, 3);
  EXPECT_LT(bd.singular_values(3), 1e-13 * bd.singular_values(0));  // exact zeros up to rounding
  EXPECT_TRUE(ctrlkit::testing::near(bd.x0, Eigen::Vector2d(0.5, 0.5), 1e-10));
  EXPECT_TRUE(ctrlkit::testing::near(bd.B, Eigen::Vector2d(0.75, 0.75), 1e-10));
  EXPECT_NEAR(bd.D(0, 0), -0.2, 1e-10);
}

// C A^k of a stable A decays geometrically and, propagated naively, sits in the subnormal range from about
// sample 8 300 on for sys4 (|λ|max = 0.919), where each product can cost 10-100x (the 10x slowdown of the
// N = 1e5 benchmark on CPUs with slow subnormals). The regression sets the decayed rows to zero instead:
// on 1e4 samples no operation underflows (FE_UNDERFLOW stays clear).
TEST(InputMatrices, DecayedInitialStateRowsDoNotUnderflow) {
  const auto sys = ctrlkit::testing::sys4();
  const auto est = ctrlkit::testing::sys4_record("est_1e4.csv");
  ASSERT_GE(est.u.rows(), 10000);
  std::feclearexcept(FE_ALL_EXCEPT);
  const auto bd = id::estimate_bd_x0(sys.A, sys.C, est.u, est.y);
  EXPECT_FALSE(std::fetestexcept(FE_UNDERFLOW)) << "estimate_bd_x0 computed with subnormal numbers";
  std::feclearexcept(FE_ALL_EXCEPT);
  const Eigen::VectorXd x0 = id::estimate_initial_state(sys, est.u, est.y);
  EXPECT_FALSE(std::fetestexcept(FE_UNDERFLOW)) << "estimate_initial_state computed with subnormal numbers";
  EXPECT_TRUE(x0.allFinite());
  // With the true A, C the estimate is the true B, D up to the 5 % output noise over 1e4 samples.
  EXPECT_TRUE(ctrlkit::testing::near(bd.B, sys.B, 0.03));
  EXPECT_TRUE(ctrlkit::testing::near(bd.D, sys.D, 0.03));
}

// identify_subspace reports the regression's rank decision.
TEST(InputMatrices, IdentifyReportsTheRegressionRank) {
  const auto est = ctrlkit::testing::sys4_record("est_1e4.csv", 2000);
  id::SubspaceOptions o;
  o.order = 4;
  const auto r = id::identify_subspace(est.u, est.y, o);
  EXPECT_EQ(r.regression_unknowns, 4 + 4 * 2 + 2 * 2);
  EXPECT_EQ(r.regression_rank, r.regression_unknowns);
  EXPECT_EQ(r.regression_singular_values.size(), 16);
}

// InputEstimator::factor (B, D from the triangular factor, x0 over the record's prefix) against the
// whole-record regression on noise-free data: both are exact solutions of consistent equations, so they
// must agree with each other and with the true system's Markov parameters (basis-free) to rounding
// amplified by the conditioning of Γ_s, L11 and the QR of the record. Measured while writing the test:
// differences of about 1e-14 in B, D and 1e-13 in x0 (relative to O(1) entries); the tolerance 1e-9
// leaves a factor of 10⁴. With D not estimated (a system whose D is zero) D stays exactly zero.
TEST(InputMatrices, FactorEstimatorAgreesWithTheRegressionOnNoiselessData) {
  const int m = 2, p = 3, n = 4, samples = 1500;
  auto gen = ctrlkit::testing::rng(11);
  std::normal_distribution<double> nd(0.0, 1.0);
  lti::StateSpaceModel sys;
  sys.A = Eigen::MatrixXd::Zero(n, n);
  sys.A.block(0, 0, 2, 2) << 0.7, 0.4, -0.4, 0.7;
  sys.A.block(2, 2, 2, 2) << 0.5, 0.6, -0.6, 0.5;
  sys.B = Eigen::MatrixXd::NullaryExpr(n, m, [&] { return nd(gen); });
  sys.C = Eigen::MatrixXd::NullaryExpr(p, n, [&] { return nd(gen); });
  sys.D = Eigen::MatrixXd::NullaryExpr(p, m, [&] { return nd(gen); });
  const Eigen::VectorXd x0 = Eigen::VectorXd::NullaryExpr(n, [&] { return nd(gen); });
  const Eigen::MatrixXd u = Eigen::MatrixXd::NullaryExpr(samples, m, [&] { return nd(gen); });
  for (const bool with_d : {true, false}) {
    lti::StateSpaceModel truth = sys;
    if (!with_d) truth.D.setZero();
    const Eigen::MatrixXd y = lti::simulate(truth, u, x0);
    for (auto method : {id::SubspaceMethod::n4sid, id::SubspaceMethod::moesp, id::SubspaceMethod::cva}) {
      id::SubspaceOptions o;
      o.method = method;
      o.order = n;
      o.block_rows = 8;
      o.estimate_d = with_d;
      o.input_estimator = id::InputEstimator::regression;
      const auto reg = id::identify_subspace(u, y, o);
      o.input_estimator = id::InputEstimator::factor;
      const auto fac = id::identify_subspace(u, y, o);
      SCOPED_TRACE(::testing::Message() << "method " << int(method) << ", estimate_d " << with_d);
      EXPECT_EQ(fac.status, ctrlkit::Status::success);
      EXPECT_EQ(fac.regression_unknowns, n + n * m + (with_d ? p * m : 0));
      EXPECT_EQ(fac.regression_rank, fac.regression_unknowns);
      EXPECT_TRUE(ctrlkit::testing::near_rel(fac.model.B, reg.model.B, 1e-9));
      EXPECT_TRUE(ctrlkit::testing::near_rel(fac.model.D, reg.model.D, 1e-9));
      EXPECT_TRUE(ctrlkit::testing::near_rel(fac.model.x0, reg.model.x0, 1e-9));
      EXPECT_TRUE(ctrlkit::testing::near_rel(lti::markov_parameters(fac.model, 12),
                                             lti::markov_parameters(truth, 12), 1e-9));
      if (!with_d) {
        EXPECT_EQ(fac.model.D.cwiseAbs().maxCoeff(), 0.0);
      }
    }
  }
}

// The x0 regression of InputEstimator::factor (`InitialStateAccumulator`) has a per-sample kernel compiled
// for 1 <= n <= 8 and one with a run-time n: both on noise-free data from a 2-input, 2-output system
// (rotation blocks of radius 0.97 down to 0.5), where the least squares is consistent and x0 must be the
// true one up to the regressor's conditioning times rounding (measured while writing the test: 5e-15 and
// 1.2e-14 for n = 3 and 10, entries O(1), scaled condition numbers 2.5 and 4.2; the tolerance 1e-12
// leaves a factor of 80). The record (3000 samples) outlasts the decay of C A^k (0.97^k < 1e-30 from
// about sample 2270): `decayed` is then set, and further samples change nothing (the same x0, bit for
// bit). Pushed in chunks of 1, 7, 100, 300 and the rest, the result is the one-push result up to the
// QR's summation order, and equals `estimate_initial_state` (rows built from `lti::simulate`, a separate
// derivation of the same regression): measured below 3e-15, tolerance 1e-13.
TEST(InputMatrices, InitialStateKernelsGiveTheTrueStateAndStopOnceDecayed) {
  for (const int n : {3, 10}) {
    SCOPED_TRACE(::testing::Message() << "n = " << n);
    const int m = 2, p = 2, samples = 3000;
    auto gen = ctrlkit::testing::rng(17);
    std::normal_distribution<double> nd(0.0, 1.0);
    const double radius[] = {0.97, 0.9, 0.8, 0.7, 0.5}, angle[] = {0.1, 0.5, 0.9, 1.4, 2.0};
    lti::StateSpaceModel sys;
    sys.A = Eigen::MatrixXd::Zero(n, n);
    for (int b = 0; 2 * b < n; ++b) {
      if (2 * b + 1 == n) {
        sys.A(2 * b, 2 * b) = radius[b];
      } else {
        const double r = radius[b], w = angle[b];
        sys.A.block(2 * b, 2 * b, 2, 2) << r * std::cos(w), -r * std::sin(w), r * std::sin(w),
            r * std::cos(w);
      }
    }
    sys.B = Eigen::MatrixXd::NullaryExpr(n, m, [&] { return nd(gen); });
    sys.C = Eigen::MatrixXd::NullaryExpr(p, n, [&] { return nd(gen); });
    sys.D = Eigen::MatrixXd::NullaryExpr(p, m, [&] { return nd(gen); });
    sys.x0 = Eigen::VectorXd::NullaryExpr(n, [&] { return nd(gen); });
    const Eigen::MatrixXd u = Eigen::MatrixXd::NullaryExpr(samples, m, [&] { return nd(gen); });
    const Eigen::MatrixXd y = lti::simulate(sys, u, sys.x0);

    id::InitialStateAccumulator whole(sys.A, sys.B, sys.C, sys.D);
    whole.push(u, y);
    EXPECT_TRUE(whole.decayed());
    Eigen::Index rank = 0;
    Eigen::VectorXd sv;
    const Eigen::VectorXd x0 = whole.solve(1e-10, rank, sv);
    EXPECT_EQ(rank, n);
    EXPECT_EQ(sv.size(), n);
    EXPECT_TRUE(ctrlkit::testing::near_rel(x0, sys.x0, 1e-12));
    EXPECT_TRUE(ctrlkit::testing::near_rel(x0, id::estimate_initial_state(sys, u, y), 1e-13));

    id::InitialStateAccumulator chunked(sys.A, sys.B, sys.C, sys.D);
    Eigen::Index k = 0;
    for (const Eigen::Index size : {1, 7, 100, 300, samples - 408}) {
      EXPECT_FALSE(chunked.decayed());
      chunked.push(u.middleRows(k, size), y.middleRows(k, size));
      k += size;
    }
    EXPECT_EQ(chunked.samples(), samples);
    Eigen::Index rank2 = 0;
    EXPECT_TRUE(ctrlkit::testing::near_rel(chunked.solve(1e-10, rank2, sv), x0, 1e-13));

    whole.push(u.topRows(500), -y.topRows(500));  // after the decay: counted, no effect
    EXPECT_EQ(whole.samples(), samples + 500);
    const Eigen::VectorXd again = whole.solve(1e-10, rank, sv);
    EXPECT_EQ((again - x0).cwiseAbs().maxCoeff(), 0.0);
  }
}

// The streamed identification with the factor's B, D reads the record a second time only for x0, and
// gives the in-memory result (same correlation up to summation order, so the same model to ~1e-9 as in
// IdentifySubspaceStreamed.EqualsTheBatchIdentification); without x0 it reads the record once.
TEST(InputMatrices, FactorEstimatorStreamedEqualsInMemory) {
  const auto est = ctrlkit::testing::sys4_record("est_1e4.csv");
  id::SubspaceOptions o;
  o.order = 4;
  o.factorization = id::Factorization::cholesky;
  o.input_estimator = id::InputEstimator::factor;
  const auto batch = id::identify_subspace(est.u, est.y, o);
  ASSERT_FALSE(batch.used_qr);
  for (const bool with_x0 : {true, false}) {
    o.estimate_x0 = with_x0;
    const auto ref = with_x0 ? batch : id::identify_subspace(est.u, est.y, o);
    int passes = 0;
    const auto streamed =
        id::identify_subspace_streamed(2, 2, ctrlkit::testing::growing_chunks(est, passes), o);
    EXPECT_EQ(passes, with_x0 ? 2 : 1);
    EXPECT_TRUE(ctrlkit::testing::near_rel(streamed.model.B, ref.model.B, 1e-9));
    EXPECT_TRUE(ctrlkit::testing::near_rel(streamed.model.D, ref.model.D, 1e-9));
    EXPECT_TRUE(ctrlkit::testing::near_rel(streamed.model.x0, ref.model.x0, 1e-9));
    if (!with_x0) {
      EXPECT_EQ(streamed.model.x0.cwiseAbs().maxCoeff(), 0.0);
    }
  }
}

}  // namespace
