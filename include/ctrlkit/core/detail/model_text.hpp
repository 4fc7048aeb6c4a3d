// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// The line reader and number writer shared by ctrlkit's versioned model files (`lti/model_io.hpp`,
/// `identification/sindy/model_io.hpp`): significant lines split into tokens, strict `std::from_chars`
/// numbers and counts, shortest round-trip `std::to_chars` output, and messages that name the function,
/// the source and the line.

#include <array>
#include <charconv>
#include <cstddef>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/detail/text_lines.hpp>

namespace ctrlkit::detail {

/// Appends `v` in the shortest form that reads back to the same double (`inf`, `-inf`, `nan` for
/// non-finite values; a NaN's payload and sign are not kept).
inline void append_shortest(std::string& out, double v) {
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  out.append(buf.data(), r.ptr);
}

/// The lines of a model file with their 1-based numbers, skipping blank lines and `#` comments;
/// every failure throws `ctrlkit::invalid_argument` `"<fn>: '<source>' line <L>: <why>"`.
class ModelTextReader {
 public:
  ModelTextReader(std::string_view text, std::string_view source, const char* fn)
      : text_(text), source_(source), fn_(fn) {}

  /// The next significant line split into whitespace-separated tokens; false at the end of the text.
  bool next(std::vector<std::string_view>& tokens) {
    tokens.clear();
    std::string_view line;
    while (lines_.next(line)) {
      if (blank_or_comment(line, "#")) continue;
      std::size_t i = 0;
      while (i < line.size()) {
        while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
        if (i == line.size()) break;
        const std::size_t b = i;
        while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
        tokens.push_back(line.substr(b, i - b));
      }
      return true;
    }
    return false;
  }

  /// The next significant line, which must exist (`what` says what was expected at the end).
  void expect_line(std::vector<std::string_view>& tokens, std::string_view what) {
    if (!next(tokens)) fail(concat("the file ends early (truncated?): expected ", what));
  }

  /// Throws `ctrlkit::invalid_argument` naming the function, the source, the current line and `why`.
  [[noreturn]] void fail(const std::string& why) const {
    throw invalid_argument(concat(fn_, ": '", source_, "' line ", lines_.number(), ": ", why));
  }

  /// The token as a double (the whole token; `inf`, `-inf`, `nan` accepted, as written by to_chars).
  [[nodiscard]] double number(std::string_view token) const {
    double v = 0.0;
    const char* const end = token.data() + token.size();
    const auto [stop, ec] = std::from_chars(token.data(), end, v);
    if (ec == std::errc::result_out_of_range) fail(concat("'", token, "' is out of double's range"));
    if (ec != std::errc() || stop != end) fail(concat("'", token, "' is not a number"));
    return v;
  }

  /// The token as a non-negative count.
  [[nodiscard]] Eigen::Index count(std::string_view token) const {
    long long v = 0;
    const char* const end = token.data() + token.size();
    const auto [stop, ec] = std::from_chars(token.data(), end, v);
    if (ec != std::errc() || stop != end || v < 0 || v > 100000000)
      fail(concat("'", token, "' is not a count (an integer in 0..1e8)"));
    return static_cast<Eigen::Index>(v);
  }

  /// The token as an integer in [lo, hi]; `what` names it in the message.
  [[nodiscard]] int integer(std::string_view token, int lo, int hi, std::string_view what) const {
    int v = 0;
    const char* const end = token.data() + token.size();
    const auto [stop, ec] = std::from_chars(token.data(), end, v);
    if (ec != std::errc() || stop != end || v < lo || v > hi)
      fail(concat(what, ": expected an integer in ", lo, "..", hi, ", got '", token, "'"));
    return v;
  }

  /// A line `<keyword> <values...>` with exactly `values` values after the keyword.
  void expect_keyword(const std::vector<std::string_view>& tokens, std::string_view keyword,
                      std::size_t values) const {
    expect_keyword_any(tokens, keyword);
    if (tokens.size() != values + 1)
      fail(concat("'", keyword, "': expected ", values, " value(s), got ", tokens.size() - 1));
  }

  /// A line that starts with `keyword` (any number of values after it).
  void expect_keyword_any(const std::vector<std::string_view>& tokens, std::string_view keyword) const {
    if (tokens.empty() || tokens[0] != keyword)
      fail(concat("expected '", keyword, "', got '", tokens.empty() ? "" : tokens[0], "'"));
  }

