// Compile cost: one PDE simulation (ETDRK4), checked against the KdV soliton it must reproduce.
#include <cmath>

#include <ctrlkit/identification/pde/solvers.hpp>

#include "expect.hpp"

int main() {
  namespace pde = ctrlkit::identification::pde;
  // u = (c/2) sech^2(sqrt(c)/2 (x - c t - x0)) solves u_t = -6 u u_x - u_xxx; on [-20, 20) with 128
  // nodes the soliton's tails are below 1e-8 at the ends, and ETDRK4's error at dt = 0.05 over t = 1
  // is about 1e-6 (fourth order; the solver tests give 5e-5 at dt = 0.1 over t = 4).
  const double c = 1.0, x0 = -5.0;
  const pde::PeriodicDomain domain{-20.0, 40.0, 128};
  const Eigen::VectorXd x = domain.nodes();
  auto soliton = [&](double t) {
    return Eigen::VectorXd(
        (0.5 * c * (0.5 * std::sqrt(c) * (x.array() - c * t - x0)).cosh().square().inverse()).matrix());
  };
  const Eigen::VectorXd times = Eigen::VectorXd::LinSpaced(2, 0.0, 1.0);
  const pde::Simulation run = pde::simulate_kdv(domain, soliton(0.0), times, 0.05);
  if (run.status != ctrlkit::Status::success) return compile_cost::assert_fail("pde_simulate", "status");
  const double error = (run.field->real(0).col(1) - soliton(1.0)).cwiseAbs().maxCoeff();
  return compile_cost::assert_within("pde_simulate, max |u - soliton|", error, 1e-4);
}
