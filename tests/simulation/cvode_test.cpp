// SPDX-License-Identifier: BSD-3-Clause
// The CVODE integrator against linear ODEs with analytic solutions, AD vs difference-quotient
// Jacobians, failure reporting and exceptions thrown from the right-hand side.

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>
#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include <ctrlkit/simulation.hpp>
#include <simulation/tight_options.hpp>
#include <support/test_support.hpp>

namespace {

using ctrlkit::Matrix;
using ctrlkit::Vector;
using ctrlkit::simulation::integrate;
using ctrlkit::simulation::integrate_steps;
using ctrlkit::simulation::Method;
using ctrlkit::simulation::Options;
using ctrlkit::simulation::time_grid;

/// x' = A x, templated on the scalar so the Jacobian is taken by AD.
template <int N>
struct LinearRhs {
  Matrix<double, N, N> A;
  template <class S>
  Vector<S, N> operator()(double /*t*/, const Vector<S, N>& x) const {
    return A.template cast<S>() * x;
  }
};

using ctrlkit::testing::tight;

TEST(Integrate, ScalarDecayMatchesExponential) {
  const auto f = [](double, const auto& x) { return (-2.0 * x).eval(); };
  const std::vector<double> grid = time_grid(0.0, 5.0, 51);
  const auto r = integrate(f, Vector<double, 1>(1.0), grid, tight());
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.jacobian_by_ad);
  ASSERT_EQ(r.t.size(), grid.size());
  for (std::size_t k = 0; k < grid.size(); ++k) {
    EXPECT_EQ(r.t[k], grid[k]);
    // Global error of a rtol = 1e-10 run on a decaying mode stays below ~100 rtol (CVODE controls
    // the local error; accumulation over ~10 time constants costs at most two digits).
    EXPECT_NEAR(r.x[k](0), std::exp(-2.0 * grid[k]), 1e-8);
  }
  EXPECT_EQ(r.t_reached, 5.0);
  EXPECT_GT(r.stats.steps, 0);
  EXPECT_GE(r.stats.rhs_evals, r.stats.steps);
  EXPECT_GT(r.stats.jacobian_evals, 0);
  EXPECT_GT(r.stats.last_step, 0.0);
}

TEST(Integrate, DefaultTolerancesAreThePapers) {
  const Options o;
  EXPECT_EQ(o.rtol, 1e-3);
  EXPECT_EQ(o.atol, 1e-6);
  EXPECT_EQ(o.method, Method::bdf);
  // With these tolerances the decay is still right to a few rtol.
  const auto f = [](double, const auto& x) { return (-1.0 * x).eval(); };
  const auto r = integrate(f, Vector<double, 1>(1.0), time_grid(0.0, 1.0, 2));
  EXPECT_NEAR(r.value()(0), std::exp(-1.0), 1e-2 * std::exp(-1.0));
}

class OscillatorMethods : public ::testing::TestWithParam<Method> {};

TEST_P(OscillatorMethods, HarmonicOscillatorMatchesCosSin) {
  const double w = 3.0;
  LinearRhs<2> f{(Matrix<double, 2, 2>() << 0.0, 1.0, -w * w, 0.0).finished()};
  Options o = tight();
  o.method = GetParam();
  const auto r = integrate(f, Eigen::Vector2d(1.0, 0.0), time_grid(0.0, 10.0, 101), o);
  ASSERT_TRUE(r.ok()) << r.message;
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    const double t = r.t[k];
    // ~5 periods at rtol 1e-10: an undamped mode accumulates phase error; 1e-7 leaves a x100 margin
    // over the observed error and is 1000x below the rtol = 1e-3 error.
    EXPECT_TRUE(ctrlkit::testing::near(r.x[k], Eigen::Vector2d(std::cos(w * t), -w * std::sin(w * t)), 1e-7))
        << "t = " << t;
  }
}

INSTANTIATE_TEST_SUITE_P(BdfAndAdams, OscillatorMethods, ::testing::Values(Method::bdf, Method::adams));

TEST(Integrate, AdamsWithFunctionalIterationSolvesNonStiffProblem) {
  LinearRhs<2> f{(Matrix<double, 2, 2>() << 0.0, 1.0, -1.0, -0.1).finished()};
  Options o = tight();
  o.method = Method::adams;
  o.iteration = ctrlkit::simulation::Iteration::functional;
  const Eigen::Vector2d x0(1.0, 0.5);
  const auto r = integrate(f, x0, time_grid(0.0, 5.0, 11), o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.stats.jacobian_evals, 0);
  const Eigen::Vector2d exact = (f.A * 5.0).exp() * x0;
  EXPECT_TRUE(ctrlkit::testing::near(r.x.back(), exact, 1e-8));  // ~100 rtol, as above
}

