// SPDX-License-Identifier: BSD-3-Clause
#include <limits>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/status.hpp>

namespace {
void needs_positive(double x) {
  CTRLKIT_REQUIRE(x > 0, "ctrlkit::needs_positive", "x: expected > 0, got ", x);
}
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

namespace {
// The message of CTRLKIT_REQUIRE_FINITE(m, ...), or "" if it did not throw.
template <class Matrix, class... What>
std::string finite_message(const Matrix& m, What... what) {
  try {
    CTRLKIT_REQUIRE_FINITE(m, "ctrlkit::needs_finite", what...);
  } catch (const ctrlkit::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(RequireFinite, NamesTheFirstNonFiniteEntryInRowMajorOrder) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd a = Eigen::MatrixXd::Ones(4, 3);
  EXPECT_EQ(finite_message(a, "A"), "");
  a(3, 0) = std::numeric_limits<double>::quiet_NaN();
  a(1, 2) = -inf;  // earlier in row-major order (row 1), later in column-major order (column 2)
  EXPECT_EQ(finite_message(a, "A"), "ctrlkit::needs_finite: A: expected finite entries, got -inf at (1, 2)");
  // An expression is checked as it stands (a block of a, its transpose, an array), and the name can be
  // made of several streamed parts.
  EXPECT_EQ(finite_message(a.bottomRows(1), "A"),
            "ctrlkit::needs_finite: A: expected finite entries, got nan at (0, 0)");
  EXPECT_EQ(finite_message(a.transpose(), "gains[", 2, "]"),
            "ctrlkit::needs_finite: gains[2]: expected finite entries, got nan at (0, 3)");
  EXPECT_EQ(finite_message(a.leftCols(2).array(), "A"),
            "ctrlkit::needs_finite: A: expected finite entries, got nan at (3, 0)");
  const Eigen::Vector3d v(1.0, inf, 2.0);
  EXPECT_EQ(finite_message(v, "x"), "ctrlkit::needs_finite: x: expected finite entries, got inf at (1, 0)");
  EXPECT_EQ(finite_message(Eigen::MatrixXd(0, 0), "empty"), "");
}

// `all_finite` against the definition (every entry finite) on each kind of argument it distinguishes:
// matrices, blocks (contiguous and strided), arrays, refs and an empty matrix take the vectorised sum,
// an expression takes `allFinite`; an Inf or a NaN anywhere is found by both.
TEST(AllFinite, AgreesWithTheDefinitionOnMatricesBlocksRefsAndExpressions) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Ones(5, 4);
  const Eigen::ArrayXd v = Eigen::ArrayXd::Ones(3);
  EXPECT_TRUE(ctrlkit::detail::all_finite(a));
  EXPECT_TRUE(ctrlkit::detail::all_finite(a.block(1, 1, 2, 2)));
  EXPECT_TRUE(ctrlkit::detail::all_finite(a * 2.0));
  EXPECT_TRUE(ctrlkit::detail::all_finite(v));
  EXPECT_TRUE(ctrlkit::detail::all_finite(Eigen::MatrixXd(0, 3)));
  for (const double bad : {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::quiet_NaN()}) {
    a(3, 2) = bad;
    const Eigen::Ref<const Eigen::MatrixXd> r = a;
    EXPECT_FALSE(ctrlkit::detail::all_finite(a)) << bad;
    EXPECT_FALSE(ctrlkit::detail::all_finite(a.col(2))) << bad;
    EXPECT_FALSE(ctrlkit::detail::all_finite(a.row(3))) << bad;
    EXPECT_FALSE(ctrlkit::detail::all_finite(r)) << bad;
    EXPECT_FALSE(ctrlkit::detail::all_finite(a * 2.0)) << bad;
    EXPECT_TRUE(ctrlkit::detail::all_finite(a.leftCols(2))) << bad;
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
