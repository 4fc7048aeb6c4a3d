// SPDX-License-Identifier: BSD-3-Clause
#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <ctrlkit/autodiff.hpp>
#include <ctrlkit/models.hpp>

#include "support/test_support.hpp"

namespace {

namespace ad = ctrlkit::ad;
namespace tol = ctrlkit::testing::tol;
using ctrlkit::Matrix;
using ctrlkit::Vector;

// Polynomial fields on R^3: f = (x2^2, x1 x3, x1), g = (1, x3, x2^2).
// J_g f = (0, x1, 2 x1 x2 x3), J_f g = (2 x2 x3, x3 + x1 x2^2, 1), so
// [f, g] = (-2 x2 x3, x1 - x3 - x1 x2^2, 2 x1 x2 x3 - 1).
const auto poly_f = [](const auto& x) {
  using V = std::remove_cvref_t<decltype(x)>;
  return V(x(1) * x(1), x(0) * x(2), x(0));
};
const auto poly_g = [](const auto& x) {
  using V = std::remove_cvref_t<decltype(x)>;
  using S = typename V::Scalar;
  return V(S(1), x(2), x(1) * x(1));
};

TEST(LieBracket, PolynomialFieldsMatchTheClosedForm) {
  auto gen = ctrlkit::testing::rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Vector3d x = ctrlkit::testing::uniform_vector<3>(gen, -2.0, 2.0);
    const Eigen::Vector3d br = ad::lie_bracket(poly_f, poly_g)(x);
    const Eigen::Vector3d expected(-2 * x(1) * x(2), x(0) - x(2) - x(0) * x(1) * x(1),
                                   2 * x(0) * x(1) * x(2) - 1);
    // Polynomials of O(10) values, exact products: tol::exact on max(1, |entry|).
    EXPECT_TRUE(ctrlkit::testing::near_rel(br, expected, tol::exact));
    // Antisymmetry [g, f] = -[f, g] (an identity, exact in floating point here).
    const Eigen::Vector3d rev = ad::lie_bracket(poly_g, poly_f)(x);
    EXPECT_TRUE(ctrlkit::testing::near(rev, -expected, tol::exact * 10));
  }
}

TEST(LieBracket, IteratedBracketsOfLinearFieldsAreCommutators) {
  // f = A x, g = B x: [f, g] = (B A - A B) x, ad_f^2 g = (C A - A C) x with C = B A - A B.
  Eigen::Matrix3d A, B;
  A << 0.5, -1, 0.2, 0.3, 0.1, -0.7, 1.1, 0.4, -0.2;
  B << -0.3, 0.6, 0, 0.9, -0.5, 0.2, 0.1, 0.8, 0.4;
  const auto f = [&A](const auto& x) {
    using V = std::remove_cvref_t<decltype(x)>;
    using S = typename V::Scalar;
    return V(A.cast<S>() * x);
  };
  const auto g = [&B](const auto& x) {
    using V = std::remove_cvref_t<decltype(x)>;
    using S = typename V::Scalar;
    return V(B.cast<S>() * x);
  };
  const Eigen::Vector3d x(0.7, -1.2, 0.4);
  const Eigen::Matrix3d C1 = B * A - A * B, C2 = C1 * A - A * C1, C3 = C2 * A - A * C2;
  EXPECT_TRUE(ctrlkit::testing::near(Eigen::Vector3d(ad::ad_power<1>(f, g)(x)), C1 * x, tol::exact));
  EXPECT_TRUE(ctrlkit::testing::near(Eigen::Vector3d(ad::ad_power<2>(f, g)(x)), C2 * x, tol::exact));
  EXPECT_TRUE(ctrlkit::testing::near(Eigen::Vector3d(ad::ad_power<3>(f, g)(x)), C3 * x, tol::exact));
  EXPECT_TRUE(ctrlkit::testing::near(Eigen::Vector3d(ad::ad_power<0>(f, g)(x)), B * x, 0.0));
}

