// SPDX-License-Identifier: BSD-3-Clause
#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <ctrlkit/autodiff.hpp>
#include <ctrlkit/models.hpp>

#include "autodiff/lie_test_models.hpp"
#include "support/test_support.hpp"

namespace {

namespace ad = ctrlkit::ad;
namespace tol = ctrlkit::testing::tol;
using ctrlkit::Matrix;
using ctrlkit::Vector;
using ctrlkit::models::AtanSystem;
using ctrlkit::models::FlexibleJoint;
using ctrlkit::testing::MimoOneTwo;
using ctrlkit::testing::RandomSmooth;

static_assert(ad::LieSystem<AtanSystem>);
static_assert(ad::LieSystem<FlexibleJoint>);
static_assert(ctrlkit::ControlAffineSystem<FlexibleJoint>);
static_assert(ctrlkit::DisturbedModel<AtanSystem>);
struct NoOutput {
  static constexpr int state_dim = 1, input_dim = 1, output_dim = 1;
  template <class S>
  Vector<S, 1> drift(const Vector<S, 1>& x) const {
    return x;
  }
  template <class S>
  Matrix<S, 1, 1> input_matrix(const Vector<S, 1>& x) const {
    return x;
  }
};
static_assert(!ad::LieSystem<NoOutput>);

RandomSmooth random_smooth(std::uint64_t seed) {
  auto gen = ctrlkit::testing::rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RandomSmooth m;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m.a(i, j) = u(gen), m.b(i, j) = 1.5 * u(gen);
    m.c(i) = u(gen), m.d(i) = u(gen);
    for (int j = 0; j < 2; ++j) m.e(i, j) = 1.0 + u(gen);
  }
  return m;
}

TEST(LieDerivatives, AtanSystemMatchesThePapersClosedForms) {
  // (177): L_f h = atan x2, L_f^2 h = 0, L_g h = 0, L_g L_f h = 1/(1+x2^2), L_q h = 1, L_q L_f h = 0.
  // Closed forms of O(1) size, same operations in another order: tol::exact.
  const AtanSystem sys;
  for (const double x2 : {-2.0, -0.3, 0.0, 0.7, 5.0}) {
    const Vector<double, 2> x(0.4, x2);
    const auto L = ad::lie_derivatives<3>(sys, x);
    EXPECT_NEAR(L(0, 0), 0.4, tol::exact);
    EXPECT_NEAR(L(0, 1), std::atan(x2), tol::exact);
    EXPECT_NEAR(L(0, 2), 0.0, tol::exact);
    EXPECT_NEAR(L(0, 3), 0.0, tol::exact);
    const auto G = ad::input_lie_derivatives<1>(sys, x);
    EXPECT_NEAR(G.along[0](0, 0), 0.0, tol::exact);
    EXPECT_NEAR(G.along[1](0, 0), 1.0 / (1.0 + x2 * x2), tol::exact);
    const auto Q = ad::disturbance_lie_derivatives<1>(sys, x);
    EXPECT_NEAR(Q.along[0](0, 0), 1.0, tol::exact);
    EXPECT_NEAR(Q.along[1](0, 0), 0.0, tol::exact);
    const auto D = ad::decoupling<2>(sys, x);
    EXPECT_NEAR(D.A(0, 0), 1.0 / (1.0 + x2 * x2), tol::exact);
    EXPECT_NEAR(D.b(0), 0.0, tol::exact);
    EXPECT_NEAR(D.lie(0, 1), std::atan(x2), tol::exact);
    EXPECT_EQ(D.input_leakage, 0.0);
  }
}

// Hand-derived Lie derivatives of Spong's flexible joint, h = x1 (a = MgL/I, b = k/I, c = k/J):
//   L_f h = x2,  L_f^2 h = -a sin x1 - b (x1 - x3),  L_f^3 h = -a cos x1 x2 - b (x2 - x4),
//   L_f^4 h = a sin x1 x2^2 - (a cos x1 + b) L_f^2 h + b c (x1 - x3),  L_g L_f^3 h = b / J = k/(I J).
struct FlexibleClosedForm {
  Eigen::Matrix<double, 5, 1> lie;
  double gain;
};
FlexibleClosedForm flexible_closed_form(const ctrlkit::models::FlexibleJointParams& p,
                                        const Vector<double, 4>& x) {
  const double a = p.mass * p.gravity * p.com_distance / p.link_inertia, b = p.stiffness / p.link_inertia,
               c = p.stiffness / p.rotor_inertia;
  FlexibleClosedForm r;
  const double l2 = -a * std::sin(x(0)) - b * (x(0) - x(2));
  r.lie << x(0), x(1), l2, -a * std::cos(x(0)) * x(1) - b * (x(1) - x(3)),
      a * std::sin(x(0)) * x(1) * x(1) - (a * std::cos(x(0)) + b) * l2 + b * c * (x(0) - x(2));
  r.gain = b / p.rotor_inertia;
  return r;
}

