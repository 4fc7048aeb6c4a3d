// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The integrator settings of the simulation tests that compare against exact solutions: rtol 1e-10
// and atol 1e-12 keep CVODE's global error near 1e-10 on their O(1), well-damped problems.

#include <ctrlkit/simulation/options.hpp>

namespace ctrlkit::testing {

inline simulation::Options tight() {
  simulation::Options o;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  return o;
}

}  // namespace ctrlkit::testing
