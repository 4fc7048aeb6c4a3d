// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// What the biped examples share: the paper's plant and controller types, its gains and disturbance,
// and the analytic joint error that checks a closed-loop run. Not library API.

#include <cmath>

#include <ctrlkit/control/feedback_linearization.hpp>
#include <ctrlkit/control/reference.hpp>
#include <ctrlkit/models/additive_disturbance.hpp>
#include <ctrlkit/models/biped5.hpp>
#include <ctrlkit/models/first_order.hpp>

namespace example::biped {

using Nominal =
    ctrlkit::models::FirstOrder<ctrlkit::models::Biped5, ctrlkit::models::StateLayout::interleaved>;
using Plant = ctrlkit::models::AdditiveDisturbance<Nominal, 1>;
using Reference = ctrlkit::control::ConstantReference<5>;
using Controller = ctrlkit::control::FeedbackLinearization<2, Nominal, Reference>;

/// The paper's gains (88) and the size of its disturbance direction q_noise_1 (50).
constexpr double alpha1 = 1000, alpha2 = 1000, disturbance_gain = 0.1;

/// e(t) of e'' + a e' + b e = c sin t, e(0) = e0, e'(0) = 0 (overdamped: a^2 > 4 b). With model = plant
/// every joint error of the paper's loop obeys this with a = alpha2/eps, b = alpha1/eps^2 and c = 0.1 for
/// joint 1 (the disturbance), 0 for the others.
inline double exact_error(double t, double e0, double a, double b, double c) {
  // particular solution P sin t + R cos t: (b - 1) P - a R = c, a P + (b - 1) R = 0
  const double det = (b - 1) * (b - 1) + a * a;
  const double P = c * (b - 1) / det, R = -c * a / det;
  const double disc = std::sqrt(a * a - 4 * b);
  const double l1 = (-a + disc) / 2, l2 = (-a - disc) / 2;
  // C1 + C2 = e0 - R, l1 C1 + l2 C2 = -P
  const double C1 = (-P - l2 * (e0 - R)) / (l1 - l2), C2 = (e0 - R) - C1;
  return P * std::sin(t) + R * std::cos(t) + C1 * std::exp(l1 * t) + C2 * std::exp(l2 * t);
}

}  // namespace example::biped
