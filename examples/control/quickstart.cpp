// The README's example: the paper's controller for the five-link biped, closed loop by CVODE.
#include <cstdio>

#include <ctrlkit/ctrlkit.hpp>
#include <ctrlkit/simulation.hpp>

int main() {
  using namespace ctrlkit;
  using Biped = models::FirstOrder<models::Biped5, models::StateLayout::interleaved>;  // x = (th1, th1', ...)
  const control::FeedbackLinearization<2, Biped, control::ConstantReference<5>> controller(
      Biped{}, Eigen::Matrix<int, 5, 1>::Constant(2),                        // relative degrees r_i = 2
      control::TrackingGains::uniform(5, Eigen::Vector2d(1000, 1000), 0.1),  // alpha_1, alpha_2, eps
      control::ConstantReference<5>(Vector<double, 5>::Zero()));             // y_d = 0
  const Vector<double, 5> q0 = Vector<double, 5>::Constant(0.2), qd0 = Vector<double, 5>::Zero();
  const auto run = simulation::simulate_closed_loop(Biped{}, controller, Biped::state(q0, qd0),
                                                    simulation::time_grid(0.0, 10.0, 101));
  std::printf("%s: |x(10)| = %.1e after %ld CVODE steps\n", to_string(run.status).data(), run.x.back().norm(),
              run.stats.steps);
  return run.ok() && run.x.back().norm() < 1e-5 ? 0 : 1;
}
