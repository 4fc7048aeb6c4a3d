// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The command line of every ctrlkit example (docs/examples.md): CLI11 underneath, ctrlkit's contract
// on top. Each example gets --help, --json, --out DIR and --no-plot; its own options convert their
// values strictly (std::from_chars, the whole text, finite, inside the stated range) and a bad option
// or value ends the program with exit status 2 and one line that names the option and what it expects.
// CLI11 is used only in cli.cpp, compiled once into the ctrlkit_example_toolkit library, so an
// example does not compile it again. Not library API: examples and tests only.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <concepts>
#include <exception>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <ctrlkit/core/assert.hpp>

namespace CLI {
class App;
}  // namespace CLI

namespace example {

/// Exit statuses shared by every example: success, a failed sanity check or computation, and a bad
/// option, value, input file or output folder.
inline constexpr int exit_ok = 0, exit_check_failed = 1, exit_usage = 2;
/// Exit status of an example that cannot run here because third-party data it needs is absent (the
/// DaISy records under CTRLKIT_DATA_DIR): it prints "skipped: ..." and writes nothing. 77 is the
/// "skipped" status of Automake's test driver; CTest is told with SKIP_RETURN_CODE.
inline constexpr int exit_skipped = 77;

/// A closed interval [min, max] for an option's value (either end may be infinite).
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;  ///< the value must exceed min (not equal it)

  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false}; }
  static Range at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), false}; }
  static Range between(double lo, double hi) { return {lo, hi, false}; }

  [[nodiscard]] bool contains(double x) const { return (min_open ? x > min : x >= min) && x <= max; }
  [[nodiscard]] std::string describe() const {
    const bool lo = std::isfinite(min), hi = std::isfinite(max);
    if (lo && hi) return fmt::format("in {}{}, {}]", min_open ? "(" : "[", min, max);
    if (lo) return fmt::format("{} {}", min_open ? ">" : ">=", min);
    if (hi) return fmt::format("<= {}", max);
    return "finite";
  }
};

namespace detail {

/// `text` as a finite double, all of it; nullopt otherwise (also on overflow).
inline std::optional<double> parse_double(std::string_view text) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double x = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || !std::isfinite(x))
    return std::nullopt;
  return x;
}

/// `text` as an integer of type I, all of it, without overflow; nullopt otherwise.
template <std::integral I>
std::optional<I> parse_integer(std::string_view text) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  I x = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return x;
}

}  // namespace detail

/// A bad input or output choice of the user (a file that cannot be read, a folder that cannot be
/// written): the example stops with exit status 2 and this message.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One example's command line: its options, plus the contract's --json, --out DIR and --no-plot.
class App {
 public:
  /// Marks an App without the contract's options (for the earlier `Cli` interface).
  struct Bare {};

  /// \param program the example's name (also the prefix of every message).
  /// \param summary one paragraph shown by --help.
  /// \param default_out the folder --out defaults to.
  App(std::string program, std::string summary, std::string default_out = ".");
  /// Only --help; the caller adds every other option.
  App(std::string program, std::string summary, Bare);
  ~App();
  App(const App&) = delete;
  App& operator=(const App&) = delete;

  /// A real-valued option: finite and inside `range`.
  App& number(const std::string& name, double& target, const std::string& help, Range range = {}) {
    add(name, "X", help, fmt::format("{}", target), [&target, range](std::string_view text) {
      const auto x = detail::parse_double(text);
      if (!x) return std::string("expected a finite number");
      if (!range.contains(*x)) return "expected a number " + range.describe();
      target = *x;
      return std::string();
    });
    return *this;
  }

  /// A real-valued option without a fixed default (`target` empty: the example picks the value, e.g.
  /// per model); --help shows no default, so `help` should say what an unset option means.
  App& number(const std::string& name, std::optional<double>& target, const std::string& help,
              Range range = {}) {
    add(name, "X", help, target ? fmt::format("{}", *target) : std::string(),
        [&target, range](std::string_view text) {
          const auto x = detail::parse_double(text);
          if (!x) return std::string("expected a finite number");
          if (!range.contains(*x)) return "expected a number " + range.describe();
          target = *x;
          return std::string();
        });
    return *this;
  }

