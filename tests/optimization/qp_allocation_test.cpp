// SPDX-License-Identifier: BSD-3-Clause
// The receding-horizon pattern (setup once; update_q, update_bounds, solve per step) does not allocate
// after the first solve: Eigen's heap allocations are forbidden in the loop
// (Eigen::internal::set_is_malloc_allowed with EIGEN_RUNTIME_NO_MALLOC: an allocation fails an
// eigen_assert, so the test aborts in the dev and asan builds, which keep assertions on). The solver's
// std::vector members are sized in setup and only reassigned at the same size.

#include <filesystem>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/optimization.hpp>
#include <optimization/qp_problems.hpp>

namespace {

using ctrlkit::optimization::QpMethod;
using ctrlkit::optimization::QpSettings;
using ctrlkit::optimization::QpSolver;
using ctrlkit::optimization::QpStatus;

void loop_without_allocation(QpMethod method) {
  const ctrlkit::test_qp::MpcData d =
      ctrlkit::test_qp::load_mpc(std::filesystem::path(CTRLKIT_TEST_DATA_DIR) / "qp" / "mpc_s");
  ASSERT_FALSE(d.empty());
  const ctrlkit::test_qp::CondensedMpc c = ctrlkit::test_qp::condense(d);
  QpSettings s;
  s.method = method;
  QpSolver solver;
  solver.setup(c.qp.P, c.qp.q, c.qp.A, c.qp.l, c.qp.u, s);
  ASSERT_EQ(solver.solve().status, QpStatus::solved);
  // States along a decaying trajectory from x0: constrained first, then unconstrained steps.
  Eigen::VectorXd q = c.qp.q, l = c.qp.l, u = c.qp.u;
  const Eigen::VectorXd x0 = d.x0seq.row(0).transpose();
  Eigen::VectorXd xk = x0;
  bool all_solved = true;
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < 20; ++k) {
    xk = (1.0 - 0.05 * k) * x0;
    c.set_x0(xk, q, l, u);
    solver.update_q(q);
    solver.update_bounds(l, u);
    all_solved = all_solved && solver.solve().status == QpStatus::solved;
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(all_solved);
}

TEST(QpSolverAllocation, ActiveSetLoopDoesNotAllocate) { loop_without_allocation(QpMethod::active_set); }
TEST(QpSolverAllocation, AdmmLoopDoesNotAllocateAfterFirstPolish) { loop_without_allocation(QpMethod::admm); }

}  // namespace