// The paper's closed loop is stiff: poles at -10 and -9990 for eps = 0.1, i.e. e'' + 10000 e' + 99900 e = 0.
TEST(Integrate, StiffSystemBdfTakesFewStepsAndMeetsTolerance) {
  LinearRhs<2> f{(Matrix<double, 2, 2>() << 0.0, 1.0, -99900.0, -10000.0).finished()};
  const Eigen::Vector2d x0(1.0, 0.0);
  const std::vector<double> grid = time_grid(0.0, 10.0, 11);
  const auto bdf = integrate(f, x0, grid);  // the paper's tolerances rtol 1e-3, atol 1e-6
  ASSERT_TRUE(bdf.ok()) << bdf.message;
  for (std::size_t k = 1; k < grid.size(); ++k) {
    const Eigen::Vector2d exact = (f.A * grid[k]).exp() * x0;
    // CVODE bounds the local error per step by rtol |x| + atol; the global error on [0, t] adds up
    // those of the slow mode over t / 0.1 time constants. Observed: at most ~15 (rtol |x_i| + atol)
    // per component; 50 leaves a margin without hiding an order-of-magnitude regression.
    for (int i = 0; i < 2; ++i)
      EXPECT_LT(std::abs(bdf.x[k](i) - exact(i)), 50.0 * (1e-3 * std::abs(exact(i)) + 1e-6))
          << "t = " << grid[k] << ", i = " << i;
  }
  // An explicit method is stability bound at |h| < ~2/9990, i.e. ~50000 steps on [0, 10]; BDF is not.
  EXPECT_LT(bdf.stats.steps, 200);

  // Fixed-point iteration converges only for |h| < ~1/9990: the stiff mode forces many more steps.
  Options adams;
  adams.method = Method::adams;
  adams.iteration = ctrlkit::simulation::Iteration::functional;
  const auto ad = integrate(f, x0, grid, adams);
  ASSERT_TRUE(ad.ok()) << ad.message;
  EXPECT_GT(ad.stats.steps, 10 * bdf.stats.steps);
}

// A nonlinear right-hand side (Van der Pol, mu = 5) used for Jacobian checks.
struct VanDerPol {
  double mu = 5.0;
  template <class S>
  Vector<S, 2> operator()(double /*t*/, const Vector<S, 2>& x) const {
    return Vector<S, 2>(x(1), mu * (1.0 - x(0) * x(0)) * x(1) - x(0));
  }
};

TEST(RhsJacobian, AdMatchesCentralDifferencesAndAnalytic) {
  const VanDerPol f;
  const Eigen::Vector2d x(0.7, -1.3);
  const Eigen::Matrix2d J = ctrlkit::simulation::rhs_jacobian<2>(f, 0.0, x);
  Eigen::Matrix2d fd;
  const double h = ctrlkit::testing::tol::fd_step;
  for (int j = 0; j < 2; ++j) {
    Eigen::Vector2d e = Eigen::Vector2d::Zero();
    e(j) = h;
    fd.col(j) = (f(0.0, Eigen::Vector2d(x + e)) - f(0.0, Eigen::Vector2d(x - e))) / (2.0 * h);
  }
  EXPECT_TRUE(ctrlkit::testing::near(J, fd, ctrlkit::testing::tol::finite_diff));
  const Eigen::Matrix2d analytic =
      (Eigen::Matrix2d() << 0.0, 1.0, -2.0 * f.mu * x(0) * x(1) - 1.0, f.mu * (1.0 - x(0) * x(0))).finished();
  EXPECT_TRUE(ctrlkit::testing::near(J, analytic, ctrlkit::testing::tol::exact));
}

TEST(RhsJacobian, DynamicSizeColumnByColumnMatchesStatic) {
  const VanDerPol g;
  const auto f = [&g](double t, const auto& x) {
    using S = typename std::remove_cvref_t<decltype(x)>::Scalar;
    const Vector<S, 2> y = g(t, Vector<S, 2>(x(0), x(1)));
    return Vector<S, ctrlkit::dynamic>(y);
  };
  const Eigen::VectorXd x = Eigen::Vector2d(0.7, -1.3);
  const Eigen::MatrixXd J = ctrlkit::simulation::rhs_jacobian<ctrlkit::dynamic>(f, 0.0, x);
  EXPECT_TRUE(
      ctrlkit::testing::near(J, ctrlkit::simulation::rhs_jacobian<2>(g, 0.0, Eigen::Vector2d(x)), 0.0));
}