TEST(LieBracket, FlexibleJointIteratedBracketsMatchHandDerivedForms) {
  // g = (0,0,0,1/J); ad_f g = (0,0,-1/J,0); ad_f^2 g = (0, b/J, 0, -c/J); ad_f^3 g = (-b/J, 0, c/J, 0),
  // with b = k/I, c = k/J (the spring terms; gravity drops out because g is constant along x1).
  const ctrlkit::models::FlexibleJoint robot;
  const auto& p = robot.params();
  const double J = p.rotor_inertia, b = p.stiffness / p.link_inertia, c = p.stiffness / J;
  const Eigen::Vector4d x(0.4, -0.3, 0.9, 1.5);
  const auto adk = ad::iterated_brackets<3>(robot, x);
  EXPECT_TRUE(ctrlkit::testing::near_rel(adk[0], Eigen::Vector4d(0, 0, 0, 1 / J), tol::exact));
  EXPECT_TRUE(ctrlkit::testing::near_rel(adk[1], Eigen::Vector4d(0, 0, -1 / J, 0), tol::exact));
  EXPECT_TRUE(ctrlkit::testing::near_rel(adk[2], Eigen::Vector4d(0, b / J, 0, -c / J), tol::exact));
  EXPECT_TRUE(ctrlkit::testing::near_rel(adk[3], Eigen::Vector4d(-b / J, 0, c / J, 0), tol::exact));
}

// span{(1, 0, x2), (0, 1, x1)} is integrable (the level sets of x3 - x1 x2): involutive.
const auto integrable = [](const auto& x) {
  using S = typename std::remove_cvref_t<decltype(x)>::Scalar;
  Matrix<S, 3, 2> V;
  V << S(1), S(0), S(0), S(1), x(1), x(0);
  return V;
};
// span{(1, 0, x2), (0, 1, 0)}, the contact distribution: [v1, v2] = (0, 0, -1) is not in it.
const auto contact = [](const auto& x) {
  using S = typename std::remove_cvref_t<decltype(x)>::Scalar;
  Matrix<S, 3, 2> V;
  V << S(1), S(0), S(0), S(1), x(1), S(0);
  return V;
};
// Two equal columns: a singular distribution.
const auto repeated = [](const auto& x) {
  using S = typename std::remove_cvref_t<decltype(x)>::Scalar;
  Matrix<S, 3, 2> V;
  V << S(1), S(1), x(2), x(2), S(0), S(0);
  return V;
};

TEST(Involutivity, DistinguishesIntegrableFromContactDistributions) {
  const Eigen::Vector3d x(0.3, -0.8, 2.0);
  const auto yes = ad::involutivity(integrable, x);
  EXPECT_EQ(yes.status, ctrlkit::Status::success);
  EXPECT_TRUE(yes.involutive);
  EXPECT_EQ(yes.rank, 2);
  EXPECT_LE(yes.residual, tol::exact);
  const auto no = ad::involutivity(contact, x);
  EXPECT_EQ(no.status, ctrlkit::Status::success);
  EXPECT_FALSE(no.involutive);
  // dist((0,0,-1), span{(1,0,x2), (0,1,0)}) = 1/sqrt(1 + x2^2), relative to max(|br| = 1, sigma_max).
  const double smax = Eigen::JacobiSVD<Eigen::MatrixXd>(contact(x)).singularValues()(0);
  EXPECT_NEAR(no.residual, (1 / std::sqrt(1 + x(1) * x(1))) / std::max(1.0, smax), tol::exact);
  const auto sing = ad::involutivity(repeated, x);
  EXPECT_EQ(sing.status, ctrlkit::Status::rank_deficient);
  EXPECT_EQ(sing.rank, 1);
}

TEST(Involutivity, SingleInputAndConstantInputMatricesAreInvolutive) {
  const ctrlkit::models::FlexibleJoint robot;
  EXPECT_TRUE(ad::input_involutivity(robot, Eigen::Vector4d(0.1, 0.2, 0.3, 0.4)).involutive);
  EXPECT_THROW((void)ad::involutivity(contact, Eigen::Vector3d(0, 0, 0), 0.0), ctrlkit::invalid_argument);
}

}  // namespace
