// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// ctrlkit's exceptions and the precondition / invariant macros.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

namespace ctrlkit {

/// Thrown when a caller breaks a documented precondition (bad size, non-finite data, bad option).
/// The message names the function, what was expected and what came.
class invalid_argument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Thrown only where a status cannot be returned (constructors, CVODE set-up failures).
class numerical_error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {

/// Concatenates the streamable arguments into one string. By value, so that string literals decay to
/// `const char*`: by reference, each literal length would be another instantiation (it runs only on
/// the error path, where the copies cost nothing that matters).
template <class... Parts>
[[nodiscard]] std::string concat(Parts... parts) {
  std::ostringstream os;
  (os << ... << parts);
  return os.str();
}

/// The error path of `CTRLKIT_REQUIRE_FINITE`: finds the first non-finite entry of `m` (row by row, so
/// for samples stored as rows it is the earliest bad sample) and throws
/// `"<func>: <what...>: expected finite entries, got <value> at (i, j)"`.
template <class Matrix, class Func, class... What>
[[noreturn]] void throw_non_finite(const Matrix& m, Func func, What... what) {
  for (decltype(m.rows()) i = 0; i < m.rows(); ++i)
    for (decltype(m.cols()) j = 0; j < m.cols(); ++j)
      if (!std::isfinite(m(i, j)))
        throw ::ctrlkit::invalid_argument(concat(func, ": ", what..., ": expected finite entries, got ",
                                                 m(i, j), " at (", i, ", ", j, ")"));
  throw ::ctrlkit::invalid_argument(concat(func, ": ", what..., ": expected finite entries"));
}

/// True when every entry of the Eigen matrix, array or expression `m` is finite. For doubles in memory
/// (matrices, blocks, maps, refs: what has `data()`), the sum of `m - m` (zero for finite entries, NaN
/// otherwise), a vectorised reduction: Eigen's `allFinite` tests entry by entry (25-35 us against 3 us on a
/// 240 x 240 matrix). An expression keeps `allFinite`, which evaluates each coefficient once. Like
/// `allFinite`, meaningless under -ffast-math.
template <class Matrix>
bool all_finite(const Matrix& m) {
  if constexpr (std::is_same_v<typename Matrix::Scalar, double> && requires { m.data(); })
    return (m.array() - m.array()).sum() == 0.0;
  else
    return m.allFinite();
}

/// Throws `ctrlkit::invalid_argument` (see `throw_non_finite`) unless every entry of the Eigen matrix,
/// array or expression `m` is finite (`all_finite`). A template: compiled only where called, one
/// instantiation per argument type; the entry-by-entry search runs only on the error path.
template <class Matrix, class Func, class... What>
void require_finite(const Matrix& m, Func func, What... what) {
  if (all_finite(m)) [[likely]]
    return;
  throw_non_finite(m, func, what...);
}

[[noreturn]] inline void assert_fail(const char* cond, const char* msg, const char* file, int line) {
  std::fprintf(stderr, "ctrlkit: internal assertion '%s' failed at %s:%d: %s\n", cond, file, line, msg);
  std::abort();
}

}  // namespace detail
}  // namespace ctrlkit

/// Debug-only check of an internal invariant; aborts with a message. Define `CTRLKIT_ASSERT`
/// before including ctrlkit to replace it.
#ifndef CTRLKIT_ASSERT
#ifdef NDEBUG
#define CTRLKIT_ASSERT(cond, msg) ((void)0)
#else
#define CTRLKIT_ASSERT(cond, msg) \
  ((cond) ? (void)0 : ::ctrlkit::detail::assert_fail(#cond, msg, __FILE__, __LINE__))
#endif
#endif

/// Always-on precondition check: throws `ctrlkit::invalid_argument` whose message is
/// `"<func>: "` followed by the remaining streamable arguments.
#define CTRLKIT_REQUIRE(cond, func, ...)                                                                \
  do {                                                                                                  \
    if (!(cond)) throw ::ctrlkit::invalid_argument(::ctrlkit::detail::concat(func, ": ", __VA_ARGS__)); \
  } while (false)

/// Always-on size check: `"<func>: <what>: expected RxC, got rxc"`.
#define CTRLKIT_REQUIRE_SIZE(mat, expected_rows, expected_cols, func, what)                                 \
  do {                                                                                                      \
    if ((mat).rows() != (expected_rows) || (mat).cols() != (expected_cols))                                 \
      throw ::ctrlkit::invalid_argument(                                                                    \
          ::ctrlkit::detail::concat(func, ": ", what, ": expected ", (expected_rows), "x", (expected_cols), \
                                    ", got ", (mat).rows(), "x", (mat).cols()));                            \
  } while (false)

/// Always-on finiteness check of an Eigen matrix, array or expression `mat` (evaluated once):
/// `"<func>: <what>: expected finite entries, got <value> at (i, j)"`, naming the first non-finite
/// entry in row-major order. `what` is one or more streamable parts (e.g. `"gains[", i, "]"`).
#define CTRLKIT_REQUIRE_FINITE(mat, func, ...) ::ctrlkit::detail::require_finite((mat), func, __VA_ARGS__)