TEST(Integrate, AdAndDifferenceQuotientJacobiansGiveTheSameSolution) {
  const VanDerPol f;
  const std::vector<double> grid = time_grid(0.0, 10.0, 21);
  const Eigen::Vector2d x0(2.0, 0.0);
  const auto ad = integrate(f, x0, grid, tight());
  Options o = tight();
  o.jacobian = ctrlkit::simulation::Jacobian::finite_difference;
  const auto dq = integrate(f, x0, grid, o);
  ASSERT_TRUE(ad.ok() && dq.ok());
  EXPECT_TRUE(ad.jacobian_by_ad);
  EXPECT_FALSE(dq.jacobian_by_ad);
  EXPECT_EQ(ad.stats.rhs_evals_jacobian, 0);
  EXPECT_GT(dq.stats.rhs_evals_jacobian, 0);
  // Both meet rtol 1e-10 on an O(2) solution of a mildly stiff oscillator; they differ by the
  // Jacobian only, which changes the step sequence, not the tolerance: 1e-6 covers both errors.
  for (std::size_t k = 0; k < grid.size(); ++k) EXPECT_TRUE(ctrlkit::testing::near(ad.x[k], dq.x[k], 1e-6));
}

TEST(Integrate, DoubleOnlyCallableFallsBackToDifferenceQuotients) {
  const auto f = [](double, const Eigen::Vector2d& x) { return Eigen::Vector2d(x(1), -x(0)); };
  static_assert(!ctrlkit::simulation::ad_differentiable<decltype(f), 2>);
  const auto r = integrate(f, Eigen::Vector2d(1.0, 0.0), time_grid(0.0, 1.0, 3), tight());
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r.jacobian_by_ad);
  EXPECT_TRUE(ctrlkit::testing::near(r.x.back(), Eigen::Vector2d(std::cos(1.0), -std::sin(1.0)), 1e-8));
}

TEST(Integrate, DynamicSizeSystem) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3, 3);
  A << -1.0, 0.5, 0.0, 0.0, -2.0, 1.0, 0.0, 0.0, -3.0;
  const auto f = [&A](double, const auto& x) {
    using S = typename std::remove_cvref_t<decltype(x)>::Scalar;
    return Vector<S, ctrlkit::dynamic>(A.cast<S>() * x);
  };
  const Eigen::VectorXd x0 = Eigen::Vector3d(1.0, -1.0, 2.0);
  const auto r = integrate(f, x0, time_grid(0.0, 2.0, 5), tight());
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.jacobian_by_ad);
  EXPECT_TRUE(ctrlkit::testing::near(r.x.back(), Eigen::VectorXd((A * 2.0).exp() * x0), 1e-8));
}

TEST(Integrate, VectorAbsoluteTolerance) {
  LinearRhs<2> f{(Matrix<double, 2, 2>() << -1.0, 0.0, 0.0, -100.0).finished()};
  Options o;
  o.rtol = 1e-8;
  o.atol_vector = Eigen::Vector2d(1e-10, 1e-12);
  const Eigen::Vector2d x0(1.0, 1.0);
  const auto r = integrate(f, x0, time_grid(0.0, 1.0, 2), o);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(ctrlkit::testing::near(r.x.back(), Eigen::Vector2d(std::exp(-1.0), std::exp(-100.0)), 1e-6));
  EXPECT_NEAR(r.x.back()(1), std::exp(-100.0), 1e-10);  // far below atol = 1e-12 x (a few hundred) steps
}

TEST(IntegrateSteps, RecordsEveryInternalStepAndStopsAtFinalTime) {
  LinearRhs<2> f{(Matrix<double, 2, 2>() << 0.0, 1.0, -4.0, -0.4).finished()};
  const Eigen::Vector2d x0(1.0, 0.0);
  const auto r = integrate_steps(f, 0.0, x0, 3.0, tight());
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(static_cast<long>(r.t.size()), r.stats.steps + 1);
  EXPECT_EQ(r.t.back(), 3.0);
  for (std::size_t k = 1; k < r.t.size(); ++k) {
    EXPECT_GT(r.t[k], r.t[k - 1]);
    EXPECT_TRUE(ctrlkit::testing::near(r.x[k], Eigen::Vector2d((f.A * r.t[k]).exp() * x0), 1e-8));
  }
  // A grid run ends at the same final state within the tolerance (its step sequence may differ
  // slightly: each output time is a separate CVode call that may be reached by interpolation).
  const auto g = integrate(f, x0, time_grid(0.0, 3.0, 7), tight());
  EXPECT_EQ(g.t.size(), 7U);
  EXPECT_TRUE(ctrlkit::testing::near(g.x.back(), r.x.back(), 1e-8));
}

