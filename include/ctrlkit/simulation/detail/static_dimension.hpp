// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// A run-time state dimension turned into a compile-time one, so a model whose size is known only at
// run time (an identified model) still gets fixed-size Eigen vectors in CVODE's callbacks and in the
// copies around them: no heap allocation per right-hand-side call, and loops the compiler unrolls.

#include <type_traits>
#include <utility>

#include <ctrlkit/core/types.hpp>

namespace ctrlkit::simulation::detail {

// Calls fn(std::integral_constant<int, N>{}) with N = n when 1 <= n <= Max, otherwise with
// N = dynamic. Every N in [1, Max] is instantiated, so keep Max small.
template <int Max, int N = 1, class Fn>
decltype(auto) with_static_dimension(int n, Fn&& fn) {
  static_assert(Max >= 0, "with_static_dimension: Max must be >= 0");
  if constexpr (N > Max) {
    return std::forward<Fn>(fn)(std::integral_constant<int, dynamic>{});
  } else {
    if (n == N) return std::forward<Fn>(fn)(std::integral_constant<int, N>{});
    return with_static_dimension<Max, N + 1>(n, std::forward<Fn>(fn));
  }
}

}  // namespace ctrlkit::simulation::detail