TEST(LieDerivatives, FlexibleJointMatchesHandDerivedFormsAtRandomStates) {
  const FlexibleJoint robot;
  auto gen = ctrlkit::testing::rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const Vector<double, 4> x = ctrlkit::testing::uniform_vector<4>(gen, -2.0, 2.0);
    const auto cf = flexible_closed_form(robot.params(), x);
    const auto L = ad::lie_derivatives<4>(robot, x);
    // L_f^4 h reaches ~1e5 (b c = 4e5 1/s^4): relative tolerance tol::exact on max(1, |value|).
    EXPECT_TRUE(ctrlkit::testing::near_rel(L.row(0).transpose(), cf.lie, tol::exact));
    const auto G = ad::input_lie_derivatives<3>(robot, x);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(G.along[k](0, 0), 0.0) << "k = " << k;  // structurally zero
    EXPECT_NEAR(G.along[3](0, 0), cf.gain, tol::exact * cf.gain);
    const auto D = ad::decoupling<4>(robot, x);
    EXPECT_NEAR(D.A(0, 0), cf.gain, tol::exact * cf.gain);
    EXPECT_NEAR(D.b(0), cf.lie(4), tol::exact * std::max(1.0, std::abs(cf.lie(4))));
    EXPECT_TRUE(ctrlkit::testing::near_rel(D.lie.row(0).transpose(), cf.lie.head<4>(), tol::exact));
    EXPECT_EQ(D.input_leakage, 0.0);
  }
}

TEST(LieDerivatives, MimoDecouplingMatchesClosedFormsWithMixedDegrees) {
  // See MimoOneTwo: r = (1, 2), A = [1 0; x3 1 + x1^2], b = (-x3, -sin x1 + x3^2).
  const MimoOneTwo sys;
  const Vector<double, 3> x(0.8, -0.4, 1.3);
  const auto D = ad::decoupling<2>(sys, x, Eigen::Vector2i(1, 2));
  Eigen::Matrix2d A;
  A << 1, 0, x(2), 1 + x(0) * x(0);
  EXPECT_TRUE(ctrlkit::testing::near(D.A, A, tol::exact));
  EXPECT_NEAR(D.b(0), -x(2), tol::exact);
  EXPECT_NEAR(D.b(1), -std::sin(x(0)) + x(2) * x(2), tol::exact);
  EXPECT_NEAR(D.lie(0, 0), x(2), tol::exact);
  EXPECT_EQ(D.lie(0, 1), 0.0);  // k >= r_1 is not filled
  EXPECT_NEAR(D.lie(1, 0), x(0), tol::exact);
  EXPECT_NEAR(D.lie(1, 1), x(1), tol::exact);
  EXPECT_LE(D.input_leakage, tol::exact);
}

// Central differences of a scalar function of x along e_l.
template <class F>
Eigen::Vector3d fd_gradient(const F& fun, const Eigen::Vector3d& x) {
  Eigen::Vector3d gr;
  for (int l = 0; l < 3; ++l) {
    Eigen::Vector3d xp = x, xm = x;
    xp(l) += tol::fd_step;
    xm(l) -= tol::fd_step;
    gr(l) = (fun(xp) - fun(xm)) / (2 * tol::fd_step);
  }
  return gr;
}

