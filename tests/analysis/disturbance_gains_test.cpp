// SPDX-License-Identifier: BSD-3-Clause
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/analysis/disturbance_gains.hpp>
#include <ctrlkit/core/math.hpp>
#include <ctrlkit/models/additive_disturbance.hpp>
#include <ctrlkit/models/atan_system.hpp>
#include <ctrlkit/models/biped5.hpp>
#include <ctrlkit/models/first_order.hpp>

#include "support/test_support.hpp"

namespace {

using namespace ctrlkit;
using Nominal = models::FirstOrder<models::Biped5, models::StateLayout::interleaved>;
using Biped = models::AdditiveDisturbance<Nominal, 1>;

Biped paper_biped() {
  Matrix<double, 10, 1> Q = Matrix<double, 10, 1>::Zero();
  Q(1) = 0.1;  // q_noise_1 (50): 0.1 sin t on th1''
  return Biped(Nominal{}, Q);
}

// A state-dependent direction with a closed form: x' = (x2, -sin x1) + (0, 1) u + q(x) w,
// q(x) = (x2, 1 + x1^2), y = x1 (relative degree 2). Then L_q h = q_1 = x2 and
// L_q L_f h = (d x2/dx) q = q_2 = 1 + x1^2.
struct StateDependentDisturbance {
  static constexpr int state_dim = 2, input_dim = 1, output_dim = 1, disturbance_dim = 1;
  template <Scalar S>
  [[nodiscard]] Vector<S, 2> drift(const Vector<S, 2>& x) const {
    using ctrlkit::math::sin;
    return Vector<S, 2>(x(1), -sin(x(0)));
  }
  template <Scalar S>
  [[nodiscard]] Matrix<S, 2, 1> input_matrix(const Vector<S, 2>& /*x*/) const {
    return Matrix<S, 2, 1>(S(0), S(1));
  }
  template <Scalar S>
  [[nodiscard]] Matrix<S, 2, 1> disturbance_matrix(const Vector<S, 2>& x) const {
    return Matrix<S, 2, 1>(x(1), S(1) + x(0) * x(0));
  }
  template <Scalar S>
  [[nodiscard]] Vector<S, 1> output(const Vector<S, 2>& x) const {
    Vector<S, 1> y;
    y(0) = x(0);
    return y;
  }
};
static_assert(DisturbedModel<StateDependentDisturbance>);

}  // namespace

// The paper's hand computation (docs/analysis.md): Φ^1 = [0; 0.1], Φ^{2..5} = 0, at any state, so
// the gains are constant over a box. AD returns q's entries exactly (products by 0 and 1 only).
TEST(DisturbanceGains, BipedPaperDesignMatchesHandComputation) {
  const Biped model = paper_biped();
  const Eigen::Matrix<int, 5, 1> r = Eigen::Matrix<int, 5, 1>::Constant(2);
  const Vector<double, 10> lo = Vector<double, 10>::Constant(-0.6), hi = Vector<double, 10>::Constant(0.6);
  const analysis::DisturbanceGains g = analysis::disturbance_gains_over_box<2>(model, r, lo, hi, 20, 7);
  ASSERT_EQ(g.Phi.size(), 5u);
  EXPECT_EQ(g.samples, 1 + 1024 + 20);  // centre, 2^10 corners, 20 random points
  EXPECT_FALSE(g.state_dependent);
  EXPECT_EQ(g.max_spread, 0.0);
  Eigen::Matrix<double, 2, 1> phi1(0.0, 0.1);
  EXPECT_TRUE(ctrlkit::testing::near(g.Phi[0], phi1, ctrlkit::testing::tol::exact));
  for (std::size_t i = 1; i < 5; ++i)
    EXPECT_TRUE(ctrlkit::testing::near(g.Phi[i], Eigen::Matrix<double, 2, 1>::Zero(), 0.0));

  // Feeding the certificate reproduces the hand-built design's numbers (paper-reproduction.md: P =
  // -281.08 at eps = 0.1, k = 200 sqrt(eps)).
  const analysis::CertificateDesign d =
      analysis::make_certificate_design(std::vector<Eigen::VectorXd>(5, Eigen::Vector2d(1000, 1000)), g, 1.0);
  const analysis::ConvergenceCertificate c = analysis::certify_convergence(d, 0.1, 200 * std::sqrt(0.1));
  EXPECT_NEAR(c.phi_norm[0], 0.001, 1e-15);
  EXPECT_NEAR(c.P, -281.08, 0.01);  // the table rounds to 0.01
  EXPECT_FALSE(c.condition_holds);
}

