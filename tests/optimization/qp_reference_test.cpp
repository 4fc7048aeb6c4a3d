// SPDX-License-Identifier: BSD-3-Clause
// The three benchmark families of ../shared/reference/qp (condensed MPC mpc_s and mpc_l, DeePC): the
// first instance from tests/data/qp (tests/data/qp/README.md) against the stored reference solution,
// ‖u − u_ref‖∞ ≤ 1e-8 (the reference is Octave's qp, confirmed by two other solvers to ~1e-12), with
// both algorithms; and, when the full reference folder is present, the 100-step receding-horizon loop.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/optimization.hpp>
#include <optimization/qp_problems.hpp>

namespace {

using ctrlkit::optimization::QpMethod;
using ctrlkit::optimization::QpResult;
using ctrlkit::optimization::QpSettings;
using ctrlkit::optimization::QpSolver;
using ctrlkit::optimization::QpStatus;
namespace tq = ctrlkit::test_qp;

constexpr double reference_tol = 1e-8;  // the accuracy target, ‖u − u_ref‖∞

const std::filesystem::path test_data = std::filesystem::path(CTRLKIT_TEST_DATA_DIR) / "qp";
const std::filesystem::path full_reference =
    std::filesystem::path(CTRLKIT_DATA_DIR) / ".." / "reference" / "qp";

QpSettings reference_settings(QpMethod m) {
  QpSettings s;
  s.method = m;
  return s;
}

class QpReference : public ::testing::TestWithParam<QpMethod> {};
std::string reference_method_name(const ::testing::TestParamInfo<QpMethod>& p) {
  return std::string(ctrlkit::optimization::to_string(p.param));
}
INSTANTIATE_TEST_SUITE_P(Both, QpReference, ::testing::Values(QpMethod::active_set, QpMethod::admm),
                         reference_method_name);

void check_mpc_first_instance(const std::string& family, QpMethod method) {
  const tq::MpcData d = tq::load_mpc(test_data / family);
  ASSERT_FALSE(d.empty()) << "missing " << (test_data / family);
  const tq::CondensedMpc c = tq::condense(d);
  const QpResult r =
      ctrlkit::optimization::solve_qp(c.qp.P, c.qp.q, c.qp.A, c.qp.l, c.qp.u, reference_settings(method));
  ASSERT_EQ(r.status, QpStatus::solved);
  EXPECT_LE((r.x - d.Uref.row(0).transpose()).lpNorm<Eigen::Infinity>(), reference_tol);
  // The reference objective is ½UᵀHU + fᵀU with H = SuᵀQ̄Su + R̄, half of ours (qp_problems.hpp).
  EXPECT_NEAR(0.5 * r.objective, d.objref(0), 1e-9 * std::abs(d.objref(0)));
  EXPECT_LE(r.primal_residual, 1e-9);
}

TEST_P(QpReference, MpcSmallFirstInstanceMatchesReference) { check_mpc_first_instance("mpc_s", GetParam()); }
TEST_P(QpReference, MpcLargeFirstInstanceMatchesReference) { check_mpc_first_instance("mpc_l", GetParam()); }

TEST_P(QpReference, DeepcMatchesReference) {
  const tq::DeepcData d = tq::load_deepc(test_data / "deepc");
  ASSERT_FALSE(d.empty());
  const tq::DenseQp qp = tq::deepc_qp(d);
  ASSERT_EQ(qp.P.rows(), 185);
  const QpResult r =
      ctrlkit::optimization::solve_qp(qp.P, qp.q, qp.A, qp.l, qp.u, reference_settings(GetParam()));
  ASSERT_EQ(r.status, QpStatus::solved);
  EXPECT_LE((r.x - d.zref).lpNorm<Eigen::Infinity>(), reference_tol);
  // The predicted inputs and outputs, the quantities a controller uses, to the same accuracy.
  const Eigen::VectorXd g = r.x.head(d.Up.cols()), gref = d.zref.head(d.Up.cols());
  EXPECT_LE((d.Uf * (g - gref)).lpNorm<Eigen::Infinity>(), reference_tol);
  EXPECT_LE((d.Yf * (g - gref)).lpNorm<Eigen::Infinity>(), reference_tol);
  EXPECT_NEAR(r.objective, d.objref, 1e-9 * std::abs(d.objref));  // same convention (rᵀQr omitted)
}

// The receding-horizon loop of the reference (x0seq, Uref rows): one solver object, q and bounds
// updated per step, warm-started from the previous solution.
TEST_P(QpReference, MpcRecedingHorizonLoopsMatchReference) {
  for (const std::string family : {"mpc_s", "mpc_l"}) {
    const tq::MpcData d = tq::load_mpc(full_reference / family);
    if (d.empty() || d.x0seq.rows() < 2) GTEST_SKIP() << "no full reference at " << full_reference;
    const tq::CondensedMpc c = tq::condense(d);
    QpSolver solver;
    solver.setup(c.qp.P, c.qp.q, c.qp.A, c.qp.l, c.qp.u, reference_settings(GetParam()));
    Eigen::VectorXd q = c.qp.q, l = c.qp.l, u = c.qp.u;
    double worst = 0.0;
    int constrained = 0;
    for (Eigen::Index k = 0; k < d.x0seq.rows(); ++k) {
      c.set_x0(d.x0seq.row(k).transpose(), q, l, u);
      solver.update_q(q);
      solver.update_bounds(l, u);
      const QpResult& r = solver.solve();
      ASSERT_EQ(r.status, QpStatus::solved) << family << " step " << k;
      worst = std::max(worst, (r.x - d.Uref.row(k).transpose()).lpNorm<Eigen::Infinity>());
      EXPECT_EQ(r.active_constraints, static_cast<int>(d.nactref(k))) << family << " step " << k;
      constrained += r.active_constraints > 0;
    }
    EXPECT_LE(worst, reference_tol) << family;
    EXPECT_EQ(constrained, family == "mpc_s" ? 8 : 12);  // the README's count of constrained steps
  }
}

}  // namespace