TEST(LieDerivatives, AgreeWithCentralFiniteDifferencesOnRandomSmoothModels) {
  // L_f^{k+1} h = grad(L_f^k h) . f and L_{g_j} L_f^k h = grad(L_f^k h) . g_j, with the gradient taken by
  // central differences of the AD value of L_f^k h: an independent check of both the Taylor recurrences
  // and the dual seeding. Step 1e-6, values O(1..10): error ~1e-9, tolerance 1e-6 relative
  // (tol::finite_diff).
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const RandomSmooth m = random_smooth(seed);
    auto gen = ctrlkit::testing::rng(100 + seed);
    const Eigen::Vector3d x = ctrlkit::testing::uniform_vector<3>(gen, -1.0, 1.0);
    const auto L = ad::lie_derivatives<3>(m, x);
    const auto G = ad::input_lie_derivatives<2>(m, x);
    const auto grads = ad::lie_gradients<2>(m, x);
    const Eigen::Vector3d f = m.drift(x);
    const Eigen::Matrix<double, 3, 2> g = m.input_matrix(x);
    for (int i = 0; i < 2; ++i)
      for (int k = 0; k <= 2; ++k) {
        const Eigen::Vector3d gr =
            fd_gradient([&](const Eigen::Vector3d& z) { return ad::lie_derivatives<2>(m, z)(i, k); }, x);
        const double scale = std::max(1.0, gr.norm() * std::max(f.norm(), g.norm()));
        EXPECT_NEAR(L(i, k + 1), gr.dot(f), tol::finite_diff * scale)
            << "seed " << seed << " i " << i << " k " << k;
        for (int j = 0; j < 2; ++j) EXPECT_NEAR(G.along[k](i, j), gr.dot(g.col(j)), tol::finite_diff * scale);
        EXPECT_TRUE(ctrlkit::testing::near(grads.along[k].row(i).transpose(), gr, tol::finite_diff * scale));
      }
  }
}

TEST(LieDerivatives, DecouplingAgreesWithMixedDerivativesOnRandomModels) {
  // Two code paths (the hot path's truncated sweep vs the full dual sweep): A, b and L_f^k h agree for
  // any r, here r = (1, 1) and r = (3, 3) on a model whose relative degree is 1.
  for (std::uint64_t seed : {4u, 5u}) {
    const RandomSmooth m = random_smooth(seed);
    auto gen = ctrlkit::testing::rng(200 + seed);
    const Eigen::Vector3d x = ctrlkit::testing::uniform_vector<3>(gen, -1.0, 1.0);
    const auto G = ad::input_lie_derivatives<3>(m, x);
    const auto D1 = ad::decoupling<1>(m, x);
    EXPECT_TRUE(ctrlkit::testing::near(D1.A, G.along[0], tol::exact));
    EXPECT_TRUE(ctrlkit::testing::near(D1.b, G.lie.col(1), tol::exact));
    const auto D3 = ad::decoupling<3>(m, x);
    EXPECT_TRUE(ctrlkit::testing::near_rel(D3.A, G.along[2], tol::exact));
    EXPECT_TRUE(ctrlkit::testing::near_rel(D3.lie, G.lie.leftCols<3>(), tol::exact));
    EXPECT_TRUE(ctrlkit::testing::near_rel(D3.b, G.lie.col(3), tol::exact));
    EXPECT_GT(D3.input_leakage, 1e-3);  // r = (3, 3) is not this model's relative degree: flagged
  }
}

TEST(LieDerivatives, DecouplingDifferentiatesOnceMoreWithADualState) {
  // b = L_f^4 h and its gradient for the flexible joint: outer Dual<double, 4> state through the hot path
  // against lie_gradients (a different sweep): tol::exact relative to the ~1e5 size of the entries.
  const FlexibleJoint robot;
  const Vector<double, 4> x(0.3, -0.7, 1.1, 0.4);
  using D4 = ad::Dual<double, 4>;
  Vector<D4, 4> xd;
  for (int l = 0; l < 4; ++l) xd(l) = D4(x(l), l);
  const auto D = ad::decoupling<4>(robot, xd);
  const auto grads = ad::lie_gradients<4>(robot, x);
  Eigen::Vector4d db;
  for (int l = 0; l < 4; ++l) db(l) = D.b(0).derivative(l);
  EXPECT_TRUE(ctrlkit::testing::near_rel(db, grads.along[4].row(0).transpose(), tol::exact));
  EXPECT_NEAR(D.A(0, 0).derivative(2), 0.0, tol::exact);  // A = k/(IJ) is constant
}

