// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Internal to ctrlkit/models/biped5.hpp: the trigonometric terms of the closed-form biped.

#include <Eigen/Core>

#include <ctrlkit/autodiff/dual.hpp>
#include <ctrlkit/autodiff/taylor.hpp>
#include <ctrlkit/core/types.hpp>

namespace ctrlkit::detail {
/// sin/cos of the link angles and of the eight angle combinations the closed form uses, by the
/// addition theorems (five sin/cos pairs instead of thirteen).
template <class S>
struct Biped5Trig {
  S s[5], c[5];
  S c12, s12, c13, s13, c23, s23, c14, s14, c15, s15, c24, s24, c25, s25, c45, s45;
  explicit Biped5Trig(const Vector<S, 5>& q) {
    for (int i = 0; i < 5; ++i) ad::detail::sin_cos(q(i), s[i], c[i]);  // one fused pair per angle
    // differences θi − θj for the pairs within {1, 2, 3} and (4, 5); sums θi + θj across the hip
    c12 = c[0] * c[1] + s[0] * s[1], s12 = s[0] * c[1] - c[0] * s[1];
    c13 = c[0] * c[2] + s[0] * s[2], s13 = s[0] * c[2] - c[0] * s[2];
    c23 = c[1] * c[2] + s[1] * s[2], s23 = s[1] * c[2] - c[1] * s[2];
    c45 = c[3] * c[4] + s[3] * s[4], s45 = s[3] * c[4] - c[3] * s[4];
    c14 = c[0] * c[3] - s[0] * s[3], s14 = s[0] * c[3] + c[0] * s[3];
    c15 = c[0] * c[4] - s[0] * s[4], s15 = s[0] * c[4] + c[0] * s[4];
    c24 = c[1] * c[3] - s[1] * s[3], s24 = s[1] * c[3] + c[1] * s[3];
    c25 = c[1] * c[4] - s[1] * s[4], s25 = s[1] * c[4] + c[1] * s[4];
  }
};
}  // namespace ctrlkit::detail
