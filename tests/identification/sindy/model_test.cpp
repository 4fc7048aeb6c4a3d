// SPDX-License-Identifier: BSD-3-Clause
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/autodiff/dual.hpp>
#include <ctrlkit/identification/sindy.hpp>
#include <ctrlkit/models/concepts.hpp>
#include <ctrlkit/models/lorenz.hpp>

#include "identification/sindy/rk4.hpp"
#include "identification/sindy/sindy_test_data.hpp"
#include "support/test_support.hpp"

namespace {

namespace sindy = ctrlkit::identification::sindy;
namespace data = ctrlkit::testing::sindy;
namespace tol = ctrlkit::testing::tol;
using ctrlkit::models::ForcedLorenz;
using ctrlkit::models::Lorenz;

static_assert(ctrlkit::ControlAffineSystem<Lorenz>);
static_assert(ctrlkit::ControlAffineSystem<ForcedLorenz>);

Eigen::MatrixXd lorenz_states() {
  return data::read_csv(data::data_path("lorenz_N10000.csv")).middleCols(1, 3);
}

TEST(SindyModel, EquationsPrintLikePysindyWithSigns) {
  const sindy::FeatureLibrary lib = sindy::polynomial_library(3, {.degree = 2}, {"x", "y", "z"});
  const sindy::SindyModel model(lib, Lorenz{}.polynomial_coefficients(), 3);
  EXPECT_EQ(model.equations(),
            (std::vector<std::string>{"x' = -10.000 x + 10.000 y", "y' = 28.000 x - 1.000 y - 1.000 x z",
                                      "z' = -2.667 z + 1.000 x y"}));
}

TEST(SindyModel, RhsAndJacobianMatchLorenz) {
  const Lorenz lorenz;
  const sindy::SindyModel model(sindy::polynomial_library(3), lorenz.polynomial_coefficients(), 3);
  using D = ctrlkit::ad::Dual<double, 3>;
  const Eigen::Vector3d x(1.5, -2.0, 20.0);
  const Eigen::VectorXd f = model.rhs<double>(Eigen::VectorXd(x));
  // Sums of the same few products: ulps of |f| ~ 1e2.
  EXPECT_TRUE(ctrlkit::testing::near_rel(f, lorenz.drift<double>(x), tol::exact));
  ctrlkit::Vector<D, Eigen::Dynamic> xd(3);
  for (int i = 0; i < 3; ++i) xd(i) = D::variable(x(i), i);
  const ctrlkit::Vector<D, Eigen::Dynamic> fd = model.rhs<D>(xd);
  Eigen::Matrix3d jac, expected;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) jac(i, j) = fd(i).derivative(j);
  expected << -10, 10, 0, 28 - x(2), -1, -x(0), x(1), x(0), -8.0 / 3.0;  // analytic Lorenz Jacobian
  EXPECT_TRUE(ctrlkit::testing::near(jac, expected, tol::exact * 100));
}

TEST(SindyModel, FixedSizeRhsMatchesXiTransposeTheta) {
  // Lorenz plus a sine term, on a library with unused (zero-coefficient) features: the fixed-size,
  // feature-by-feature rhs against Xi^T Theta(x) from the whole Theta vector (other summation order:
  // a few ulps), and against the dynamic-size rhs.
  const sindy::FeatureLibrary lib =
      sindy::polynomial_library(3, {.degree = 2}) + sindy::fourier_library(3, 1);
  Eigen::MatrixXd xi = Eigen::MatrixXd::Zero(lib.size(), 3);
  xi.topRows(10) = Lorenz{}.polynomial_coefficients();
  xi(10, 2) = 0.5;  // 0.5 sin(x0) in z'
  const sindy::SindyModel model(lib, xi, 3);
  const Eigen::Vector3d x(1.5, -2.0, 20.0);
  const Eigen::Vector3d f = model.rhs<double>(x);
  const Eigen::VectorXd reference = xi.transpose() * lib.evaluate_point<double>(Eigen::VectorXd(x));
  EXPECT_TRUE(ctrlkit::testing::near_rel(f, reference, tol::exact));
  EXPECT_TRUE(ctrlkit::testing::near_rel(f, model.rhs<double>(Eigen::VectorXd(x)), tol::exact));
  // The Jacobian through Dual<double, 3> against the analytic one.
  using D = ctrlkit::ad::Dual<double, 3>;
  ctrlkit::Vector<D, 3> xd;
  for (int i = 0; i < 3; ++i) xd(i) = D::variable(x(i), i);
  const ctrlkit::Vector<D, 3> fd = model.rhs<D>(xd);
  Eigen::Matrix3d jac, expected;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) jac(i, j) = fd(i).derivative(j);
  expected << -10, 10, 0, 28 - x(2), -1, -x(0), x(1) + 0.5 * std::cos(x(0)), x(0), -8.0 / 3.0;
  EXPECT_TRUE(ctrlkit::testing::near(jac, expected, tol::exact * 100));
}

TEST(SindyModel, SindycRhsTakesDoubleInputAsAdConstant) {
  // x' = -x + x u + u^2 on the degree-2 library over (x, u): at x = 0.5, u = 2 the value is 4.5 and
  // d/dx = -1 + u = 1 (analytic); u given in double is a constant for AD.
  Eigen::MatrixXd xi(6, 1);  // features 1, x, u, x^2, x u, u^2
  xi << 0.0, -1.0, 0.0, 0.0, 1.0, 1.0;
  const sindy::SindyModel model(sindy::polynomial_library(2, {.degree = 2}), xi, 1);
  using D = ctrlkit::ad::Dual<double, 1>;
  const ctrlkit::Vector<D, 1> x(D::variable(0.5, 0));
  const ctrlkit::Vector<D, 1> f = model.rhs<D>(x, Eigen::VectorXd::Constant(1, 2.0));
  EXPECT_NEAR(f(0).value(), 4.5, tol::exact);
  EXPECT_NEAR(f(0).derivative(0), 1.0, tol::exact);
}

