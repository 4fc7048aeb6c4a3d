// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// What every ctrlkit example shares: a small command-line parser (--help, typed options, clear errors
// for bad ones), a JSON object writer for --json, CSV output and gnuplot rendering. Not library API.

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <spawn.h>
#include <sys/wait.h>

extern char** environ;  // POSIX: the environment passed on to spawned programs

namespace example {

/// Command-line options: `--name value` or `--name=value`, and flags `--name`.
class Cli {
 public:
  Cli(std::string program, std::string summary)
      : program_(std::move(program)), summary_(std::move(summary)) {}

  /// A flag (no value).
  void flag(const std::string& name, const std::string& help, bool& target) {
    options_.push_back({name, "", help,
                        [&target](const std::string&) {
                          target = true;
                          return true;
                        },
                        false});
  }
  /// A string option.
  void text(const std::string& name, const std::string& metavar, const std::string& help,
            std::string& target) {
    options_.push_back({name, metavar, help + " (default: " + (target.empty() ? "none" : target) + ")",
                        [&target](const std::string& v) {
                          target = v;
                          return true;
                        },
                        true});
  }
  /// A number option.
  void number(const std::string& name, const std::string& help, double& target) {
    std::ostringstream def;
    def << target;
    options_.push_back({name, "X", help + " (default: " + def.str() + ")",
                        [&target](const std::string& v) {
                          char* end = nullptr;
                          const double x = std::strtod(v.c_str(), &end);
                          if (end == v.c_str() || *end != '\0' || !std::isfinite(x)) return false;
                          target = x;
                          return true;
                        },
                        true});
  }

  /// Parses argv. Returns an exit code when the program should stop (0 after --help, 2 on a bad option),
  /// nothing when it should run.
  [[nodiscard]] std::optional<int> parse(int argc, char** argv) {
    for (int i = 1; i < argc; ++i) {
      std::string arg = argv[i];
      if (arg == "--help" || arg == "-h") {
        usage(std::cout);
        return 0;
      }
      std::string value;
      bool has_value = false;
      if (const auto eq = arg.find('='); eq != std::string::npos) {
        value = arg.substr(eq + 1);
        arg = arg.substr(0, eq);
        has_value = true;
      }
      const Option* opt = find(arg);
      if (opt == nullptr) {
        std::cerr << program_ << ": unknown option '" << arg << "' (see --help)\n";
        return 2;
      }
      if (opt->takes_value && !has_value) {
        if (i + 1 >= argc) {
          std::cerr << program_ << ": option '" << arg << "' needs a value (see --help)\n";
          return 2;
        }
        value = argv[++i];
      } else if (!opt->takes_value && has_value) {
        std::cerr << program_ << ": option '" << arg << "' takes no value\n";
        return 2;
      }
      if (!opt->apply(value)) {
        std::cerr << program_ << ": bad value '" << value << "' for option '" << arg << "' (see --help)\n";
        return 2;
      }
    }
    return std::nullopt;
  }

  /// Prints the usage text.
  void usage(std::ostream& os) const {
    os << "usage: " << program_ << " [options]\n\n" << summary_ << "\n\noptions:\n";
    for (const auto& o : options_) {
      std::string lhs = "  " + o.name + (o.takes_value ? " " + o.metavar : "");
      os << std::left << std::setw(26) << lhs << " " << o.help << "\n";
    }
    os << std::left << std::setw(26) << "  --help"
       << " "
       << "show this text and exit\n";
  }

 private:
  struct Option {
    std::string name, metavar, help;
    std::function<bool(const std::string&)> apply;
    bool takes_value;
  };
  const Option* find(const std::string& name) const {
    for (const auto& o : options_)
      if (o.name == name) return &o;
    return nullptr;
  }
  std::string program_, summary_;
  std::vector<Option> options_;
};

/// Splits "0.1,0.2" into numbers; empty optional on a malformed entry.
inline std::optional<std::vector<double>> parse_list(const std::string& text) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(x)) return std::nullopt;
    out.push_back(x);
  }
  if (out.empty()) return std::nullopt;
  return out;
}

