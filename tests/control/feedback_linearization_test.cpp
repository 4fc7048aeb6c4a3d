// SPDX-License-Identifier: BSD-3-Clause
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include <ctrlkit/control/feedback_linearization.hpp>
#include <ctrlkit/models/atan_system.hpp>
#include <ctrlkit/models/flexible_joint.hpp>

#include "autodiff/lie_test_models.hpp"
#include "support/test_support.hpp"

namespace {

using namespace ctrlkit;
using control::FeedbackLinearization;
using control::SinusoidReference;
using control::TrackingGains;

SinusoidReference<1> minus_cosine() {
  return SinusoidReference<1>(Vector<double, 1>(1.0), Vector<double, 1>(1.0),
                              Vector<double, 1>(-std::numbers::pi / 2), Vector<double, 1>(0.0));
}

TEST(FeedbackLinearization, EqualsThePapersClosedForm180OnSystem177) {
  // alpha = (256, 16), eps = 1, y_d = -cos t:
  // u = (x2^2 + 1) [cos t - 256 (x1 + cos t) - 16 (atan x2 - sin t)]
  const FeedbackLinearization<2, models::AtanSystem, SinusoidReference<1>> fl(
      models::AtanSystem{}, Eigen::Matrix<int, 1, 1>(2),
      TrackingGains::uniform(1, Eigen::Vector2d(256, 16), 1.0), minus_cosine());
  auto gen = ctrlkit::testing::rng(177);
  std::uniform_real_distribution<double> state(-2, 2), time(0, 10);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector2d x(state(gen), state(gen));
    const double t = time(gen);
    const double expected =
        (x(1) * x(1) + 1) * (std::cos(t) - 256 * (x(0) + std::cos(t)) - 16 * (std::atan(x(1)) - std::sin(t)));
    const auto step = fl.evaluate(t, x);
    ASSERT_EQ(step.status, Status::success);
    // Same arithmetic in a different order: a few ulps of |u| <= ~3e3.
    EXPECT_NEAR(step.u(0), expected, 1e-12 * std::max(1.0, std::abs(expected)));
  }
}

TEST(FeedbackLinearization, ClosedLoopOutputDerivativeEqualsVirtualInput) {
  // The defining identity: y^(r) = L_f^r h + L_g L_f^(r-1) h u = v. Checked on the flexible joint
  // (relative degree 4) with an independent Lie evaluation of y^(4) along f + g u.
  using Model = models::FlexibleJoint;
  const Model model{};
  const auto gains = TrackingGains::uniform(1, Eigen::Vector4d(1, 4, 6, 4), 0.5);
  const FeedbackLinearization<4, Model, SinusoidReference<1>> fl(model, Eigen::Matrix<int, 1, 1>(4), gains,
                                                                 minus_cosine());
  auto gen = ctrlkit::testing::rng(4);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Vector4d x = ctrlkit::testing::uniform_vector<4>(gen, -1, 1);
    const auto step = fl.evaluate(0.3, x);
    ASSERT_EQ(step.status, Status::success);
    const auto d = ad::decoupling<4>(model, x, Eigen::Matrix<int, 1, 1>(4));
    const double y4 = d.b(0) + d.A(0, 0) * step.u(0);
    EXPECT_NEAR(y4, step.v(0), 1e-9 * std::max(1.0, std::abs(step.v(0))));
  }
}

TEST(FeedbackLinearization, SingularDecouplingIsReportedNotNaN) {
  const auto ref = control::ConstantReference<1>(Vector<double, 1>(1.0));
  const auto gains = TrackingGains::uniform(1, Vector<double, 1>(2.0), 1.0);
  const FeedbackLinearization<1, ctrlkit::testing::GainVanishesOnAxis, control::ConstantReference<1>> fl(
      ctrlkit::testing::GainVanishesOnAxis{}, Eigen::Matrix<int, 1, 1>(1), gains, ref);
  const auto step = fl.evaluate(0.0, Eigen::Vector2d(0.0, 0.5));
  EXPECT_EQ(step.status, Status::singular_decoupling);
  EXPECT_TRUE(std::isinf(step.condition));
  EXPECT_EQ(step.u(0), 0.0);
  EXPECT_EQ(step.x(1), 0.5);
  // Away from the singularity: u = (v - b) / x1 with v = -2 (x1 - 1).
  const auto ok = fl.evaluate(0.0, Eigen::Vector2d(0.5, 0.5));
  EXPECT_EQ(ok.status, Status::success);
  EXPECT_NEAR(ok.u(0), -2 * (0.5 - 1) / 0.5, ctrlkit::testing::tol::exact);
}

