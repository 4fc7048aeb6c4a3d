// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// The line cursor shared by ctrlkit's text readers (`io/read_table.hpp` and the model files of
/// `core/detail/model_text.hpp`): one place that decides what a line is.

#include <cstddef>
#include <string_view>

namespace ctrlkit::detail {

/// The lines of a text, numbered from 1: split at `'\n'`, a trailing `'\r'` dropped (CRLF files), and
/// a last line without a newline still a line.
class TextLines {
 public:
  explicit TextLines(std::string_view text) noexcept : text_(text) {}

  /// The next line without its line end; false at the end of the text.
  bool next(std::string_view& line) noexcept {
    if (pos_ >= text_.size()) return false;
    std::size_t nl = text_.find('\n', pos_);
    if (nl == std::string_view::npos) nl = text_.size();
    line = text_.substr(pos_, nl - pos_);
    pos_ = nl + 1;
    ++number_;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return true;
  }

  /// The number of the line that `next` returned last (0 before the first call).
  [[nodiscard]] std::size_t number() const noexcept { return number_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0, number_ = 0;
};

/// Whether `line` is blank (spaces and tabs only) or, after its leading blanks, starts with one of the
/// characters of `comment`.
[[nodiscard]] inline bool blank_or_comment(std::string_view line, std::string_view comment) noexcept {
  const std::size_t first = line.find_first_not_of(" \t");
  return first == std::string_view::npos || comment.find(line[first]) != std::string_view::npos;
}

}  // namespace ctrlkit::detail
