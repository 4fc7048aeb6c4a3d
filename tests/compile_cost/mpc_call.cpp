// Compile cost: one LinearMpc built and stepped, checked against the scalar LQR gain.
#include <cmath>

#include <ctrlkit/control/linear_mpc.hpp>

#include "expect.hpp"

int main() {
  namespace ctl = ctrlkit::control;
  // x+ = 2x + u, y = x, Q = R = 1: the DARE p = 4p - 4p^2/(1 + p) + 1 gives p = 2 + sqrt(5), and
  // with the DARE terminal cost the unconstrained MPC input is u = -K x, K = 2p/(1 + p), for any N.
  ctl::MpcWeights w;
  w.Q = Eigen::MatrixXd::Ones(1, 1);
  w.R = Eigen::MatrixXd::Ones(1, 1);
  ctl::MpcSettings s;
  s.horizon = 5;
  ctl::LinearMpc mpc(Eigen::MatrixXd::Constant(1, 1, 2.0), Eigen::MatrixXd::Ones(1, 1),
                     Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1), w, {}, s);
  const double p = 2.0 + std::sqrt(5.0), K = 2.0 * p / (1.0 + p);
  const double error = std::abs(mpc.step(Eigen::VectorXd::Ones(1)).u(0) + K);
  return compile_cost::assert_within("LinearMpc::step, |u + K x|", error,
                                     1e-12);  // rounding of a 5-step solve
}