TEST(FeedbackLinearization, DampedLeastSquaresStaysBoundedAtTheSingularity) {
  control::FeedbackLinearizationOptions options;
  options.singular_policy = control::SingularPolicy::damped_least_squares;
  options.max_condition = 1e6;
  options.damping = 1e-3;
  const FeedbackLinearization<1, ctrlkit::testing::GainVanishesOnAxis, control::ConstantReference<1>> fl(
      ctrlkit::testing::GainVanishesOnAxis{}, Eigen::Matrix<int, 1, 1>(1),
      TrackingGains::uniform(1, Vector<double, 1>(2.0), 1.0),
      control::ConstantReference<1>(Vector<double, 1>(1.0)), options);
  const double x1 =
      1e-9;  // cond = inf for a 1x1 A only at 0; 1e-9 is far beyond max_condition relative scale
  const auto step = fl.evaluate(0.0, Eigen::Vector2d(x1, 0.0));
  ASSERT_TRUE(std::isfinite(step.u(0)));
  // DLS with lambda = damping |A|_1 = 1e-12: u = a (v - b) / (a^2 + lambda^2) = a v / (a^2 + 1e-24).
  const double v = -2 * (x1 - 1), lambda = 1e-3 * x1;
  EXPECT_NEAR(step.u(0), x1 * v / (x1 * x1 + lambda * lambda), 1e-6 * std::abs(v / x1));
}

TEST(FeedbackLinearization, SaturationClipsAndReportsTheExcess) {
  control::FeedbackLinearizationOptions options;
  options.u_max = Eigen::VectorXd::Constant(1, 10.0);
  const FeedbackLinearization<2, models::AtanSystem, SinusoidReference<1>> fl(
      models::AtanSystem{}, Eigen::Matrix<int, 1, 1>(2),
      TrackingGains::uniform(1, Eigen::Vector2d(256, 16), 1.0), minus_cosine(), options);
  const auto step = fl.evaluate(0.0, Eigen::Vector2d(-1.0, 0.0));
  // Unsaturated: (0 + 1) [1 - 256 (-1 + 1) - 16 (0 - 0)] = 1: inside the limit.
  EXPECT_FALSE(step.saturated);
  EXPECT_NEAR(step.u(0), 1.0, 1e-12);
  const auto big = fl.evaluate(0.0, Eigen::Vector2d(1.0, 0.0));  // (1)[1 - 512] = -511
  EXPECT_TRUE(big.saturated);
  EXPECT_EQ(big.u(0), -10.0);
  EXPECT_NEAR(big.clipped, 501.0, 1e-9);
  EXPECT_NEAR(big.u_unsaturated(0), -511.0, 1e-9);
  // A non-finite state is reported under the member called (not the decoupling helper inside it).
  try {
    (void)fl.evaluate(0.0, Eigen::Vector2d(std::numeric_limits<double>::infinity(), 0.0));
    FAIL() << "no exception";
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "ctrlkit::control::FeedbackLinearization::evaluate: x(0) is not finite");
  }
}

TEST(FeedbackLinearization, RejectsGainsThatDoNotMatchTheRelativeDegree) {
  try {
    const FeedbackLinearization<2, models::AtanSystem, SinusoidReference<1>> fl(
        models::AtanSystem{}, Eigen::Matrix<int, 1, 1>(2),
        TrackingGains::uniform(1, Vector<double, 1>(3.0), 1.0), minus_cosine());
    FAIL() << "no exception";
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected 2 coefficients"), std::string::npos) << e.what();
  }
}