TEST(SindyModel, PredictAndScoreOnTrueCoefficients) {
  const Eigen::MatrixXd x = lorenz_states();
  const sindy::SindyModel model(sindy::polynomial_library(3), Lorenz{}.polynomial_coefficients(), 3);
  Eigen::MatrixXd f(x.rows(), 3);
  for (Eigen::Index i = 0; i < x.rows(); ++i)
    f.row(i) = Lorenz{}.drift<double>(x.row(i).transpose()).transpose();
  // Same function, block vs pointwise evaluation: ulps of |f| < 300.
  EXPECT_TRUE(ctrlkit::testing::near(model.predict(x), f, 1e-11));
  EXPECT_NEAR(model.score(x, f), 1.0, tol::tight);
  // Against finite differences R^2 < 1 but close: the O(dt^2) error is ~1e-3 relative.
  const double r2 = model.score(x, sindy::finite_difference(x, 0.002));
  EXPECT_GT(r2, 0.9999);
  EXPECT_LT(r2, 1.0);
}

TEST(Sindy, MultipleTrajectoriesAccumulateWithoutCrossingBoundaries) {
  const Eigen::MatrixXd x = lorenz_states();
  const Eigen::MatrixXd a = x.topRows(5000), b = x.bottomRows(5000);
  const sindy::FeatureLibrary lib = sindy::polynomial_library(3);
  const sindy::SindyFit two = sindy::fit_trajectories(
      lib, {a, b}, {sindy::finite_difference(a, 0.002), sindy::finite_difference(b, 0.002)});
  const Eigen::MatrixXd truth = Lorenz{}.polynomial_coefficients();
  EXPECT_TRUE(((two.model.coefficients().array() != 0.0) == (truth.array() != 0.0)).all());
  // Finite differences at dt = 0.002 bias the coefficients by ~1.5e-3 relative (issue 6).
  EXPECT_TRUE(ctrlkit::testing::near_rel(two.model.coefficients(), truth, 3e-3));
}

TEST(Sindy, ControlInputsAreIdentified) {
  // Forced Lorenz, u(t) = 5 sin(3 t) + 2 cos(7 t) along x: x' = sigma (y - x) + u.
  const ForcedLorenz sys;
  auto f = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& u) -> Eigen::VectorXd {
    return sys.drift<double>(Eigen::Vector3d(x)) + sys.input_matrix<double>(Eigen::Vector3d(x)) * u;
  };
  auto u = [](double t) {
    return Eigen::VectorXd::Constant(1, 5.0 * std::sin(3.0 * t) + 2.0 * std::cos(7.0 * t));
  };
  const double dt = 0.001;
  const Eigen::MatrixXd z = data::rk4_samples(f, u, Eigen::Vector3d(-8, 8, 27), dt, 10000);
  const sindy::FeatureLibrary lib = sindy::polynomial_library(4, {.degree = 2}, {"x", "y", "z", "u"});
  const sindy::SindyFit fit = sindy::fit(lib, z, 3, dt, sindy::Stlsq{.threshold = 0.1, .alpha = 0.05});
  const std::vector<std::string> eq = fit.model.equations(2);
  EXPECT_EQ(eq[0], "x' = -10.00 x + 10.00 y + 1.00 u");
  EXPECT_EQ(eq[1], "y' = 28.00 x - 1.00 y - 1.00 x z");
  EXPECT_EQ(eq[2], "z' = -2.67 z + 1.00 x y");
  EXPECT_EQ(fit.model.input_dim(), 1);
  const Eigen::VectorXd rhs =
      fit.model.rhs<double>(Eigen::VectorXd(Eigen::Vector3d(1, 2, 3)), Eigen::VectorXd::Ones(1));
  // True rhs (-10 + 20 + 1, 28 - 2 - 3, 2 - 8) up to the ~1e-5 relative difference error at dt = 1e-3.
  EXPECT_TRUE(ctrlkit::testing::near(rhs, Eigen::Vector3d(11.0, 23.0, -6.0), 1e-3));
}

TEST(Sindy, DiscreteTimeRecoversALinearMap) {
  // x_{k+1} = A x_k exactly; the identified map must equal A to rounding.
  Eigen::Matrix2d a;
  a << 0.9, 0.2, -0.3, 0.95;
  Eigen::MatrixXd x(200, 2);
  x.row(0) << 1.0, -0.5;
  for (Eigen::Index k = 1; k < x.rows(); ++k) x.row(k) = (a * x.row(k - 1).transpose()).transpose();
  const sindy::SindyFit fit = sindy::fit_discrete(sindy::polynomial_library(2, {.degree = 2}), x, 2,
                                                  sindy::Stlsq{.threshold = 0.05, .alpha = 0.0});
  EXPECT_TRUE(fit.model.discrete_time());
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(6, 2);
  expected.block(1, 0, 2, 2) = a.transpose();
  // Exact data, least squares on the true support: the residual is rounding, times cond ~ 1e2.
  EXPECT_TRUE(ctrlkit::testing::near(fit.model.coefficients(), expected, 1e-10));
  EXPECT_EQ(fit.model.equations()[0], "x0[k+1] = 0.900 x0 + 0.200 x1");
}

}  // namespace
