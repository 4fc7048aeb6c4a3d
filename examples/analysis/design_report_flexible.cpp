// SPDX-License-Identifier: BSD-3-Clause
// design_report's model half for Spong's flexible joint (relative degree 4): 0.1 sin t on the link
// acceleration, whose gain L_q L_f^3 h depends on x (the maximum over the box is used).

#include <ctrlkit/models/flexible_joint.hpp>

#include "analysis/design_report_model.hpp"

namespace design_report {

ModelRun run_flexible(const Settings& s) {
  using namespace ctrlkit;
  return run_model<4, true>(s, models::FlexibleJoint{}, Matrix<double, 4, 1>(0, 0.1, 0, 0),
                            Vector<double, 4>(s.theta0, 0, s.theta0, 0),
                            control::ConstantReference<1>(Vector<double, 1>(s.reference)));
}

}  // namespace design_report
