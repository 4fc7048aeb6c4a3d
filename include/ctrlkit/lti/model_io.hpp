// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Saving and loading a `StateSpaceModel` in a versioned text format whose numbers round-trip exactly
/// (shortest round-trip `std::to_chars`, strict `std::from_chars`). The format is in docs/lti.md,
/// "Saving and loading".

#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/lti/state_space.hpp>

namespace ctrlkit::lti {

/// The format version that `write_state_space` writes and `parse_state_space` reads.
inline constexpr int state_space_format_version = 1;

}  // namespace ctrlkit::lti

namespace ctrlkit::lti::detail {

/// Appends `v` in the shortest form that reads back to the same double (`inf`, `-inf`, `nan` for
/// non-finite values; a NaN's payload and sign are not kept).
inline void append_number(std::string& out, double v) {
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  out.append(buf.data(), r.ptr);
}

/// The lines of a model file with their 1-based numbers, skipping blank lines and `#` comments;
/// every failure names the source and the line.
class ModelTextReader {
 public:
  ModelTextReader(std::string_view text, std::string_view source, const char* fn)
      : text_(text), source_(source), fn_(fn) {}

  /// The next significant line split into whitespace-separated tokens; false at the end of the text.
  bool next(std::vector<std::string_view>& tokens) {
    tokens.clear();
    while (pos_ < text_.size()) {
      std::size_t nl = text_.find('\n', pos_);
      if (nl == std::string_view::npos) nl = text_.size();
      std::string_view line = text_.substr(pos_, nl - pos_);
      pos_ = nl + 1;
      ++line_no_;
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      const std::size_t first = line.find_first_not_of(" \t");
      if (first == std::string_view::npos || line[first] == '#') continue;
      std::size_t i = first;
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
    if (!next(tokens)) fail(ctrlkit::detail::concat("the file ends early (truncated?): expected ", what));
  }

  /// Throws `ctrlkit::invalid_argument` naming the function, the source, the current line and `why`.
  [[noreturn]] void fail(const std::string& why) const {
    throw invalid_argument(ctrlkit::detail::concat(fn_, ": '", source_, "' line ", line_no_, ": ", why));
  }

  /// The token as a double (the whole token; `inf`, `-inf`, `nan` accepted, as written by to_chars).
  double number(std::string_view token) const {
    double v = 0.0;
    const char* const end = token.data() + token.size();
    const auto [stop, ec] = std::from_chars(token.data(), end, v);
    if (ec == std::errc::result_out_of_range)
      fail(ctrlkit::detail::concat("'", token, "' is out of double's range"));
    if (ec != std::errc() || stop != end) fail(ctrlkit::detail::concat("'", token, "' is not a number"));
    return v;
  }

  /// The token as a non-negative count.
  Eigen::Index count(std::string_view token) const {
    long long v = 0;
    const char* const end = token.data() + token.size();
    const auto [stop, ec] = std::from_chars(token.data(), end, v);
    if (ec != std::errc() || stop != end || v < 0 || v > 100000000)
      fail(ctrlkit::detail::concat("'", token, "' is not a count (an integer in 0..1e8)"));
    return static_cast<Eigen::Index>(v);
  }

  /// A line `<keyword> <values...>` with exactly `values` values after the keyword.
  void expect_keyword(const std::vector<std::string_view>& tokens, std::string_view keyword,
                      std::size_t values) const {
    if (tokens.empty() || tokens[0] != keyword)
      fail(ctrlkit::detail::concat("expected '", keyword, "', got '", tokens.empty() ? "" : tokens[0], "'"));
    if (tokens.size() != values + 1)
      fail(ctrlkit::detail::concat("'", keyword, "': expected ", values, " value(s), got ",
                                   tokens.size() - 1));
  }

  /// A matrix written by `write_matrix`: a line `<name> rows cols`, then rows lines of cols numbers.
  Eigen::MatrixXd matrix(std::string_view name) {
    std::vector<std::string_view> t;
    expect_line(t, ctrlkit::detail::concat("'", name, " rows cols'"));
    expect_keyword(t, name, 2);
    const Eigen::Index rows = count(t[1]), cols = count(t[2]);
    if (cols > 0 &&
        rows > static_cast<Eigen::Index>(text_.size()) / (2 * cols))  // 2 characters per number at least
      fail(ctrlkit::detail::concat(name, ": ", rows, "x", cols,
                                   " is larger than the file can hold (truncated?)"));
    Eigen::MatrixXd m(rows, cols);
    if (cols == 0) return m;
    for (Eigen::Index i = 0; i < rows; ++i) {
      expect_line(t, ctrlkit::detail::concat("row ", i + 1, " of ", rows, " of ", name));
      if (static_cast<Eigen::Index>(t.size()) != cols)
        fail(ctrlkit::detail::concat(name, " row ", i + 1, ": expected ", cols, " numbers, got ", t.size()));
      for (Eigen::Index j = 0; j < cols; ++j) m(i, j) = number(t[static_cast<std::size_t>(j)]);
    }
    return m;
  }

  /// The first line: `<magic> <version>` with the supported version.
  void header(std::string_view magic, int version) {
    std::vector<std::string_view> t;
    if (!next(t)) fail(ctrlkit::detail::concat("the file is empty: expected '", magic, " ", version, "'"));
    if (t.empty() || t[0] != magic)
      fail(ctrlkit::detail::concat("expected '", magic, " ", version, "' (not a ", magic, " file?), got '",
                                   t.empty() ? "" : t[0], "'"));
    if (t.size() != 2) fail(ctrlkit::detail::concat("expected '", magic, " <version>'"));
    const Eigen::Index v = count(t[1]);
    if (v != version)
      fail(ctrlkit::detail::concat("format version ", v, " is not supported (this ctrlkit reads version ",
                                   version, ")"));
  }

  /// The last line: `end`, and nothing after it.
  void footer() {
    std::vector<std::string_view> t;
    expect_line(t, "'end'");
    expect_keyword(t, "end", 0);
    if (next(t)) fail("unexpected content after 'end'");
  }

  [[nodiscard]] std::size_t line() const noexcept { return line_no_; }

 private:
  std::string_view text_, source_;
  const char* fn_;
  std::size_t pos_ = 0, line_no_ = 0;
};

/// Appends a matrix as `<name> rows cols` and rows lines of cols numbers (no data lines when empty).
inline void write_matrix(std::string& out, std::string_view name, const Eigen::MatrixXd& m) {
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
      append_number(out, m(i, j));
    }
    out += '\n';
  }
}

