// SPDX-License-Identifier: BSD-3-Clause
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include <ctrlkit/analysis/stability.hpp>
#include <ctrlkit/control/reference.hpp>
#include <ctrlkit/control/tracking_gains.hpp>

#include "support/test_support.hpp"

namespace {

using namespace ctrlkit;
using ctrlkit::control::ConstantReference;
using ctrlkit::control::MinimumJerkReference;
using ctrlkit::control::SinusoidReference;
using ctrlkit::control::TrackingGains;
namespace tol = ::ctrlkit::testing::tol;

static_assert(control::ReferenceSignal<ConstantReference<2>, 2>);
static_assert(control::ReferenceSignal<SinusoidReference<1>, 1>);
static_assert(control::ReferenceSignal<MinimumJerkReference<3>, 3>);

TEST(SinusoidReference, MinusCosineAndItsDerivatives) {
  // -cos t = sin(t - pi/2): derivatives sin t, cos t, -sin t.
  const SinusoidReference<1> r(Vector<double, 1>(1.0), Vector<double, 1>(1.0),
                               Vector<double, 1>(-std::numbers::pi / 2), Vector<double, 1>(0.0));
  for (double t : {0.0, 0.4, 2.5}) {
    const auto d = r.derivatives(t, 3);
    EXPECT_NEAR(d(0, 0), -std::cos(t), tol::exact);
    EXPECT_NEAR(d(0, 1), std::sin(t), tol::exact);
    EXPECT_NEAR(d(0, 2), std::cos(t), tol::exact);
    EXPECT_NEAR(d(0, 3), -std::sin(t), tol::exact);
  }
}

TEST(MinimumJerkReference, MatchesQuinticAndIsFlatAtTheEnds) {
  const double t0 = 1.0, t1 = 3.0, T = t1 - t0;
  const MinimumJerkReference<1> r(Vector<double, 1>(0.5), Vector<double, 1>(2.5), t0, t1);
  const double t = 1.7, tau = (t - t0) / T, h = 2.0;
  const auto d = r.derivatives(t, 3);
  EXPECT_NEAR(d(0, 0), 0.5 + h * (10 * std::pow(tau, 3) - 15 * std::pow(tau, 4) + 6 * std::pow(tau, 5)),
              tol::exact);
  EXPECT_NEAR(d(0, 1), h * (30 * tau * tau - 60 * std::pow(tau, 3) + 30 * std::pow(tau, 4)) / T, tol::exact);
  EXPECT_NEAR(d(0, 2), h * (60 * tau - 180 * tau * tau + 120 * std::pow(tau, 3)) / (T * T), tol::exact);
  EXPECT_NEAR(d(0, 3), h * (60 - 360 * tau + 360 * tau * tau) / (T * T * T), tol::exact);
  const auto before = r.derivatives(0.0, 2), after = r.derivatives(5.0, 2);
  EXPECT_EQ(before(0, 0), 0.5);
  EXPECT_EQ(after(0, 0), 2.5);
  EXPECT_EQ(after(0, 1), 0.0);
  EXPECT_EQ(after(0, 2), 0.0);
}

TEST(ConstantReference, DerivativesAreZero) {
  const ConstantReference<2> r(Vector<double, 2>(0.1, -0.2));
  const auto d = r.derivatives(7.0, 2);
  EXPECT_EQ(d(0, 0), 0.1);
  EXPECT_EQ(d(1, 0), -0.2);
  EXPECT_EQ(d.rightCols(2).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_THROW((void)r.derivatives(0.0, control::max_reference_order + 1), ctrlkit::invalid_argument);
}

TEST(TrackingGains, PaperGainsGiveThePapersClosedLoopPoles) {
  // s^2 + (1000/eps) s + 1000/eps^2 at eps = 0.1: poles -10.01 and -9990 (PAPER-NOTES).
  const Eigen::Vector2d alpha(1000, 1000);
  const auto roots = ctrlkit::analysis::poles_from_gains(alpha);
  const double eps = 0.1;
  const double disc = std::sqrt(1000.0 * 1000.0 - 4 * 1000.0);
  EXPECT_NEAR(std::min(roots(0).real(), roots(1).real()) / eps, (-1000 - disc) / 2 / eps, 1e-9);
  EXPECT_NEAR(std::max(roots(0).real(), roots(1).real()) / eps, (-1000 + disc) / 2 / eps, 1e-9);
}

TEST(TrackingGains, VirtualInputIsTheScaledErrorFeedback) {
  const auto gains = TrackingGains::uniform(1, Eigen::Vector2d(256, 16), 0.5);
  control::ReferenceDerivatives<1> ref(1, 3);
  ref << 0.3, -0.2, 0.7;
  const Eigen::Vector2d lie(1.1, 0.4);
  // v = yd'' - eps^-2 a1 (y - yd) - eps^-1 a2 (y' - yd')
  const double expected = 0.7 - 256 / 0.25 * (1.1 - 0.3) - 16 / 0.5 * (0.4 + 0.2);
  EXPECT_NEAR(gains.virtual_input<double>(0, lie, ref), expected, tol::tight * 1e3);
}

TEST(TrackingGains, FromPolesInvertsPolynomialRoots) {
  Eigen::VectorXcd poles(3);
  poles << std::complex<double>(-1, 2), std::complex<double>(-1, -2), std::complex<double>(-4, 0);
  const auto gains = TrackingGains::from_poles({poles}, 1.0);
  // (s^2 + 2 s + 5)(s + 4) = s^3 + 6 s^2 + 13 s + 20
  EXPECT_TRUE(ctrlkit::testing::near(gains.alpha(0), Eigen::Vector3d(20, 13, 6), 1e-12));
}

TEST(TrackingGains, RejectsNonHurwitzAndBadEps) {
  try {
    (void)TrackingGains::uniform(2, Eigen::Vector2d(-1, 3), 0.1);
    FAIL() << "no exception";
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("Hurwitz"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)TrackingGains::uniform(1, Eigen::Vector2d(1, 1), 0.0), ctrlkit::invalid_argument);
  EXPECT_THROW((void)TrackingGains::uniform(1, Eigen::Vector2d(1, 0), 1.0), ctrlkit::invalid_argument);
}

}  // namespace