  /// An integer option inside [lo, hi]; a value out of the type's range or with a fraction is refused.
  template <std::integral I>
  App& integer(const std::string& name, I& target, const std::string& help,
               I lo = std::numeric_limits<I>::min(), I hi = std::numeric_limits<I>::max()) {
    add(name, "N", help, fmt::format("{}", target), [&target, lo, hi](std::string_view text) {
      const auto x = detail::parse_integer<I>(text);
      if (!x || *x < lo || *x > hi) return fmt::format("expected an integer in [{}, {}]", lo, hi);
      target = *x;
      return std::string();
    });
    return *this;
  }

  /// An integer option inside [lo, hi] without a fixed default (see the optional number()).
  template <std::integral I>
  App& integer(const std::string& name, std::optional<I>& target, const std::string& help,
               I lo = std::numeric_limits<I>::min(), I hi = std::numeric_limits<I>::max()) {
    add(name, "N", help, target ? fmt::format("{}", *target) : std::string(),
        [&target, lo, hi](std::string_view text) {
          const auto x = detail::parse_integer<I>(text);
          if (!x || *x < lo || *x > hi) return fmt::format("expected an integer in [{}, {}]", lo, hi);
          target = *x;
          return std::string();
        });
    return *this;
  }

  /// A comma-separated list of finite numbers inside `range` (at least one).
  App& numbers(const std::string& name, std::vector<double>& target, const std::string& help,
               Range range = {}) {
    add(name, "LIST", help, fmt::format("{}", fmt::join(target, ",")),
        [&target, range](std::string_view text) {
          std::vector<double> values;
          for (std::size_t start = 0;;) {
            const std::size_t comma = text.find(',', start);
            const auto x = detail::parse_double(text.substr(start, comma - start));
            if (!x || !range.contains(*x))
              return "expected a comma-separated list of numbers " + range.describe();
            values.push_back(*x);
            if (comma == std::string_view::npos) break;
            start = comma + 1;
          }
          target = std::move(values);
          return std::string();
        });
    return *this;
  }

  /// A text option; `allowed`, when not empty, lists the only values accepted.
  App& text(const std::string& name, const std::string& metavar, std::string& target, const std::string& help,
            std::vector<std::string> allowed = {}) {
    add(name, metavar, help, target, [&target, allowed](std::string_view text) {
      if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), text) == allowed.end())
        return fmt::format("expected one of {}", fmt::join(allowed, ", "));
      target = std::string(text);
      return std::string();
    });
    return *this;
  }

  /// A flag (no value).
  App& flag(const std::string& name, bool& target, const std::string& help);

  /// Parses the command line. Returns the exit status when the program should stop now (0 after
  /// --help, 2 after a bad option or value, with its message on stderr), nothing when it should run.
  [[nodiscard]] std::optional<int> parse(int argc, const char* const* argv);

  [[nodiscard]] const std::string& program() const { return program_; }
  [[nodiscard]] bool json() const { return json_; }
  [[nodiscard]] bool plot() const { return !no_plot_; }
  [[nodiscard]] std::filesystem::path out_dir() const { return out_; }
  /// Where progress messages go: stderr under --json (stdout holds only the JSON object), else stdout.
  [[nodiscard]] std::ostream& log() const { return json_ ? std::cerr : std::cout; }
  /// The --help text.
  [[nodiscard]] std::string help() const;
  /// The CLI11 application, for what this class does not wrap (include <CLI/CLI.hpp> to use it).
  [[nodiscard]] CLI::App& cli() { return *app_; }

 private:
  // Registers an option whose value `convert` checks and stores; it returns "" or what was expected.
  void add(const std::string& name, const std::string& metavar, const std::string& help,
           const std::string& shown_default, std::function<std::string(std::string_view)> convert);

  std::string program_;
  std::unique_ptr<CLI::App> app_;
  std::string out_;
  bool json_ = false, no_plot_ = false;
};

/// Runs an example's body and turns what it throws into the contract's exit statuses: a bad input
/// (ctrlkit::invalid_argument, e.g. from a file reader) or output folder (std::filesystem errors,
/// OutputError) gives 2, anything else 1; each with one line on stderr naming the program.
template <class Body>
int guarded_main(const std::string& program, Body&& body) {
  try {
    return std::forward<Body>(body)();
  } catch (const UsageError& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return exit_usage;
  } catch (const ctrlkit::invalid_argument& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return exit_usage;
  } catch (const std::filesystem::filesystem_error& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return exit_usage;
  } catch (const std::ios_base::failure& e) {
    std::cerr << program << ": output failed: " << e.what() << "\n";
    return exit_usage;
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return exit_check_failed;
  }
}

}  // namespace example