  /// The next line, which must exist and be `<keyword>` with `values` values (any number if < 0).
  [[nodiscard]] std::vector<std::string_view> keyword_line(std::string_view keyword, int values) {
    std::vector<std::string_view> t;
    expect_line(t, concat("'", keyword, "'"));
    if (values >= 0)
      expect_keyword(t, keyword, static_cast<std::size_t>(values));
    else
      expect_keyword_any(t, keyword);
    return t;
  }

  /// A matrix written by `append_matrix`: a line `<name> rows cols`, then rows lines of cols numbers.
  [[nodiscard]] Eigen::MatrixXd matrix(std::string_view name) {
    std::vector<std::string_view> t;
    expect_line(t, concat("'", name, " rows cols'"));
    expect_keyword(t, name, 2);
    const Eigen::Index rows = count(t[1]), cols = count(t[2]);
    if (cols > 0 &&
        rows > static_cast<Eigen::Index>(text_.size()) / (2 * cols))  // 2 characters per number at least
      fail(concat(name, ": ", rows, "x", cols, " is larger than the file can hold (truncated?)"));
    Eigen::MatrixXd m(rows, cols);
    if (cols == 0) return m;
    for (Eigen::Index i = 0; i < rows; ++i) {
      expect_line(t, concat("row ", i + 1, " of ", rows, " of ", name));
      if (static_cast<Eigen::Index>(t.size()) != cols)
        fail(concat(name, " row ", i + 1, ": expected ", cols, " numbers, got ", t.size()));
      for (Eigen::Index j = 0; j < cols; ++j) m(i, j) = number(t[static_cast<std::size_t>(j)]);
    }
    return m;
  }

  /// The first line: `<magic> <version>` with the supported version; `kind` names the file in the
  /// message for a wrong magic word (the magic word itself when empty).
  void header(std::string_view magic, int version, std::string_view kind = {}) {
    std::vector<std::string_view> t;
    if (!next(t)) fail(concat("the file is empty: expected '", magic, " ", version, "'"));
    if (t.empty() || t[0] != magic)
      fail(concat("expected '", magic, " ", version, "' (not a ", kind.empty() ? magic : kind,
                  " file?), got '", t.empty() ? "" : t[0], "'"));
    if (t.size() != 2) fail(concat("expected '", magic, " <version>'"));
    const Eigen::Index v = count(t[1]);
    if (v != version)
      fail(concat("format version ", v, " is not supported (this ctrlkit reads version ", version, ")"));
  }

  /// The last line: `end`, and nothing after it.
  void footer() {
    std::vector<std::string_view> t;
    expect_line(t, "'end'");
    expect_keyword(t, "end", 0);
    if (next(t)) fail("unexpected content after 'end'");
  }

  [[nodiscard]] std::size_t line() const noexcept { return lines_.number(); }
  [[nodiscard]] std::size_t size() const noexcept { return text_.size(); }

 private:
  std::string_view text_, source_;
  const char* fn_;
  TextLines lines_{text_};
};

/// Appends a matrix as `<name> rows cols` and rows lines of cols numbers (no data lines when empty).
inline void append_matrix(std::string& out, std::string_view name, const Eigen::MatrixXd& m) {
  out.append(name);
  out += ' ';
  out += std::to_string(m.rows());
  out += ' ';
  out += std::to_string(m.cols());
  out += '\n';
  if (m.cols() == 0) return;
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      if (j > 0) out += ' ';
      append_shortest(out, m(i, j));
    }
    out += '\n';
  }
}

/// Reads a whole file for the loaders; \throws ctrlkit::invalid_argument if it cannot be read.
inline std::string read_text_file(const std::string& path, const char* fn) {
  std::ifstream in(path, std::ios::binary);
  CTRLKIT_REQUIRE(in.good(), fn, "cannot open '", path, "' for reading");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Writes `text` to the file `path`; \throws ctrlkit::invalid_argument if it cannot be written.
inline void write_text_file(const std::string& path, const std::string& text, const char* fn) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  CTRLKIT_REQUIRE(out.good(), fn, "cannot open '", path, "' for writing");
  out << text;
  out.flush();
  CTRLKIT_REQUIRE(out.good(), fn, "writing '", path, "' failed");
}

}  // namespace ctrlkit::detail
