// The one assertion of a compile-cost program against its independent reference. A program that fails
// it prints FAILED and exits with 1, which fails its test compile_cost.<program> (by exit status and by
// FAIL_REGULAR_EXPRESSION) and tests/compile_cost/check.sh: a program that is cheap to compile but
// wrong never passes. Not <cassert>: the programs compile at -O2, where a user may define NDEBUG.
#pragma once

#include <cstdio>

namespace compile_cost {

/// Prints the check and returns the program's exit status: 0 if `error <= tolerance` (NaN fails).
inline int assert_within(const char* what, double error, double tolerance) {
  const bool ok = error <= tolerance;
  std::printf("%s: error %.1e, tolerance %.0e: %s\n", what, error, tolerance, ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}

/// Prints why the call failed and returns the failing exit status.
inline int assert_fail(const char* what, const char* why) {
  std::printf("%s: FAILED: %s\n", what, why);
  return 1;
}

}  // namespace compile_cost