/// A JSON value built incrementally (objects keep insertion order).
class Json {
 public:
  Json() = default;
  Json(double x) : text_(number(x)) {}             // NOLINT: implicit by design
  Json(int x) : text_(std::to_string(x)) {}        // NOLINT
  Json(long x) : text_(std::to_string(x)) {}       // NOLINT
  Json(bool b) : text_(b ? "true" : "false") {}    // NOLINT
  Json(const char* s) : text_(quote(s)) {}         // NOLINT
  Json(const std::string& s) : text_(quote(s)) {}  // NOLINT
  Json(const std::vector<double>& v) {             // NOLINT
    text_ = "[";
    for (std::size_t i = 0; i < v.size(); ++i) text_ += (i ? ", " : "") + number(v[i]);
    text_ += "]";
  }

  /// An empty object.
  static Json object() {
    Json j;
    j.is_object_ = true;
    return j;
  }
  /// An array of values.
  static Json array(const std::vector<Json>& items) {
    Json j;
    j.text_ = "[";
    for (std::size_t i = 0; i < items.size(); ++i) j.text_ += (i ? ", " : "") + items[i].str();
    j.text_ += "]";
    return j;
  }
  /// Adds a member to an object.
  Json& set(const std::string& key, const Json& value) {
    members_.emplace_back(key, value.str());
    return *this;
  }
  /// The serialised value.
  [[nodiscard]] std::string str() const {
    if (!is_object_) return text_.empty() ? "null" : text_;
    std::string s = "{";
    for (std::size_t i = 0; i < members_.size(); ++i)
      s += (i ? ", " : "") + quote(members_[i].first) + ": " + members_[i].second;
    return s + "}";
  }

 private:
  static std::string number(double x) {
    if (!std::isfinite(x)) return "null";
    std::ostringstream os;
    os << std::setprecision(std::numeric_limits<double>::max_digits10) << x;
    return os.str();
  }
  static std::string quote(const std::string& s) {
    std::string q = "\"";
    for (char c : s) {
      if (c == '"' || c == '\\') q += '\\';
      if (c == '\n') {
        q += "\\n";
        continue;
      }
      q += c;
    }
    return q + "\"";
  }
  std::string text_;
  bool is_object_ = false;
  std::vector<std::pair<std::string, std::string>> members_;
};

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

/// Runs `argv[0]` (searched on the PATH) with the arguments `argv`, without a shell: every argument
/// reaches the program as it is, whatever characters it holds. Waits for it.
/// \return its exit status (128 + signal if it was killed), or nullopt if it could not be started.
inline std::optional<int> run_program(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, args[0], nullptr, nullptr, args.data(), environ) != 0) return std::nullopt;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return std::nullopt;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

/// `value` as a gnuplot string literal: single quotes, with a quote inside written twice, so that a
/// file name can never end the string and run gnuplot commands. A newline cannot be written inside
/// such a literal: nullopt then.
inline std::optional<std::string> gnuplot_string(const std::string& value) {
  if (value.find('\n') != std::string::npos) return std::nullopt;
  std::string quoted = "'";
  for (char c : value) quoted += c == '\'' ? std::string("''") : std::string(1, c);
  return quoted + "'";
}

/// Renders `script` (a gnuplot file of the repository) with the given string variables (`-e`
/// definitions; `outfile` is set to `png`). gnuplot runs without a shell. Prints what it made, or why
/// it made nothing; returns false only if gnuplot ran and failed.
inline bool render(const std::filesystem::path& script, std::map<std::string, std::string> vars,
                   const std::filesystem::path& png, std::ostream& log) {
  vars["outfile"] = png.string();
  std::string defs;
  for (const auto& [k, v] : vars) {
    const std::optional<std::string> literal = gnuplot_string(v);
    if (!literal) {
      log << "plot skipped: " << k << " holds a newline, which gnuplot cannot take as a string\n";
      return true;
    }
    defs += k + "=" + *literal + ";";
  }
  const std::optional<int> rc = run_program({"gnuplot", "-e", defs, script.string()});
  if (!rc) {
    log << "plot skipped: gnuplot not found (Debian: apt-get install gnuplot-nox)\n";
    return true;
  }
  if (*rc != 0) {
    log << "plot failed: gnuplot exited with status " << *rc << " on " << script.string() << "\n";
    return false;
  }
  log << "plot: " << png.string() << "\n";
  return true;
}

}  // namespace example