// y = x1 with x1' = x2^3 + u, x2' = 0: A = 1 everywhere, b(x) = L_f h = x2^3 overflows for x2 > ~5.6e102.
struct CubicDrift {
  static constexpr int state_dim = 2, input_dim = 1, output_dim = 1;
  template <class S>
  Vector<S, 2> drift(const Vector<S, 2>& x) const {
    return Vector<S, 2>(x(1) * x(1) * x(1), S(0));
  }
  template <class S>
  Matrix<S, 2, 1> input_matrix(const Vector<S, 2>& /*x*/) const {
    return Matrix<S, 2, 1>(S(1), S(0));
  }
  template <class S>
  Vector<S, 1> output(const Vector<S, 2>& x) const {
    return Vector<S, 1>(x(0));
  }
};

// A reference whose derivative is not finite from t = 1 on (a user's signal gone wrong).
struct BrokenReference {
  [[nodiscard]] control::ReferenceDerivatives<1> derivatives(double t, int order) const {
    control::ReferenceDerivatives<1> d = control::ReferenceDerivatives<1>::Zero(1, order + 1);
    if (t >= 1.0) d(0, order) = std::numeric_limits<double>::quiet_NaN();
    return d;
  }
};

// Gap 8 of docs/errors.md: a finite state at which b(x) overflows used to give u = -inf with `success`.
// Now: no command, `singular_decoupling`, `non_finite`, whatever the policy; at x2 = 1 the same controller
// gives the closed form u = v - b = -2 (x1 - 1) - 1.
TEST(FeedbackLinearization, NonFiniteDecouplingTermsAreReportedNotReturned) {
  const auto gains = TrackingGains::uniform(1, Vector<double, 1>(2.0), 1.0);
  for (auto policy : {control::SingularPolicy::report, control::SingularPolicy::damped_least_squares}) {
    control::FeedbackLinearizationOptions options;
    options.singular_policy = policy;
    const FeedbackLinearization<1, CubicDrift, control::ConstantReference<1>> fl(
        CubicDrift{}, Eigen::Matrix<int, 1, 1>(1), gains,
        control::ConstantReference<1>(Vector<double, 1>(1.0)), options);
    const auto step = fl.evaluate(0.0, Eigen::Vector2d(0.5, 1e110));
    EXPECT_EQ(step.status, Status::singular_decoupling);
    EXPECT_TRUE(step.non_finite);
    EXPECT_EQ(step.u(0), 0.0);
    EXPECT_EQ(step.u_unsaturated(0), 0.0);
    const auto ok = fl.evaluate(0.0, Eigen::Vector2d(0.5, 1.0));
    EXPECT_EQ(ok.status, Status::success);
    EXPECT_FALSE(ok.non_finite);
    EXPECT_NEAR(ok.u(0), -2.0 * (0.5 - 1.0) - 1.0, ctrlkit::testing::tol::exact);
  }
}

// Gap 8: a reference that is not finite at t is the caller's input: refused with the member's name; a
// negative or NaN damping is refused by the constructor (it used to reach the damped solve).
TEST(FeedbackLinearization, NonFiniteReferenceAndBadDampingAreRefused) {
  const auto gains = TrackingGains::uniform(1, Vector<double, 1>(2.0), 1.0);
  const FeedbackLinearization<1, CubicDrift, BrokenReference> fl(CubicDrift{}, Eigen::Matrix<int, 1, 1>(1),
                                                                 gains, BrokenReference{});
  EXPECT_EQ(fl.evaluate(0.5, Eigen::Vector2d(0.5, 1.0)).status, Status::success);
  try {
    (void)fl.evaluate(2.0, Eigen::Vector2d(0.5, 1.0));
    FAIL() << "no exception";
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "ctrlkit::control::FeedbackLinearization::evaluate: reference at t = 2: expected finite "
                 "entries, got nan at (0, 1)");
  }
  for (double damping : {-1e-3, 0.0, std::numeric_limits<double>::quiet_NaN()}) {
    control::FeedbackLinearizationOptions options;
    options.singular_policy = control::SingularPolicy::damped_least_squares;
    options.damping = damping;
    CTRLKIT_EXPECT_INVALID((FeedbackLinearization<1, CubicDrift, BrokenReference>(
                               CubicDrift{}, Eigen::Matrix<int, 1, 1>(1), gains, BrokenReference{}, options)),
                           "ctrlkit::control::FeedbackLinearization: damping: expected finite and > 0, got ");
  }
}

}  // namespace
