// SPDX-License-Identifier: BSD-3-Clause
#include <string>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/status.hpp>

namespace {
void needs_positive(double x) { CTRLKIT_REQUIRE(x > 0, "ctrlkit::needs_positive", "x: expected > 0, got ", x); }
void needs_square(const Eigen::MatrixXd& a) {
  CTRLKIT_REQUIRE_SIZE(a, a.rows(), a.rows(), "ctrlkit::needs_square", "A");
}
}  // namespace

TEST(Require, ThrowsInvalidArgumentNamingFunctionAndValues) {
  EXPECT_NO_THROW(needs_positive(1.0));
  try {
    needs_positive(-2.5);
    FAIL() << "no exception";
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "ctrlkit::needs_positive: x: expected > 0, got -2.5");
  }
}

TEST(RequireSize, MessageGivesExpectedAndActualShape) {
  try {
    needs_square(Eigen::MatrixXd::Zero(4, 3));
    FAIL() << "no exception";
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "ctrlkit::needs_square: A: expected 4x4, got 4x3");
  }
}

TEST(Status, EveryStatusHasADistinctName) {
  using ctrlkit::Status;
  EXPECT_EQ(ctrlkit::to_string(Status::success), "success");
  EXPECT_EQ(ctrlkit::to_string(Status::singular_decoupling), "singular_decoupling");
  EXPECT_NE(ctrlkit::to_string(Status::not_hurwitz), ctrlkit::to_string(Status::singular));
}

#ifndef NDEBUG
TEST(AssertDeathTest, AbortsOnBrokenInvariantInDebug) {
  EXPECT_DEATH(CTRLKIT_ASSERT(1 + 1 == 3, "arithmetic"), "internal assertion");
}
#endif
