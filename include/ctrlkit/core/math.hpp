// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// The standard math functions, gathered so that generic code can write `using namespace ctrlkit::math;`
/// at function scope and then call `sin(x)` unqualified: `double` finds `std::sin`, and AD scalars
/// find their own overloads by argument-dependent lookup. Never call `std::sin(x)` on an `S`.

#include <cmath>

#include <Eigen/Core>

namespace ctrlkit::math {

using std::abs;
using std::atan;
using std::atan2;
using std::cos;
using std::exp;
using std::log;
using std::pow;
using std::sin;
using std::sqrt;
using std::tan;
using std::tanh;
using std::asin;
using std::acos;
using std::sinh;
using std::cosh;
using std::isfinite;

}  // namespace ctrlkit::math
