// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The `main` of every ctrlkit benchmark: like BENCHMARK_MAIN, but the program exits non-zero when any
// benchmark reported an error (each checks its result with `SkipWithError` before timing counts), so a
// benchmark of wrong code fails instead of printing a fast time.

#include <vector>

#include <benchmark/benchmark.h>

namespace ctrlkit::bench {

/// Console output as usual, remembering whether any run carried an error.
class FailOnErrorReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) failed_ = failed_ || r.error_occurred;
    ConsoleReporter::ReportRuns(runs);
  }
  [[nodiscard]] bool failed() const { return failed_; }

 private:
  bool failed_ = false;
};

/// Runs the benchmarks selected on the command line; 1 if any reported an error.
inline int run(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  FailOnErrorReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return reporter.failed() ? 1 : 0;
}

}  // namespace ctrlkit::bench