TEST(Integrate, FiniteTimeBlowUpReportsFlagAndTimeReached) {
  const auto f = [](double, const auto& x) { return (x.cwiseProduct(x)).eval(); };  // x = 1 / (1 - t)
  const auto r = integrate(f, Vector<double, 1>(1.0), time_grid(0.0, 2.0, 5));
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.status, ctrlkit::Status::integration_failure);
  EXPECT_LT(r.cvode_flag, 0);
  EXPECT_GT(r.t_reached, 0.9);
  EXPECT_LT(r.t_reached, 1.0);
  EXPECT_EQ(r.t.back(), r.t_reached);
  EXPECT_NE(r.message.find("CV_"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("at t = 0.9"), std::string::npos) << r.message;
  EXPECT_THROW(
      {
        try {
          (void)r.value();
        } catch (const ctrlkit::numerical_error& e) {
          EXPECT_NE(std::string(e.what()).find("CVODE failed with"), std::string::npos);
          throw;
        }
      },
      ctrlkit::numerical_error);
}

TEST(Integrate, TooFewStepsReportsTooMuchWork) {
  LinearRhs<2> f{(Matrix<double, 2, 2>() << 0.0, 1.0, -1.0, 0.0).finished()};
  Options o;
  o.max_steps = 5;
  const auto r = integrate(f, Eigen::Vector2d(1.0, 0.0), time_grid(0.0, 100.0, 2), o);
  EXPECT_EQ(r.cvode_flag, CV_TOO_MUCH_WORK);
  EXPECT_NE(r.message.find("CV_TOO_MUCH_WORK"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("max_steps"), std::string::npos) << r.message;
  EXPECT_GT(r.t_reached, 0.0);
}

TEST(Integrate, MaxStepsLimitsInternalStepsPerOutputInterval) {
  // integrate() takes CVODE's steps one at a time and enforces Options::max_steps itself. Reference:
  // CVODE's own mxstep limit in one CV_NORMAL call, which fails after exactly max_steps steps.
  LinearRhs<2> f{(Matrix<double, 2, 2>() << 0.0, 1.0, -1.0, 0.0).finished()};
  const Eigen::Vector2d x0(1.0, 0.0);
  Options o;
  o.max_steps = 5;
  const auto r = integrate(f, x0, time_grid(0.0, 100.0, 2), o);
  ctrlkit::simulation::CvodeIntegrator<2, LinearRhs<2>> cv(f, 0.0, x0, o);
  ASSERT_EQ(cv.advance(100.0, 100.0), CV_TOO_MUCH_WORK);
  EXPECT_EQ(r.cvode_flag, CV_TOO_MUCH_WORK);
  EXPECT_EQ(r.stats.steps, 5);
  EXPECT_EQ(r.stats.steps, cv.statistics().steps);
  EXPECT_EQ(r.t_reached, cv.time());  // same steps: identical times and states
  EXPECT_EQ(r.t.back(), cv.time());
  EXPECT_EQ(r.x.back(), cv.state());
  // The limit is per output interval, not in total: on a grid whose intervals each need at most a few
  // steps, the same limit is never hit, and the run is identical to one without a binding limit.
  const std::vector<double> fine = time_grid(0.0, 10.0, 1001);
  const auto limited = integrate(f, x0, fine, o);
  const auto unlimited = integrate(f, x0, fine, Options{});
  ASSERT_TRUE(limited.ok()) << limited.message;
  EXPECT_GT(limited.stats.steps, 5 * o.max_steps);
  EXPECT_EQ(limited.stats.steps, unlimited.stats.steps);
  EXPECT_EQ(limited.x, unlimited.x);
}

TEST(Integrate, DenseOutputMatchesOneCvodeCallPerOutput) {
  // integrate() interpolates the output times inside CVODE's own steps; the reference calls CVODE once
  // per output time (CV_NORMAL). Same steps, same interpolating polynomial: equal to rounding (1e-12
  // relative), for a grid finer and one coarser than the steps, with BDF and Adams.
  const LinearRhs<2> f{(Matrix<double, 2, 2>() << 0.0, 1.0, -4.0, -0.4).finished()};
  const Eigen::Vector2d x0(1.0, 0.0);
  for (const Method method : {Method::bdf, Method::adams}) {
    for (const int count : {7, 2001}) {
      Options o = tight();
      o.method = method;
      const std::vector<double> grid = time_grid(0.0, 3.0, count);
      const auto r = integrate(f, x0, grid, o);
      ASSERT_TRUE(r.ok()) << r.message;
      ASSERT_EQ(r.t, grid);
      ctrlkit::simulation::CvodeIntegrator<2, LinearRhs<2>> cv(f, grid[0], x0, o);
      for (std::size_t k = 1; k < grid.size(); ++k) {
        ASSERT_GE(cv.advance(grid[k], grid.back()), 0);
        EXPECT_TRUE(ctrlkit::testing::near_rel(r.x[k], cv.state(), 1e-12)) << "t = " << grid[k];
      }
      EXPECT_EQ(r.stats.steps, cv.statistics().steps);
    }
  }
}

TEST(Integrate, ExceptionFromRhsIsRethrown) {
  const auto f = [](double t, const auto& x) {
    if (t > 0.5) throw std::domain_error("model left its domain");
    return (-1.0 * x).eval();
  };
  try {
    (void)integrate(f, Vector<double, 1>(1.0), time_grid(0.0, 1.0, 3));
    FAIL() << "no exception";
  } catch (const std::domain_error& e) {
    EXPECT_STREQ(e.what(), "model left its domain");
  }
}

// Throws when evaluated with an AD scalar, i.e. only from the Jacobian callback.
struct ThrowsUnderAd {
  template <class S>
  Vector<S, 1> operator()(double, const Vector<S, 1>& x) const {
    if constexpr (!std::is_same_v<S, double>) throw std::logic_error("no derivative here");
    return -x;
  }
};

TEST(Integrate, ExceptionFromAdJacobianIsRethrown) {
  EXPECT_THROW((void)integrate(ThrowsUnderAd{}, Vector<double, 1>(1.0), time_grid(0.0, 1.0, 3)),
               std::logic_error);
}

TEST(CvodeIntegrator, ReinitRestartsAndAccumulatesStatistics) {
  const LinearRhs<2> f{(Matrix<double, 2, 2>() << 0.0, 1.0, -4.0, -0.4).finished()};
  const Eigen::Vector2d x0(1.0, 0.0);
  ctrlkit::simulation::CvodeIntegrator<2, LinearRhs<2>> cv(f, 0.0, x0, tight());
  EXPECT_TRUE(cv.jacobian_by_ad());
  ASSERT_GE(cv.advance(1.0, 1.0), 0);
  EXPECT_EQ(cv.time(), 1.0);
  const long steps_first = cv.statistics().steps;
  cv.reinit(1.0, cv.state());
  ASSERT_GE(cv.advance(2.0, 2.0), 0);
  EXPECT_EQ(cv.time(), 2.0);
  EXPECT_GT(cv.statistics().steps, steps_first);
  EXPECT_EQ(cv.statistics().restarts, 1);
  EXPECT_TRUE(ctrlkit::testing::near(cv.state(), Eigen::Vector2d((f.A * 2.0).exp() * x0), 1e-8));
}

TEST(CvodeIntegrator, InterpolateInsideLastStepMatchesAnalytic) {
  // Damped oscillator x' = A x, x(t) = e^(A t) x0; outputs interpolated inside each internal step.
  const LinearRhs<2> f{(Matrix<double, 2, 2>() << 0.0, 1.0, -4.0, -0.4).finished()};
  const Eigen::Vector2d x0(1.0, 0.0);
  ctrlkit::simulation::CvodeIntegrator<2, LinearRhs<2>> cv(f, 0.0, x0, tight());
  EXPECT_THROW((void)cv.interpolate(0.5), ctrlkit::invalid_argument);  // no step taken yet
  double t_prev = 0.0;
  int outputs = 0;
  while (cv.time() < 2.0) {
    ASSERT_GE(cv.advance(2.0, 2.0, true), 0);
    for (const double s : {0.25, 0.5, 0.75}) {
      const double t = t_prev + s * (cv.time() - t_prev);
      // Global error of a rtol 1e-10 / atol 1e-12 run, as in the other tests of this file.
      EXPECT_TRUE(ctrlkit::testing::near(cv.interpolate(t), Eigen::Vector2d((f.A * t).exp() * x0), 1e-8))
          << "t = " << t;
      ++outputs;
    }
    EXPECT_EQ(cv.interpolate(cv.time()), cv.state());
    t_prev = cv.time();
  }
  EXPECT_EQ(cv.time(), 2.0);
  EXPECT_GT(outputs, 30);
  EXPECT_THROW((void)cv.interpolate(2.5), ctrlkit::invalid_argument);  // beyond the last step
}

TEST(Integrate, RejectsBadArguments) {
  const auto f = [](double, const auto& x) { return (-1.0 * x).eval(); };
  const Vector<double, 1> x0(1.0);
  const auto expect_msg = [](auto&& call, const std::string& part) {
    try {
      call();
      ADD_FAILURE() << "no exception, expected " << part;
    } catch (const ctrlkit::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  Options bad;
  bad.rtol = 0.0;
  expect_msg([&] { (void)integrate(f, x0, time_grid(0.0, 1.0, 2), bad); }, "rtol must be positive");
  Options fn;
  fn.iteration = ctrlkit::simulation::Iteration::functional;
  expect_msg([&] { (void)integrate(f, x0, time_grid(0.0, 1.0, 2), fn); }, "functional iteration needs");
  Options av;
  av.atol_vector = Eigen::Vector2d(1e-6, 1e-6);
  expect_msg([&] { (void)integrate(f, x0, time_grid(0.0, 1.0, 2), av); },
             "atol_vector: expected 1 entries, got 2");
  const std::vector<double> down{0.0, 1.0, 0.5};
  expect_msg([&] { (void)integrate(f, x0, down, Options{}); }, "grid must increase strictly");
  expect_msg([&] { (void)integrate(f, Vector<double, 1>(NAN), time_grid(0.0, 1.0, 2)); },
             "x0: expected finite entries, got nan at (0, 0)");
  expect_msg([&] { (void)integrate_steps(f, 1.0, x0, 1.0); },
             "ctrlkit::simulation::integrate_steps: need a finite tf > t0");
}

// Gap 14 of docs/errors.md: x' = x² from x(0) = 1 escapes at t = 1 (x = 1 / (1 - t)). Near t = 1 CVODE
// takes steps with t + h == t, then stops once x² overflows (every right-hand side it asks for is
// infinite, a recoverable error to it). integrate_steps used to append a sample for each of those steps
// and the stopping state once more (thousands of samples at t = 1); now every time is later than the one
// before, every sample finite, the last one is the state at t_reached (not past the escape), and up to
// t = 0.9 the samples follow 1 / (1 - t) (tight tolerances: relative 1e-7).
TEST(IntegrateSteps, FailedRunEndsWithoutARepeatedSample) {
  const auto f = [](double, const Vector<double, 1>& x) -> Vector<double, 1> { return x.cwiseProduct(x); };
  const auto r = integrate_steps(f, 0.0, Vector<double, 1>(1.0), 2.0, tight());
  EXPECT_EQ(r.status, ctrlkit::Status::integration_failure);
  ASSERT_GE(r.t.size(), 2u);
  for (std::size_t k = 1; k < r.t.size(); ++k) EXPECT_GT(r.t[k], r.t[k - 1]) << "sample " << k;
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    ASSERT_TRUE(r.x[k].allFinite());
    if (r.t[k] <= 0.9) {
      EXPECT_NEAR(r.x[k](0), 1.0 / (1.0 - r.t[k]), 1e-7 / (1.0 - r.t[k]));
    }
  }
  EXPECT_EQ(r.t_reached, r.t.back());
  EXPECT_LE(r.t.back(), 1.0);
}

// Gap 17: a span that overflows (tf - t0 = 2e308) used to give the times NaN (t0 + inf * 0) and inf;
// non-finite ends likewise. Refused now; an ordinary grid is exact at both ends.
TEST(TimeGrid, NonFiniteSpanIsRefused) {
  CTRLKIT_EXPECT_INVALID(
      (void)time_grid(-1e308, 1e308, 3),
      "ctrlkit::simulation::time_grid: need count >= 2 and finite t0 < tf with a finite span");
  CTRLKIT_EXPECT_INVALID((void)time_grid(0.0, std::numeric_limits<double>::infinity(), 3),
                         "ctrlkit::simulation::time_grid: need count >= 2 and finite t0 < tf");
  const std::vector<double> g = time_grid(-1.0, 3.0, 5);
  EXPECT_EQ(g, (std::vector<double>{-1.0, 0.0, 1.0, 2.0, 3.0}));
}

}  // namespace
