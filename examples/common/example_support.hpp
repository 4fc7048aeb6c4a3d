// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The first interface of the examples' toolkit, kept for the programs written against it: a command
// line (`Cli`), a JSON object writer (`Json`), `render` for a gnuplot script file, timing. It is now
// built on the toolkit of cli.hpp, output.hpp and plot.hpp (CLI11, nlohmann/json, fmt), which new
// code uses directly (docs/examples.md). Not library API.

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "common/cli.hpp"
#include "common/output.hpp"
#include "common/plot.hpp"

namespace example {

/// Command-line options: `--name value` or `--name=value`, and flags `--name` (App underneath, without
/// the contract's own options: numbers must be finite and are read whole).
class Cli {
 public:
  Cli(std::string program, std::string summary) : app_(std::move(program), std::move(summary), App::Bare{}) {}

  /// A flag (no value).
  void flag(const std::string& name, const std::string& help, bool& target) { app_.flag(name, target, help); }
  /// A string option.
  void text(const std::string& name, const std::string& metavar, const std::string& help,
            std::string& target) {
    app_.text(name, metavar, target, help);
  }
  /// A number option (finite).
  void number(const std::string& name, const std::string& help, double& target) {
    app_.number(name, target, help);
  }

  /// Parses argv. Returns an exit code when the program should stop (0 after --help, 2 on a bad option),
  /// nothing when it should run.
  [[nodiscard]] std::optional<int> parse(int argc, char** argv) { return app_.parse(argc, argv); }

  /// Prints the usage text.
  void usage(std::ostream& os) const { os << app_.help(); }

 private:
  App app_;
};

/// Splits "0.1,0.2" into finite numbers; empty optional on a malformed entry.
inline std::optional<std::vector<double>> parse_list(const std::string& text) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto x = detail::parse_double(item);
    if (!x) return std::nullopt;
    out.push_back(*x);
  }
  if (out.empty() || (!text.empty() && text.back() == ',')) return std::nullopt;
  return out;
}

/// Wall-clock seconds of `f()`, the median of `repeats` runs.
template <class F>
double median_seconds(int repeats, F&& f) {
  std::vector<double> s;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(s.begin(), s.end());
  return s[s.size() / 2];
}

/// Runs `argv[0]` (searched on the PATH) with the arguments `argv`, without a shell. Waits for it.
/// \return its exit status (128 + signal if it was killed), or nullopt if it could not be started.
inline std::optional<int> run_program(const std::vector<std::string>& argv) {
  return run_program(argv, std::nullopt);
}

/// Renders the gnuplot file `script` with the given string variables (`outfile` is set to a temporary
/// name renamed to `png` once gnuplot succeeded). gnuplot runs without a shell. Prints what it made,
/// or why it made nothing; returns false only if gnuplot ran and failed (or the script is missing).
inline bool render(const std::filesystem::path& script, std::map<std::string, std::string> vars,
                   const std::filesystem::path& png, std::ostream& log) {
  std::ifstream in(script);
  if (!in) {
    log << "plot failed: cannot read the gnuplot script " << script.string() << "\n";
    return false;
  }
  std::stringstream text;
  text << in.rdbuf();
  const OutputDir dir(png.has_parent_path() ? png.parent_path() : std::filesystem::path("."));
  return plot(dir, text.str(), std::move(vars), png.filename().string(), log) != PlotOutcome::failed;
}

}  // namespace example