/// Reads a whole file for the loaders; \throws ctrlkit::invalid_argument if it cannot be read.
inline std::string read_model_file(const std::string& path, const char* fn) {
  std::ifstream in(path, std::ios::binary);
  CTRLKIT_REQUIRE(in.good(), fn, "cannot open '", path, "' for reading");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Writes `text` to the file `path`; \throws ctrlkit::invalid_argument if it cannot be written.
inline void write_model_file(const std::string& path, const std::string& text, const char* fn) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  CTRLKIT_REQUIRE(out.good(), fn, "cannot open '", path, "' for writing");
  out << text;
  out.flush();
  CTRLKIT_REQUIRE(out.good(), fn, "writing '", path, "' failed");
}

}  // namespace ctrlkit::lti::detail

namespace ctrlkit::lti {

/// The model as text in format version 1 (docs/lti.md, "Saving and loading"): a header line
/// `ctrlkit_state_space 1`, `sample_time Ts`, the matrices A, B, C, D, K, Q, S, Rv, R and x0 (n x 1, or
/// 0 x 1 when empty), each as `<name> rows cols` followed by its rows, and `end`. Numbers are written by
/// `std::to_chars` in the shortest form that reads back to the same double, so `parse_state_space`
/// restores every bit (±0, subnormals and the full exponent range included; NaN as `nan`, without its
/// payload).
/// \throws ctrlkit::invalid_argument on inconsistent dimensions (those `parse_state_space` would reject).
template <class CompiledOnUse = void>
[[nodiscard]] std::string write_state_space(const StateSpaceModel& model) {
  constexpr const char* fn = "ctrlkit::lti::write_state_space";
  detail::check_model(model, fn);
  std::string out = "ctrlkit_state_space " + std::to_string(state_space_format_version) + "\n";
  out += "sample_time ";
  detail::append_number(out, model.sample_time);
  out += '\n';
  detail::write_matrix(out, "A", model.A);
  detail::write_matrix(out, "B", model.B);
  detail::write_matrix(out, "C", model.C);
  detail::write_matrix(out, "D", model.D);
  detail::write_matrix(out, "K", model.K);
  detail::write_matrix(out, "Q", model.Q);
  detail::write_matrix(out, "S", model.S);
  detail::write_matrix(out, "Rv", model.Rv);
  detail::write_matrix(out, "R", model.R);
  detail::write_matrix(out, "x0", model.x0);
  out += "end\n";
  return out;
}

/// Reads a model written by `write_state_space`. Blank lines and lines starting with `#` are skipped;
/// everything else must be as written: the header with version 1, the fields in their order, every row
/// with its number of values, each value a whole number token for `std::from_chars`, consistent sizes
/// (A n x n, B n x m, C p x n, D p x m; K and S n x p, Q n x n, Rv and R p x p, each or empty; x0 n or
/// empty), a sample time 0 or finite > 0, and `end` as the last line.
/// \param text the file's content; \param source the name used in messages (a file name).
/// \throws ctrlkit::invalid_argument `"ctrlkit::lti::parse_state_space: '<source>' line <L>: <what>"`
/// for a wrong header or version, a truncated file, a non-numeric value, a row of the wrong length,
/// inconsistent sizes or content after `end`.
template <class CompiledOnUse = void>
[[nodiscard]] StateSpaceModel parse_state_space(std::string_view text, std::string_view source = "<text>") {
  detail::ModelTextReader r(text, source, "ctrlkit::lti::parse_state_space");
  r.header("ctrlkit_state_space", state_space_format_version);
  StateSpaceModel m;
  std::vector<std::string_view> t;
  r.expect_line(t, "'sample_time Ts'");
  r.expect_keyword(t, "sample_time", 1);
  m.sample_time = r.number(t[1]);
  if (!(std::isfinite(m.sample_time) && m.sample_time >= 0.0))
    r.fail(
        ctrlkit::detail::concat("sample_time: expected 0 (continuous) or a finite period > 0, got ", t[1]));
  const auto sized = [&r](Eigen::MatrixXd mat, std::string_view name, Eigen::Index rows, Eigen::Index cols,
                          bool may_be_empty) {
    if (may_be_empty && mat.rows() == 0 && mat.cols() == 0) return mat;
    if (mat.rows() != rows || mat.cols() != cols)
      r.fail(ctrlkit::detail::concat(name, ": expected ", rows, "x", cols, may_be_empty ? " (or 0x0)" : "",
                                     ", got ", mat.rows(), "x", mat.cols()));
    return mat;
  };
  // Each size check runs right after its matrix is read, so the message names the matrix's last line.
  m.A = r.matrix("A");
  const Eigen::Index n = m.A.rows();
  m.A = sized(std::move(m.A), "A", n, n, false);
  m.B = r.matrix("B");
  const Eigen::Index inputs = m.B.cols();
  m.B = sized(std::move(m.B), "B", n, inputs, false);
  m.C = r.matrix("C");
  const Eigen::Index p = m.C.rows();
  m.C = sized(std::move(m.C), "C", p, n, false);
  m.D = sized(r.matrix("D"), "D", p, inputs, false);
  m.K = sized(r.matrix("K"), "K", n, p, true);
  m.Q = sized(r.matrix("Q"), "Q", n, n, true);
  m.S = sized(r.matrix("S"), "S", n, p, true);
  m.Rv = sized(r.matrix("Rv"), "Rv", p, p, true);
  m.R = sized(r.matrix("R"), "R", p, p, true);
  const Eigen::MatrixXd x0 = r.matrix("x0");
  if (!(x0.cols() == 1 && (x0.rows() == n || x0.rows() == 0)))
    r.fail(ctrlkit::detail::concat("x0: expected ", n, "x1 (or 0x1), got ", x0.rows(), "x", x0.cols()));
  m.x0 = x0.col(0);
  r.footer();
  return m;
}

/// Saves the model to the file `path` (`write_state_space`'s text).
/// \throws ctrlkit::invalid_argument if the model's sizes are inconsistent or the file cannot be written.
template <class CompiledOnUse = void>
void save_state_space(const std::string& path, const StateSpaceModel& model) {
  detail::write_model_file(path, write_state_space(model), "ctrlkit::lti::save_state_space");
}

/// Loads a model saved by `save_state_space`.
/// \throws ctrlkit::invalid_argument if the file cannot be read, or as `parse_state_space` (the message
/// names the file and the line).
template <class CompiledOnUse = void>
[[nodiscard]] StateSpaceModel load_state_space(const std::string& path) {
  return parse_state_space(detail::read_model_file(path, "ctrlkit::lti::load_state_space"), path);
}

}  // namespace ctrlkit::lti
