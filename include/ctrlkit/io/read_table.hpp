// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// The strict reader of numeric tables (CSV and whitespace-separated records): one sample per line,
/// every cell a number, every row as long as the first, errors with the line and the column.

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
#include <ctrlkit/core/detail/text_lines.hpp>

namespace ctrlkit::io {

/// How the cells of a line are separated.
enum class Separator {
  automatic,   ///< commas if the first non-comment line holds one, else whitespace
  comma,       ///< `1.5, 2` (spaces and tabs around a cell are ignored; an empty cell is an error)
  semicolon,   ///< as comma, with `;`
  whitespace,  ///< runs of spaces and tabs (DaISy's format)
};

/// What read_table accepts.
struct TableOptions {
  Separator separator = Separator::automatic;  ///< how cells are separated
  /// The first non-comment line names the columns. Without it, a text cell there is an error: a
  /// header line is never guessed.
  bool header = false;
  /// Lines whose first non-blank character is one of these are comments. Blank lines are skipped.
  std::string comment = "#";
  /// Accept `nan`, `inf` and `-inf` cells; by default they are errors (measured data has no such values).
  bool allow_non_finite = false;
};

/// A table read by read_table.
struct Table {
  Eigen::MatrixXd values;            ///< one row per data line, one column per cell
  std::vector<std::string> columns;  ///< the column names (with TableOptions::header; else empty)
  bool had_bom = false;              ///< the text started with a UTF-8 byte-order mark, which was skipped
};

}  // namespace ctrlkit::io

namespace ctrlkit::detail {

/// Reads one number cell of a table; the whole cell must be the number. Returns "" or what is wrong.
template <class CompiledOnUse = void>
std::string read_table_cell(std::string_view cell, bool allow_non_finite, double& value) {
  if (cell.empty()) return "empty cell (expected a number)";
  std::string_view digits = cell;
  if (digits.front() == '+') digits.remove_prefix(1);  // from_chars takes '-' only
  const char* const end = digits.data() + digits.size();
  const auto [stop, ec] = std::from_chars(digits.data(), end, value);
  if (ec == std::errc::result_out_of_range)
    return concat("'", cell, "' is out of the range of double (magnitude above 1.8e308 or below 4.9e-324)");
  if (ec != std::errc() || stop != end || digits.empty()) return concat("'", cell, "' is not a number");
  if (!allow_non_finite && !std::isfinite(value))
    return concat("'", cell, "' is not a finite number (TableOptions::allow_non_finite accepts it)");
  return {};
}

/// Splits `line` into cells at `sep` (whitespace runs for Separator::whitespace), trimming spaces and
/// tabs around comma- or semicolon-separated cells. `starts` receives each cell's 1-based character column.
template <class CompiledOnUse = void>
void split_table_line(std::string_view line, io::Separator sep, std::vector<std::string_view>& cells,
                      std::vector<std::size_t>& starts) {
  cells.clear();
  starts.clear();
  const auto blank = [](char c) { return c == ' ' || c == '\t'; };
  if (sep == io::Separator::whitespace) {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && blank(line[i])) ++i;
      if (i == line.size()) break;
      const std::size_t b = i;
      while (i < line.size() && !blank(line[i])) ++i;
      cells.push_back(line.substr(b, i - b));
      starts.push_back(b + 1);
    }
    return;
  }
  const char delim = sep == io::Separator::comma ? ',' : ';';
  std::size_t b = 0;
  while (true) {
    std::size_t e = line.find(delim, b);
    if (e == std::string_view::npos) e = line.size();
    std::size_t lo = b, hi = e;
    while (lo < hi && blank(line[lo])) ++lo;
    while (hi > lo && blank(line[hi - 1])) --hi;
    cells.push_back(line.substr(lo, hi - lo));
    starts.push_back(lo + 1);
    if (e == line.size()) break;
    b = e + 1;
  }
}

}  // namespace ctrlkit::detail