// The flexible joint with run-time sizes: the same Lie derivatives through dynamic-size code paths.
struct DynamicFlexibleJoint {
  static constexpr int state_dim = Eigen::Dynamic, input_dim = 1, output_dim = Eigen::Dynamic;
  FlexibleJoint fixed;
  [[nodiscard]] int state_size() const { return 4; }
  [[nodiscard]] int output_size() const { return 1; }
  template <class S>
  Vector<S, Eigen::Dynamic> drift(const Vector<S, Eigen::Dynamic>& x) const {
    return fixed.drift(Vector<S, 4>(x));
  }
  template <class S>
  Matrix<S, Eigen::Dynamic, 1> input_matrix(const Vector<S, Eigen::Dynamic>& x) const {
    return fixed.input_matrix(Vector<S, 4>(x));
  }
  template <class S>
  Vector<S, Eigen::Dynamic> output(const Vector<S, Eigen::Dynamic>& x) const {
    return fixed.output(Vector<S, 4>(x));
  }
};

TEST(LieDerivatives, DynamicSizeModelsGiveTheFixedSizeResults) {
  const DynamicFlexibleJoint dyn;
  const Vector<double, 4> x(0.5, 0.2, -0.3, 0.9);
  const Eigen::VectorXd xd = x;
  EXPECT_TRUE(
      ctrlkit::testing::near(ad::lie_derivatives<4>(dyn, xd), ad::lie_derivatives<4>(dyn.fixed, x), 0.0));
  const auto Gd = ad::input_lie_derivatives<3>(dyn, xd);
  const auto Gf = ad::input_lie_derivatives<3>(dyn.fixed, x);
  EXPECT_EQ(Gd.along[3](0, 0), Gf.along[3](0, 0));
  const auto Dd = ad::decoupling<4>(dyn, xd, Eigen::VectorXi::Constant(1, 4));
  const auto Df = ad::decoupling<4>(dyn.fixed, x);
  EXPECT_EQ(Dd.A(0, 0), Df.A(0, 0));
  EXPECT_EQ(Dd.b(0), Df.b(0));
  EXPECT_THROW((void)ad::lie_derivatives<2>(dyn, Eigen::VectorXd(Eigen::VectorXd::Zero(3))),
               ctrlkit::invalid_argument);
}

// x' = A x + B u, y = C x: L_f^k h = C A^k x and L_g L_f^k h = C A^k B.
struct LinearSystem {
  static constexpr int state_dim = 3, input_dim = 1, output_dim = 1;
  Eigen::Matrix3d A;
  Eigen::Vector3d B;
  Eigen::RowVector3d C;
  template <class S>
  Vector<S, 3> drift(const Vector<S, 3>& x) const {
    return A.cast<S>() * x;
  }
  template <class S>
  Matrix<S, 3, 1> input_matrix(const Vector<S, 3>& /*x*/) const {
    return B.cast<S>();
  }
  template <class S>
  Vector<S, 1> output(const Vector<S, 3>& x) const {
    return C.cast<S>() * x;
  }
};

TEST(LieDerivatives, LinearSystemToOrderSixMatchesMatrixPowers) {
  LinearSystem sys;
  sys.A << -0.5, 1.0, 0.2, -1.1, 0.3, 0.4, 0.6, -0.7, -0.2;
  sys.B << 0.3, -1.0, 0.8;
  sys.C << 1.0, 0.5, -0.4;
  const Eigen::Vector3d x(0.9, -0.3, 1.4);
  const auto L = ad::lie_derivatives<6>(sys, x);
  const auto G = ad::input_lie_derivatives<6>(sys, x);
  Eigen::Matrix3d Ak = Eigen::Matrix3d::Identity();
  for (int k = 0; k <= 6; ++k) {
    // |C A^k x| stays O(1) here; Taylor recurrences vs matrix products, k roundings: 10 tol::exact.
    EXPECT_NEAR(L(0, k), (sys.C * Ak * x)(0), tol::exact * 10) << "k = " << k;
    EXPECT_NEAR(G.along[k](0, 0), (sys.C * Ak * sys.B)(0), tol::exact * 10) << "k = " << k;
    Ak = sys.A * Ak;
  }
}

TEST(LieDerivatives, RejectBadArgumentsWithAMessage) {
  const FlexibleJoint robot;
  Vector<double, 4> x(0.1, 0.2, 0.3, 0.4);
  try {
    (void)ad::decoupling<4>(robot, x, Eigen::Matrix<int, 1, 1>(5));
    FAIL() << "no throw";
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ctrlkit::ad::decoupling: r(0) = 5 is outside [1, K = 4]"),
              std::string::npos)
        << e.what();
  }
  x(2) = std::nan("");
  try {
    (void)ad::lie_derivatives<2>(robot, x);
    FAIL() << "no throw";
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ctrlkit::ad::lie_derivatives: x(2) is not finite"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