// Max over a box against the closed form: |x2| <= max(|lo2|, |hi2|) and 1 + x1^2 <= 1 + max(lo1^2,
// hi1^2), both attained at corners, which box_samples includes; the spread is the range of each entry.
TEST(DisturbanceGains, StateDependentDirectionMaxOverBoxMatchesClosedForm) {
  const StateDependentDisturbance model;
  const Eigen::Matrix<int, 1, 1> r(2);
  const Vector<double, 2> lo(-0.5, -2.0), hi(1.0, 0.5);
  const analysis::DisturbanceGains g = analysis::disturbance_gains_over_box<2>(model, r, lo, hi, 50, 3);
  ASSERT_EQ(g.Phi.size(), 1u);
  EXPECT_TRUE(g.state_dependent);
  EXPECT_NEAR(g.Phi[0](0, 0), 2.0, ctrlkit::testing::tol::exact);  // max |x2|
  EXPECT_NEAR(g.Phi[0](1, 0), 2.0, ctrlkit::testing::tol::exact);  // max 1 + x1^2 at x1 = 1
  // the largest spread is that of x2 between the corners, 0.5 - (-2); 1 + x1^2 spreads by at most 1
  EXPECT_NEAR(g.max_spread, 2.5, ctrlkit::testing::tol::exact);
}

// A given sample set: the maximum over exactly those states.
TEST(DisturbanceGains, SampleSetMaximumIsEntrywise) {
  const StateDependentDisturbance model;
  const Eigen::Matrix<int, 1, 1> r(2);
  const std::vector<Vector<double, 2>> xs = {Vector<double, 2>(0.3, -0.7), Vector<double, 2>(-0.9, 0.2)};
  const analysis::DisturbanceGains g = analysis::disturbance_gains<2>(model, r, xs);
  EXPECT_EQ(g.samples, 2);
  EXPECT_NEAR(g.Phi[0](0, 0), 0.7, ctrlkit::testing::tol::exact);
  EXPECT_NEAR(g.Phi[0](1, 0), 1.81, ctrlkit::testing::tol::exact);
  // one sample: |Phi(x)| itself, and a relative degree of 1 keeps only the first row
  const analysis::DisturbanceGains one = analysis::disturbance_gains<2>(
      model, Eigen::Matrix<int, 1, 1>(1), std::vector<Vector<double, 2>>{Vector<double, 2>(0.3, -0.7)});
  EXPECT_FALSE(one.state_dependent);
  ASSERT_EQ(one.Phi[0].rows(), 1);
  EXPECT_NEAR(one.Phi[0](0, 0), 0.7, ctrlkit::testing::tol::exact);
}

// System (177): the disturbance enters at the output's own level, Φ = [1; 0].
TEST(DisturbanceGains, AtanSystemDisturbanceAtOutputLevel) {
  const models::AtanSystem model;
  const analysis::DisturbanceGains g = analysis::disturbance_gains_over_box<2>(
      model, Eigen::Matrix<int, 1, 1>(2), Vector<double, 2>(-1, -1), Vector<double, 2>(1, 1), 10, 1);
  EXPECT_FALSE(g.state_dependent);
  EXPECT_TRUE(ctrlkit::testing::near(g.Phi[0], Eigen::Vector2d(1, 0), ctrlkit::testing::tol::exact));
}

TEST(DisturbanceGains, BadArgumentsThrow) {
  const StateDependentDisturbance model;
  const std::vector<Vector<double, 2>> none;
  EXPECT_THROW(
      {
        try {
          (void)analysis::disturbance_gains<2>(model, Eigen::Matrix<int, 1, 1>(2), none);
        } catch (const ctrlkit::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("samples: expected at least one state"), std::string::npos);
          throw;
        }
      },
      ctrlkit::invalid_argument);
  const std::vector<Vector<double, 2>> xs = {Vector<double, 2>(0, 0)};
  EXPECT_THROW((void)analysis::disturbance_gains<2>(model, Eigen::Matrix<int, 1, 1>(3), xs),
               ctrlkit::invalid_argument);
  EXPECT_THROW((void)analysis::box_samples<2>(Vector<double, 2>(1, 0), Vector<double, 2>(0, 1)),
               ctrlkit::invalid_argument);
  EXPECT_THROW(
      (void)analysis::make_certificate_design({}, analysis::DisturbanceGains{{Eigen::MatrixXd()}}, 1),
      ctrlkit::invalid_argument);
}
