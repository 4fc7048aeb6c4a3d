// SPDX-License-Identifier: BSD-3-Clause
// StateSpaceModel's sampling time: the frequency response of a first-order model in continuous and in
// discrete time against its closed form, simulation refusing a continuous model, and the realization
// tools keeping (ERA: setting) the sampling time.
#include <cmath>
#include <complex>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/lti/era.hpp>
#include <ctrlkit/lti/minimal_realization.hpp>
#include <ctrlkit/lti/state_space.hpp>

namespace {

namespace lti = ctrlkit::lti;

lti::StateSpaceModel first_order(double a, double sample_time) {
  lti::StateSpaceModel m;
  m.A = Eigen::MatrixXd::Constant(1, 1, a);
  m.B = Eigen::MatrixXd::Constant(1, 1, 2.0);
  m.C = Eigen::MatrixXd::Constant(1, 1, 3.0);
  m.D = Eigen::MatrixXd::Constant(1, 1, 0.5);
  m.sample_time = sample_time;
  return m;
}

TEST(StateSpaceModel, FrequencyResponseFollowsTheSampleTime) {
  const Eigen::Vector3d w(0.1, 1.0, 10.0);
  const auto gc = lti::frequency_response(first_order(-2.0, 0.0), w);  // 6 / (jω + 2) + 0.5
  const auto gd = lti::frequency_response(first_order(0.8, 0.05), w);  // 6 / (e^{jω Ts} - 0.8) + 0.5
  ASSERT_EQ(gc.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const std::complex<double> s(0.0, w(i)), z = std::exp(s * 0.05);
    EXPECT_LT(std::abs(gc[static_cast<std::size_t>(i)](0, 0) - (6.0 / (s + 2.0) + 0.5)), 1e-14);
    EXPECT_LT(std::abs(gd[static_cast<std::size_t>(i)](0, 0) - (6.0 / (z - 0.8) + 0.5)), 1e-13);
  }
  EXPECT_TRUE(first_order(0.8, 0.05).is_discrete());
  EXPECT_FALSE(first_order(-2.0, 0.0).is_discrete());
  EXPECT_EQ(lti::StateSpaceModel{}.sample_time, 1.0);  // the default: discrete, one unit per sample
}

TEST(StateSpaceModel, SimulationNeedsADiscreteModelAndAValidSampleTime) {
  const Eigen::MatrixXd u = Eigen::MatrixXd::Ones(5, 1);
  try {
    (void)lti::simulate(first_order(-2.0, 0.0), u);
    ADD_FAILURE() << "simulate accepted a continuous model";
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ctrlkit::lti::simulate: model: expected a discrete-time model"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW((void)lti::predict(first_order(-2.0, 0.0), u, u), ctrlkit::invalid_argument);
  EXPECT_THROW((void)lti::markov_parameters(first_order(0.5, -1.0), 3), ctrlkit::invalid_argument);
  EXPECT_THROW((void)lti::markov_parameters(first_order(0.5, std::nan("")), 3), ctrlkit::invalid_argument);
}

TEST(StateSpaceModel, RealizationToolsCarryTheSampleTime) {
  EXPECT_EQ(lti::minimal_realization(first_order(-2.0, 0.0)).sample_time, 0.0);
  EXPECT_EQ(lti::minimal_realization(first_order(0.8, 0.05)).sample_time, 0.05);
  lti::EraOptions o;
  o.sample_time = 0.05;
  const lti::EraResult r = lti::era(lti::markov_parameters(first_order(0.8, 0.05), 21), 1, o);
  EXPECT_EQ(r.model.sample_time, 0.05);
  EXPECT_EQ(r.order, 1);
  EXPECT_NEAR(r.model.A(0, 0), 0.8, 1e-12);
}

}  // namespace