namespace ctrlkit::io {

/// Parses a numeric table from `text`.
///
/// Rules (all of them checked, none guessed): lines end with `\n` or `\r\n`; blank lines and lines
/// starting with a TableOptions::comment character are skipped; a UTF-8 byte-order mark at the start
/// is skipped and reported in Table::had_bom (a UTF-16 one is an error); with TableOptions::header
/// the first remaining line names the columns; every other line holds one number per cell, read by
/// `std::from_chars` in full (a leading `+` is accepted; subnormal numbers are accepted; an empty
/// cell, text, a number followed by text, and a magnitude out of double's range are errors; `nan`
/// and `inf` only with TableOptions::allow_non_finite); every row has as many cells as the first.
/// \param text the table.
/// \param options separator, header, comment characters, non-finite values.
/// \param source the name used in messages (a file name).
/// \return the values (rows x columns), the column names, whether a BOM was skipped.
/// \throws ctrlkit::invalid_argument naming `source`, the line and the column (1-based), the cell and
///   what was expected; also when no data row is found.
template <class CompiledOnUse = void>
[[nodiscard]] Table parse_table(std::string_view text, const TableOptions& options = {},
                                std::string_view source = "<text>") {
  constexpr const char* fn = "ctrlkit::io::read_table";
  Table table;
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") {
    text.remove_prefix(3);
    table.had_bom = true;
  }
  CTRLKIT_REQUIRE(!(text.size() >= 2 && (text.substr(0, 2) == "\xFF\xFE" || text.substr(0, 2) == "\xFE\xFF")),
                  fn, "'", source, "' is UTF-16 text; expected UTF-8 or ASCII");
  Separator sep = options.separator;
  std::vector<double> values;
  std::vector<std::string_view> cells;
  std::vector<std::size_t> starts;
  std::size_t cols = 0, rows = 0, first_data_line = 0;
  bool need_header = options.header;
  detail::TextLines lines(text);
  for (std::string_view line; lines.next(line);) {
    const std::size_t line_no = lines.number();
    if (detail::blank_or_comment(line, options.comment)) continue;
    CTRLKIT_REQUIRE(line.find('\0') == std::string_view::npos, fn, "'", source, "' line ", line_no,
                    ": holds a NUL character (binary data?)");
    if (sep == Separator::automatic)
      sep = line.find(',') != std::string_view::npos ? Separator::comma : Separator::whitespace;
    detail::split_table_line(line, sep, cells, starts);
    if (need_header) {
      for (std::size_t c = 0; c < cells.size(); ++c) {
        CTRLKIT_REQUIRE(!cells[c].empty(), fn, "'", source, "' line ", line_no, ", column ", c + 1,
                        ": empty column name in the header line");
        table.columns.emplace_back(cells[c]);
      }
      cols = cells.size();
      need_header = false;
      continue;
    }
    if (rows == 0 && cols == 0) {
      cols = cells.size();
      first_data_line = line_no;
    }
    CTRLKIT_REQUIRE(cells.size() == cols, fn, "'", source, "' line ", line_no, ": expected ", cols,
                    " cells (as ", options.header ? "the header" : detail::concat("line ", first_data_line),
                    "), got ", cells.size());
    for (std::size_t c = 0; c < cells.size(); ++c) {
      double v = 0;
      const std::string error = detail::read_table_cell(cells[c], options.allow_non_finite, v);
      if (!error.empty()) {
        double ignored = 0;
        const bool text_cell = !cells[c].empty() && !detail::read_table_cell(cells[c], true, ignored).empty();
        const char* hint = rows == 0 && !options.header && text_cell
                               ? "; if this line names the columns, read it with TableOptions::header = true"
                               : "";
        CTRLKIT_REQUIRE(false, fn, "'", source, "' line ", line_no, ", column ", c + 1, " (character ",
                        starts[c], "): ", error, hint);
      }
      values.push_back(v);
    }
    ++rows;
  }
  CTRLKIT_REQUIRE(rows > 0 && cols > 0, fn, "'", source, "' holds no data rows");
  table.values = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      values.data(), static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  return table;
}

/// Reads a numeric table from the file `path` by the rules of parse_table.
/// \throws ctrlkit::invalid_argument if the file cannot be read, or as parse_table.
template <class CompiledOnUse = void>
[[nodiscard]] Table read_table(const std::string& path, const TableOptions& options = {}) {
  std::ifstream in(path, std::ios::binary);
  CTRLKIT_REQUIRE(in.good(), "ctrlkit::io::read_table", "cannot open '", path, "'");
  std::ostringstream text;
  text << in.rdbuf();
  CTRLKIT_REQUIRE(!in.bad(), "ctrlkit::io::read_table", "reading '", path, "' failed");
  return parse_table<CompiledOnUse>(text.str(), options, path);
}

}  // namespace ctrlkit::io
