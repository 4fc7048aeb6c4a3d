// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// gnuplot for the ctrlkit examples (docs/examples.md). The scripts are embedded in the programs (so a
// copied or installed example needs no source tree), gnuplot is started without a shell (posix_spawnp,
// an argument vector, the script on its standard input), file names reach it only as quoted gnuplot
// strings, it runs after the CSV files are flushed, closed and renamed, and the PNG it writes appears
// whole or not at all. Not library API.

#include <cerrno>
#include <csignal>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "common/output.hpp"

extern char** environ;  // POSIX: the environment passed on to spawned programs

namespace example {

/// Runs `argv[0]` (searched on the PATH) with the arguments `argv`, without a shell: every argument
/// reaches the program as it is, whatever characters it holds. `input`, when given, is written to its
/// standard input (then closed). Waits for it.
/// \return its exit status (128 + signal if it was killed), or nullopt if it could not be started.
inline std::optional<int> run_program(const std::vector<std::string>& argv,
                                      const std::optional<std::string_view>& input) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  int fds[2] = {-1, -1};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (input) {
    if (::pipe2(fds, O_CLOEXEC) != 0) return std::nullopt;
    posix_spawn_file_actions_adddup2(&actions, fds[0], 0);  // dup2 clears O_CLOEXEC on stdin
  }
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (input) ::close(fds[0]);
  if (spawned != 0) {
    if (input) ::close(fds[1]);
    return std::nullopt;
  }
  if (input) {
    // A program that exits before reading all of its input must not kill this one with SIGPIPE.
    struct sigaction ignore = {}, previous = {};
    ignore.sa_handler = SIG_IGN;
    sigaction(SIGPIPE, &ignore, &previous);
    std::string_view rest = *input;
    while (!rest.empty()) {
      const ssize_t n = ::write(fds[1], rest.data(), rest.size());
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      rest.remove_prefix(static_cast<std::size_t>(n));
    }
    ::close(fds[1]);
    sigaction(SIGPIPE, &previous, nullptr);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return std::nullopt;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

/// `value` as a gnuplot string literal: single quotes, with a quote inside written twice, so that a
/// file name can never end the string and run gnuplot commands. A newline cannot be written inside
/// such a literal: nullopt then.
inline std::optional<std::string> gnuplot_string(std::string_view value) {
  if (value.find('\n') != std::string_view::npos || value.find('\r') != std::string_view::npos)
    return std::nullopt;
  std::string quoted = "'";
  for (char c : value) quoted += c == '\'' ? std::string("''") : std::string(1, c);
  return quoted + "'";
}

/// What became of a plot.
enum class PlotOutcome {
  written,  ///< the PNG is there
  skipped,  ///< not drawn, for a reason the user can act on (no gnuplot, a name gnuplot cannot take)
  failed    ///< gnuplot ran and failed: a bug in the script or data
};

/// Renders the gnuplot `script` into `dir` / `png`. `vars` become gnuplot string variables set before
/// the script runs (the caller passes data file paths there); `outfile` is set to a temporary name
/// that is renamed to `png` once gnuplot succeeded. Call it after the CSV files are written (OutputDir
/// and Csv close and rename them before returning). Prints what it made, or why it made nothing.
inline PlotOutcome plot(const OutputDir& dir, std::string_view script,
                        std::map<std::string, std::string> vars, std::string_view png, std::ostream& log) {
  const std::filesystem::path tmp = dir.temporary(png), final_path = dir.file(png);
  vars["outfile"] = tmp.string();
  std::string program;
  for (const auto& [name, value] : vars) {
    const std::optional<std::string> literal = gnuplot_string(value);
    if (!literal) {
      log << "plot skipped: " << name << " holds a line break, which gnuplot cannot take in a string\n";
      return PlotOutcome::skipped;
    }
    program += name + " = " + *literal + "\n";
  }
  program += script;
  program += "\nset output\n";  // gnuplot closes the PNG before it exits
  const std::optional<int> rc = run_program({"gnuplot"}, program);
  std::error_code ec;
  if (!rc) {
    log << "plot skipped: gnuplot not found (Debian: apt-get install gnuplot-nox)\n";
    return PlotOutcome::skipped;
  }
  if (*rc != 0 || !std::filesystem::is_regular_file(tmp, ec)) {
    std::filesystem::remove(tmp, ec);
    log << "plot failed: gnuplot exited with status " << *rc << " drawing " << final_path.string() << "\n";
    return PlotOutcome::failed;
  }
  dir.commit(tmp, final_path);
  log << "plot: " << final_path.string() << "\n";
  return PlotOutcome::written;
}

}  // namespace example
