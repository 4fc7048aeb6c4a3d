// SPDX-License-Identifier: BSD-3-Clause
// The first-order form of mechanical models: concepts, block and interleaved layouts, and the
// biped's drift / decoupling matrix against the reference.
#include <cmath>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <ctrlkit/models/biped5.hpp>
#include <ctrlkit/models/biped5_kinematics.hpp>
#include <ctrlkit/models/concepts.hpp>
#include <ctrlkit/models/first_order.hpp>
#include <ctrlkit/models/lagrangian.hpp>
#include <ctrlkit/models/two_link_arm.hpp>

#include "data/biped5_reference.hpp"
#include "support/test_support.hpp"

namespace {

using ctrlkit::Matrix;
using ctrlkit::Vector;
using ctrlkit::ad::Dual;
using ctrlkit::models::Biped5;
using ctrlkit::models::FirstOrder;
using ctrlkit::models::StateLayout;
namespace ref = ctrlkit::testing::biped5_reference;
using Vec5 = Vector<double, 5>;
using Vec10 = Vector<double, 10>;

using BlockBiped = FirstOrder<Biped5>;
using PaperBiped = FirstOrder<Biped5, StateLayout::interleaved>;

static_assert(ctrlkit::ControlAffineSystem<BlockBiped>);
static_assert(ctrlkit::ControlAffineSystem<PaperBiped>);
static_assert(ctrlkit::ControlAffineSystem<
              FirstOrder<ctrlkit::models::LagrangianSystem<ctrlkit::models::Biped5Energies>>>);
static_assert(ctrlkit::ControlAffineSystem<FirstOrder<ctrlkit::models::TwoLinkArm>>);
static_assert(ctrlkit::ControlAffineModelFor<BlockBiped, Dual<double, 10>>);
static_assert(BlockBiped::state_dim == 10 && BlockBiped::input_dim == 5 && BlockBiped::output_dim == 5);
static_assert(ctrlkit::models::velocity_index(StateLayout::interleaved, 5, 2) == 5);
static_assert(ctrlkit::models::velocity_index(StateLayout::block, 5, 2) == 7);

TEST(FirstOrder, InterleaveAndDeinterleaveAreInverse) {
  Vec10 x;
  for (int i = 0; i < 10; ++i) x(i) = i;
  const Vec10 xi = ctrlkit::models::interleave(x);
  const Vec10 expected = (Vec10() << 0, 5, 1, 6, 2, 7, 3, 8, 4, 9).finished();
  EXPECT_TRUE(ctrlkit::testing::near(xi, expected, 0.0));
  EXPECT_TRUE(ctrlkit::testing::near(ctrlkit::models::deinterleave(xi), x, 0.0));
}

TEST(FirstOrder, InterleavedStateMatchesPapersOrdering) {
  for (const ref::Case& c : ref::cases) {
    const Vec5 q = Eigen::Map<const Vec5>(c.q), qd = Eigen::Map<const Vec5>(c.qd);
    EXPECT_TRUE(
        ctrlkit::testing::near(PaperBiped::state(q, qd), Eigen::Map<const Vec10>(c.x_interleaved), 0.0));
    EXPECT_TRUE(ctrlkit::testing::near(PaperBiped::positions(PaperBiped::state(q, qd)), q, 0.0));
    EXPECT_TRUE(ctrlkit::testing::near(BlockBiped::velocities(BlockBiped::state(q, qd)), qd, 0.0));
  }
}

// The drift's acceleration part is L_f² h = D⁻¹(−H − G) and g's is D⁻¹ (the decoupling matrix).
TEST(FirstOrder, BipedDriftAndInputMatrixMatchReference) {
  const PaperBiped paper;
  const BlockBiped block;
  for (const ref::Case& c : ref::cases) {
    const Vec5 q = Eigen::Map<const Vec5>(c.q), qd = Eigen::Map<const Vec5>(c.qd);
    const Vec10 xi = Eigen::Map<const Vec10>(c.x_interleaved);
    const Vec10 f = paper.drift(xi);
    const Matrix<double, 10, 5> g = paper.input_matrix(xi);
    // Same 1e-12 relative as the reference test of the closed form (biped5_test.cpp).
    for (int i = 0; i < 5; ++i) {
      EXPECT_EQ(f(2 * i), qd(i));
      EXPECT_NEAR(f(2 * i + 1), c.Lf2h[i], 1e-12 * std::max(1.0, std::abs(c.Lf2h[i])));
      EXPECT_TRUE(g.row(2 * i).isZero(0.0));
      for (int j = 0; j < 5; ++j) EXPECT_NEAR(g(2 * i + 1, j), c.D_inv[i][j], 1e-12);
    }
    EXPECT_TRUE(ctrlkit::testing::near(paper.output(xi), q, 0.0));
    // The two layouts describe the same vector field.
    const Vec10 xb = BlockBiped::state(q, qd);
    EXPECT_TRUE(ctrlkit::testing::near(ctrlkit::models::interleave(block.drift(xb)), f, 0.0));
    Matrix<double, 10, 5> gb_interleaved;
    for (int j = 0; j < 5; ++j)
      gb_interleaved.col(j) = ctrlkit::models::interleave(Vec10(block.input_matrix(xb).col(j)));
    EXPECT_TRUE(ctrlkit::testing::near(gb_interleaved, g, 0.0));
    EXPECT_TRUE(ctrlkit::testing::near(block.output(xb), paper.output(xi), 0.0));
  }
}

// Lie derivatives need the Jacobian of f: AD through FirstOrder<Biped5> against central differences.
TEST(FirstOrder, DriftJacobianByDualMatchesCentralDifferences) {
  const BlockBiped sys;
  const Vec10 x = (Vec10() << 0.1, -0.2, 0.15, 0.3, -0.1, 0.4, -0.3, 0.2, 0.5, -0.6).finished();
  using D = Dual<double, 10>;
  Vector<D, 10> xa;
  for (int i = 0; i < 10; ++i) xa(i) = D(x(i), i);
  const Vector<D, 10> fa = sys.drift(xa);
  const Vec10 f0 = sys.drift(x);
  // Values: the double path may use vectorised kernels, the dual path not: a few ulps of |f| ~ 10.
  for (int i = 0; i < 10; ++i) EXPECT_NEAR(fa(i).value(), f0(i), 1e-13);
  const double h = ctrlkit::testing::tol::fd_step;
  for (int j = 0; j < 10; ++j) {
    Vec10 xp = x, xm = x;
    xp(j) += h;
    xm(j) -= h;
    const Vec10 fd = (sys.drift(xp) - sys.drift(xm)) / (2 * h);
    for (int i = 0; i < 10; ++i) {
      // |f| ~ 50 and |f'''| ~ 1e3: rounding eps |f| / h ~ 1e-8, truncation h² f''' ~ 1e-9.
      EXPECT_NEAR(fa(i).derivative(j), fd(i), 1e-6) << "df_" << i << "/dx_" << j;
    }
  }
}

TEST(FirstOrder, DriftRejectsNonFiniteState) {
  const BlockBiped sys;
  Vec10 x = Vec10::Zero();
  x(7) = std::numeric_limits<double>::infinity();
  EXPECT_THROW((void)sys.drift(x), ctrlkit::invalid_argument);
}

}  // namespace
