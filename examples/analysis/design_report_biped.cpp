// SPDX-License-Identifier: BSD-3-Clause
// design_report's model half for the five-link biped (App. A): 0.1 sin t on th1'' (q_noise_1, (50)).

#include <ctrlkit/models/biped5.hpp>
#include <ctrlkit/models/first_order.hpp>

#include "analysis/design_report_model.hpp"

namespace design_report {

ModelRun run_biped(const Settings& s) {
  using namespace ctrlkit;
  using Nominal = models::FirstOrder<models::Biped5, models::StateLayout::interleaved>;
  Matrix<double, 10, 1> q = Matrix<double, 10, 1>::Zero();
  q(1) = 0.1;  // q_noise_1 (50)
  const Vector<double, 5> q0 = Vector<double, 5>::Constant(s.theta0), qd0 = Vector<double, 5>::Zero();
  return run_model<2, false>(s, Nominal{}, q, Nominal::state(q0, qd0),
                             control::ConstantReference<5>(Vector<double, 5>::Constant(s.reference)));
}

}  // namespace design_report
