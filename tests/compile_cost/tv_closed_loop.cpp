// Compile cost: the two-link arm defined by its energies T and V (`models::TwoLinkArm`, a
// LagrangianSystem), in a feedback-linearized closed loop integrated by CVODE with the AD Jacobian.
// Checked against the closed-loop error dynamics the controller imposes.
#include <cmath>

#include <ctrlkit/control/feedback_linearization.hpp>
#include <ctrlkit/control/reference.hpp>
#include <ctrlkit/control/tracking_gains.hpp>
#include <ctrlkit/models/first_order.hpp>
#include <ctrlkit/models/two_link_arm.hpp>
#include <ctrlkit/simulation/closed_loop.hpp>

#include "expect.hpp"

int main() {
  using namespace ctrlkit;
  using Arm = models::FirstOrder<models::TwoLinkArm>;  // x = (q, q'), y = q
  const control::FeedbackLinearization<2, Arm, control::ConstantReference<2>> fl(
      Arm{}, Eigen::Matrix<int, 2, 1>::Constant(2),
      control::TrackingGains::uniform(2, Eigen::Vector2d(100, 20), 1.0),
      control::ConstantReference<2>(Vector<double, 2>::Zero()));
  simulation::Options options;
  options.rtol = 1e-10;
  options.atol = 1e-12;
  const Vector<double, 2> q0(0.3, -0.2);
  const auto run = simulation::simulate_closed_loop(Arm{}, fl, Vector<double, 4>(q0(0), q0(1), 0.0, 0.0),
                                                    simulation::time_grid(0.0, 0.5, 6), options);
  if (!run.ok()) return compile_cost::assert_fail("simulate_closed_loop", run.message.c_str());
  // Exact linearization: each q_i obeys q'' + 20 q' + 100 q = 0 (a double pole at -10), so from rest
  // q_i(t) = q_i(0) (1 + 10 t) exp(-10 t).
  double error = 0.0;
  for (std::size_t k = 0; k < run.t.size(); ++k) {
    const double t = run.t[k];
    for (int i = 0; i < 2; ++i)
      error = std::fmax(error, std::abs(run.x[k](i) - q0(i) * (1 + 10 * t) * std::exp(-10 * t)));
  }
  // CVODE at rtol 1e-10 on an O(1) decaying trajectory.
  return compile_cost::assert_within("T/V arm closed loop, max |q - analytic|", error, 1e-7);
}
