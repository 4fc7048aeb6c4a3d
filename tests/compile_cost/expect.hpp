// The one check of a compile-cost program against its independent reference. A program that fails it
// exits with 1, and tests/compile_cost/check.sh then fails (also with --report-only): a program that is
// cheap to compile but wrong never passes.
#pragma once

#include <cstdio>

namespace compile_cost {

/// Prints the check and returns the program's exit status: 0 if `error <= tolerance` (NaN fails).
inline int expect_within(const char* what, double error, double tolerance) {
  const bool ok = error <= tolerance;
  std::printf("%s: error %.1e, tolerance %.0e: %s\n", what, error, tolerance, ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}

/// Prints why the call failed and returns the failing exit status.
inline int failed(const char* what, const char* why) {
  std::printf("%s: FAILED: %s\n", what, why);
  return 1;
}

}  // namespace compile_cost
