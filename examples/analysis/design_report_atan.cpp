// SPDX-License-Identifier: BSD-3-Clause
// design_report's model half for the paper's system (177): x1' = atan(x2) + d, x2' = u, y = x1,
// tracking y_d = -cos t (180) under d = a sin(omega t) ((178): 0.8 sin 2t).

#include <numbers>

#include <ctrlkit/models/atan_system.hpp>

#include "analysis/design_report_model.hpp"

namespace design_report {

ModelRun run_atan(const Settings& s) {
  using namespace ctrlkit;
  // -cos t = sin(t - pi/2)
  const control::SinusoidReference<1> yd(Vector<double, 1>(1.0), Vector<double, 1>(1.0),
                                         Vector<double, 1>(-std::numbers::pi / 2), Vector<double, 1>(0.0));
  ModelRun run = run_model<2, true>(s, models::AtanSystem{}, Matrix<double, 2, 1>(1, 0),
                                    Vector<double, 2>(s.theta0, 0), yd);
  run.reference_text = "-cos t";
  return run;
}

}  // namespace design_report
