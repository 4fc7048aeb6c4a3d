// SPDX-License-Identifier: BSD-3-Clause
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <ctrlkit/identification/subspace.hpp>
#include <ctrlkit/lti.hpp>
#include <support/test_support.hpp>

namespace {

namespace id = ctrlkit::identification::subspace;
namespace lti = ctrlkit::lti;
using id::SubspaceMethod;

struct Split {
  Eigen::MatrixXd ue, ye, uv, yv;
};

// First half estimation, second half validation, each half with its own mean removed.
Split split(const Eigen::MatrixXd& t, Eigen::Index m) {
  const Eigen::Index h = t.rows() / 2;
  Eigen::MatrixXd e = t.topRows(h), v = t.bottomRows(t.rows() - h);
  e.rowwise() -= e.colwise().mean();
  v.rowwise() -= v.colwise().mean();
  return {e.leftCols(m), e.rightCols(t.cols() - m), v.leftCols(m), v.rightCols(t.cols() - m)};
}

Eigen::VectorXd validation_fit(const Split& d, SubspaceMethod method, Eigen::Index n, Eigen::Index s,
                               id::InputEstimator estimator = id::InputEstimator::regression) {
  id::SubspaceOptions o;
  o.input_estimator = estimator;
  o.method = method;
  o.order = n;
  o.block_rows = s;
  const auto r = id::identify_subspace(d.ue, d.ye, o);
  const Eigen::VectorXd x0 = id::estimate_initial_state(r.model, d.uv, d.yv);
  return lti::fit_percent(d.yv, lti::simulate(r.model, d.uv, x0));
}

// Estimation half's mean removed from both halves: the preprocessing of the SLICOT run quoted below.
Split split_estimation_mean(const Eigen::MatrixXd& t, Eigen::Index m) {
  const Eigen::Index h = t.rows() / 2;
  Eigen::MatrixXd e = t.topRows(h), v = t.bottomRows(t.rows() - h);
  const Eigen::RowVectorXd mean = e.colwise().mean();
  e.rowwise() -= mean;
  v.rowwise() -= mean;
  return {e.leftCols(m), e.rightCols(t.cols() - m), v.leftCols(m), v.rightCols(t.cols() - m)};
}

// Hair dryer (DaISy), n = 4, s = 10, x0 estimated on the validation half. Comparisons with SLICOT (Octave's
// `n4sid`, the figures of issue #18, reproduced by tools/slicot_compare: 85.9 and 91.9 %, Octave 7.3.0,
// control 3.4.0, 2026-12-18) hold only under identical preprocessing, and there the methods tie:
//   estimation half's mean removed from both halves: SLICOT 85.9 %, ctrlkit 85.8 / 85.8 / 85.9 %
//   (N4SID / MOESP / CVA);
//   each half's own mean removed: SLICOT 91.9–92.1 %, ctrlkit 92.00 / 92.00 / 91.98 %.
// (The 92 % of the second preprocessing is not "better than SLICOT's 85.9 %": the two figures belong to
// different preprocessing.) Bounds: SLICOT's figure - 0.2 points.
TEST(DaisyDryer, ValidationFitTiesSlicotUnderTheSamePreprocessing) {
  const std::string file = ctrlkit::testing::data_file("daisy/dryer.dat");
  if (file.empty()) GTEST_SKIP() << "daisy/dryer.dat not found under CTRLKIT_DATA_DIR";
  const Eigen::MatrixXd t = id::read_table(file);
  const Split own = split(t, 1), shared = split_estimation_mean(t, 1);
  for (auto method : {SubspaceMethod::n4sid, SubspaceMethod::moesp, SubspaceMethod::cva}) {
    EXPECT_GE(validation_fit(shared, method, 4, 10)(0), 85.9 - 0.2) << "method " << int(method);
    EXPECT_GE(validation_fit(own, method, 4, 10)(0), 91.9 - 0.2) << "method " << int(method);
  }
}

// CD player arm (DaISy), n = 4, s = 15, x0 estimated on the validation half. SLICOT's figures are those of
// tools/slicot_compare (Octave 7.3.0, control 3.4.0, run 2026-12-18; docs/subspace.md), under the same
// two preprocessings: each half's own mean removed, SLICOT 64.8 / 78.3 %, ctrlkit 68.2 / 77.8 (N4SID),
// 70.1 / 78.4 (MOESP), 69.0 / 79.1 % (CVA); the estimation half's mean removed from both halves (the
// preprocessing of the 61.5 / 76.9 % quoted in issue #18), SLICOT 61.5 / 76.9 %, ctrlkit 66.2 / 76.9,
// 68.5 / 77.3, 67.0 / 78.1 %. MOESP is SLICOT's weighting (like for like) and ties or beats it on both
// outputs; the bound is SLICOT's figure - 0.2 points for MOESP and CVA. Unweighted N4SID (a weighting no
// SLICOT routine computes) is 0.5 points below on y2 with own means and keeps the earlier floor (61.5
// / 76.9).
TEST(DaisyCdPlayerArm, ValidationFitTiesOrBeatsSlicotUnderTheSamePreprocessing) {
  const std::string file = ctrlkit::testing::data_file("daisy/CD_player_arm.dat");
  if (file.empty()) GTEST_SKIP() << "daisy/CD_player_arm.dat not found under CTRLKIT_DATA_DIR";
  const Eigen::MatrixXd t = id::read_table(file);
  const Split own = split(t, 2), shared = split_estimation_mean(t, 2);
  for (auto method : {SubspaceMethod::n4sid, SubspaceMethod::moesp, SubspaceMethod::cva}) {
    const bool like = method != SubspaceMethod::n4sid;
    const Eigen::VectorXd fo = validation_fit(own, method, 4, 15), fs = validation_fit(shared, method, 4, 15);
    EXPECT_GE(fo(0), like ? 64.8 - 0.2 : 61.5) << "own means, method " << int(method);
    EXPECT_GE(fo(1), like ? 78.3 - 0.2 : 76.9) << "own means, method " << int(method);
    EXPECT_GE(fs(0), 61.5 - 0.2) << "estimation mean, method " << int(method);
    EXPECT_GE(fs(1), 76.9 - 0.2) << "estimation mean, method " << int(method);
  }
}

// Robot arm (DaISy), n = 4, s = 10, each half's own mean removed, x0 estimated on the validation half:
// SLICOT (tools/slicot_compare, as above) 95.5 % (the same with the estimation half's mean), ctrlkit MOESP
// and CVA 96.7 %. Bound: SLICOT's figure - 0.2 points. N4SID (1.4 %, an unstable n = 4 model on this
// record) is not SLICOT's weighting and is not compared.
TEST(DaisyRobotArm, ValidationFitTiesOrBeatsSlicot) {
  const std::string file = ctrlkit::testing::data_file("daisy/robot_arm.dat");
  if (file.empty()) GTEST_SKIP() << "daisy/robot_arm.dat not found under CTRLKIT_DATA_DIR";
  const Split own = split(id::read_table(file), 1);
  for (auto method : {SubspaceMethod::moesp, SubspaceMethod::cva})
    EXPECT_GE(validation_fit(own, method, 4, 10)(0), 95.5 - 0.2) << "method " << int(method);
}

// `InputEstimator::factor` is SLICOT's estimator of B and D (from the triangular factor, METH = 'N' of
// IB01BD, which Octave's `n4sid` calls), so with SLICOT's weighting (MOESP) it reproduces SLICOT's fits
// (tools/slicot_compare, own means): measured dryer 92.1 (SLICOT 91.9), CD arm 65.9 / 78.0 (64.8 / 78.3),
// robot arm 95.5 % (95.5). It is not least-squares optimal for the simulation error, which is why the
// default (`regression`) fits better on the CD and robot arms (70.1 / 78.4, 96.7 %). Bound: SLICOT's
// figure - 0.5 points (the same estimator on ctrlkit's own factor, Γ and A, not SLICOT's arithmetic).
TEST(DaisyRecords, FactorInputEstimatorTiesSlicot) {
  struct Case {
    const char* file;
    Eigen::Index m, s;
    std::vector<double> slicot;
  };
  for (const Case& c :
       {Case{"daisy/dryer.dat", 1, 10, {91.9}}, Case{"daisy/CD_player_arm.dat", 2, 15, {64.8, 78.3}},
        Case{"daisy/robot_arm.dat", 1, 10, {95.5}}}) {
    const std::string file = ctrlkit::testing::data_file(c.file);
    if (file.empty()) GTEST_SKIP() << c.file << " not found under CTRLKIT_DATA_DIR";
    const Eigen::VectorXd fit = validation_fit(split(id::read_table(file), c.m), SubspaceMethod::moesp, 4,
                                               c.s, id::InputEstimator::factor);
    for (Eigen::Index i = 0; i < fit.size(); ++i)
      EXPECT_GE(fit(i), c.slicot[std::size_t(i)] - 0.5) << c.file << " output " << i;
  }
}

// The one-step-ahead predictor with the identified K fits at least as well as simulation on every output
// of every real record (both with x0 estimated by `estimate_initial_state` on the validation half). Before
// the noise covariances were taken from the residuals that absorb every input-driven term (see
// `detail::estimate_noise`), N4SID's predictor fitted -23.5 / -41.5 % on the CD arm against 68.2 / 77.8 %
// for simulation. Measured now (N4SID, MOESP, CVA), predictor against simulation:
//   CD arm (n = 4, s = 15): 71.7 / 78.4 vs 68.2 / 77.8, 81.7 / 80.2 vs 70.1 / 78.4, 81.5 / 79.5 vs 69.0
//   / 79.1; dryer (n = 4, s = 10):  95.6 vs 92.0, 95.6 vs 92.0, 95.5 vs 92.0; robot arm (n = 4, s = 10): 61.4
//   vs 1.4, 98.5 vs 96.7, 98.5 vs 96.7.
// SLICOT's predictor (tools/slicot_compare, own means): CD arm 82.1 / 80.2 %, dryer 95.5 %, robot arm 98.8 %.
struct PredictionCase {
  const char* file;
  Eigen::Index inputs, order, block_rows;
};

class DaisyPrediction : public ::testing::TestWithParam<PredictionCase> {};

TEST_P(DaisyPrediction, PredictorFitsAtLeastAsWellAsSimulation) {
  const PredictionCase c = GetParam();
  const std::string file = ctrlkit::testing::data_file(std::string("daisy/") + c.file);
  if (file.empty()) GTEST_SKIP() << "daisy/" << c.file << " not found under CTRLKIT_DATA_DIR";
  const Split d = split(id::read_table(file), c.inputs);
  for (auto method : {SubspaceMethod::n4sid, SubspaceMethod::moesp, SubspaceMethod::cva}) {
    id::SubspaceOptions o;
    o.method = method;
    o.order = c.order;
    o.block_rows = c.block_rows;
    const auto r = id::identify_subspace(d.ue, d.ye, o);
    ASSERT_EQ(r.noise_status, ctrlkit::Status::success);
    const Eigen::VectorXd x0 = id::estimate_initial_state(r.model, d.uv, d.yv);
    const Eigen::VectorXd sim = lti::fit_percent(d.yv, lti::simulate(r.model, d.uv, x0));
    const Eigen::VectorXd pred = lti::fit_percent(d.yv, lti::predict(r.model, d.uv, d.yv, x0));
    for (Eigen::Index i = 0; i < sim.size(); ++i)
      EXPECT_GE(pred(i), sim(i)) << c.file << ", method " << int(method) << ", output " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Records, DaisyPrediction,
                         ::testing::Values(PredictionCase{"CD_player_arm.dat", 2, 4, 15},
                                           PredictionCase{"dryer.dat", 1, 4, 10},
                                           PredictionCase{"robot_arm.dat", 1, 4, 10}));

}  // namespace

namespace {

// The automatic order on the real records: it comes from the leading values (n <= p s / 2), the model is
// stable unless the choice is flagged as not clear-cut, and the rule warns where the values decay without a
// dominant gap. Measured (halves with their own means): CD arm s = 15: N4SID n = 2 (σ2/σ3 = 23.8, next 3.3:
// clear-cut), MOESP n = 2 (gap 1.61, next 1.42: warned), CVA n = 1 (warned); dryer s = 10: n = 2, 2, 3, all
// warned; robot arm s = 10: N4SID n = 5 (warned), MOESP n = 4 (σ4/σ5 = 119, next 5.6: clear-cut), CVA n = 2
// (warned). The rule this replaced searched every value and returned orders up to 52 on multi-output records,
// without a warning.
struct OrderCase {
  const char* file;
  Eigen::Index inputs, block_rows;
  bool moesp_clear_cut;
};

class DaisyOrder : public ::testing::TestWithParam<OrderCase> {};

TEST_P(DaisyOrder, AutomaticOrderIsLeadingStableAndWarned) {
  const OrderCase c = GetParam();
  const std::string file = ctrlkit::testing::data_file(std::string("daisy/") + c.file);
  if (file.empty()) GTEST_SKIP() << "daisy/" << c.file << " not found under CTRLKIT_DATA_DIR";
  const Split d = split(id::read_table(file), c.inputs);
  for (auto method : {SubspaceMethod::n4sid, SubspaceMethod::moesp, SubspaceMethod::cva}) {
    id::SubspaceOptions o;
    o.method = method;
    o.block_rows = c.block_rows;
    const auto r = id::identify_subspace(d.ue, d.ye, o);
    EXPECT_TRUE(r.order_automatic);
    EXPECT_GE(r.order, 1);
    EXPECT_LE(r.order, d.ye.cols() * c.block_rows / 2) << r.order_reason;
    // An unstable model is acceptable only with the warning (robot arm, N4SID: n = 5, radius 1.25).
    EXPECT_TRUE(r.spectral_radius < 1.0 || !r.order_clear_cut) << c.file << ", method " << int(method);
    EXPECT_FALSE(r.order_reason.empty());
    if (method == SubspaceMethod::moesp) {
      EXPECT_EQ(r.order_clear_cut, c.moesp_clear_cut) << r.order_reason;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Records, DaisyOrder,
                         ::testing::Values(OrderCase{"CD_player_arm.dat", 2, 15, false},
                                           OrderCase{"dryer.dat", 1, 10, false},
                                           OrderCase{"robot_arm.dat", 1, 10, true}));

}  // namespace
