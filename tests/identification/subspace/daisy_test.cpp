// SPDX-License-Identifier: BSD-3-Clause
#include <string>

#include <gtest/gtest.h>

#include <ctrlkit/identification/subspace.hpp>
#include <ctrlkit/lti.hpp>
#include <support/test_support.hpp>

namespace {

namespace id = ctrlkit::identification;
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

Eigen::VectorXd validation_fit(const Split& d, SubspaceMethod method, Eigen::Index n, Eigen::Index s) {
  id::SubspaceOptions o;
  o.method = method;
  o.order = n;
  o.block_rows = s;
  const auto r = id::identify_subspace(d.ue, d.ye, o);
  const Eigen::VectorXd x0 = id::estimate_initial_state(r.model, d.uv, d.yv);
  return lti::fit_percent(d.yv, lti::simulate(r.model, d.uv, x0));
}

// Hair dryer (DaISy), n = 4, s = 10: SLICOT reaches 85.9 % simulation fit with estimated x0; measured here
// 92.00 / 92.00 / 91.98 % (N4SID / MOESP / CVA).
TEST(DaisyDryer, ValidationFitAtLeastSlicot) {
  const std::string file = ctrlkit::testing::data_file("daisy/dryer.dat");
  if (file.empty()) GTEST_SKIP() << "daisy/dryer.dat not found under CTRLKIT_DATA_DIR";
  const Split d = split(id::read_table(file), 1);
  for (auto method : {SubspaceMethod::n4sid, SubspaceMethod::moesp, SubspaceMethod::cva}) {
    const Eigen::VectorXd fit = validation_fit(d, method, 4, 10);
    EXPECT_GE(fit(0), 85.9) << "method " << int(method);
  }
}

// CD player arm (DaISy), n = 4, s = 15: SLICOT 61.5 / 76.9 %; measured here 68.2 / 77.8 (N4SID),
// 70.1 / 78.4 (MOESP), 69.0 / 79.1 % (CVA).
TEST(DaisyCdPlayerArm, ValidationFitAtLeastSlicot) {
  const std::string file = ctrlkit::testing::data_file("daisy/CD_player_arm.dat");
  if (file.empty()) GTEST_SKIP() << "daisy/CD_player_arm.dat not found under CTRLKIT_DATA_DIR";
  const Split d = split(id::read_table(file), 2);
  for (auto method : {SubspaceMethod::n4sid, SubspaceMethod::moesp, SubspaceMethod::cva}) {
    const Eigen::VectorXd fit = validation_fit(d, method, 4, 15);
    EXPECT_GE(fit(0), 61.5) << "method " << int(method);
    EXPECT_GE(fit(1), 76.9) << "method " << int(method);
  }
}

}  // namespace
