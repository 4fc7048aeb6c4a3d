// Compile cost: a two-link arm defined by its energies T and V (LagrangianSystem), in a
// feedback-linearized closed loop integrated by CVODE with the AD Jacobian.
#include <cstdio>

#include <ctrlkit/core/math.hpp>
#include <ctrlkit/control/feedback_linearization.hpp>
#include <ctrlkit/control/reference.hpp>
#include <ctrlkit/control/tracking_gains.hpp>
#include <ctrlkit/models/first_order.hpp>
#include <ctrlkit/models/lagrangian.hpp>
#include <ctrlkit/simulation/closed_loop.hpp>

// T and V of a two-link arm written directly (no link kinematics): the T/V route of LagrangianSystem.
struct ArmEnergies {
  static constexpr int dof = 2, input_dim = 2;
  double m1 = 1.0, m2 = 0.8, l1 = 0.5, lc1 = 0.25, lc2 = 0.2, i1 = 0.02, i2 = 0.011, g = 9.81;

  template <class Q, class V>
  auto kinetic(const ctrlkit::Vector<Q, 2>& q, const ctrlkit::Vector<V, 2>& qd) const {
    using ctrlkit::math::cos;
    const auto c2 = cos(q(1));
    const auto w12 = qd(0) + qd(1);
    const auto v2sq = l1 * l1 * qd(0) * qd(0) + lc2 * lc2 * w12 * w12 + 2.0 * l1 * lc2 * c2 * qd(0) * w12;
    return 0.5 * (m1 * lc1 * lc1 + i1) * qd(0) * qd(0) + 0.5 * m2 * v2sq + 0.5 * i2 * w12 * w12;
  }
  template <class S>
  S potential(const ctrlkit::Vector<S, 2>& q) const {
    using ctrlkit::math::sin;
    return g * (m1 * lc1 * sin(q(0)) + m2 * (l1 * sin(q(0)) + lc2 * sin(q(0) + q(1))));
  }
};

int main() {
  using namespace ctrlkit;
  using Arm = models::FirstOrder<models::LagrangianSystem<ArmEnergies>>;
  const control::FeedbackLinearization<2, Arm, control::ConstantReference<2>> fl(
      Arm{}, Eigen::Matrix<int, 2, 1>::Constant(2), control::TrackingGains::uniform(2, Eigen::Vector2d(100, 20), 1.0),
      control::ConstantReference<2>(Vector<double, 2>::Zero()));
  const auto run = simulation::simulate_closed_loop(Arm{}, fl, Vector<double, 4>(0.3, -0.2, 0.0, 0.0),
                                                    simulation::time_grid(0.0, 2.0, 21));
  std::printf("%s |x(2)| = %.3e\n", to_string(run.status).data(), run.x.back().norm());
  return run.ok() ? 0 : 1;
}
