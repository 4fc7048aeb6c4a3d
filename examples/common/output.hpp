// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// What every ctrlkit example writes (docs/examples.md): an output folder that is created if missing
// and checked before any work, files that appear whole or not at all (written to a temporary name,
// flushed, closed, checked, renamed), CSV with shortest round-trip numbers, and JSON through
// nlohmann/json (shortest round-trip numbers, null for a non-finite one). Not library API.

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include <unistd.h>

#include <fmt/format.h>
#include <Eigen/Core>

#include "common/cli.hpp"
#include "common/json.hpp"

namespace example {

/// Prints `value` as the one JSON object of --json. nlohmann/json writes the shortest text that reads
/// back to the same double (0.1, not 0.10000000000000001) and null for NaN and infinities.
inline void print_json(const JsonValue& value, std::ostream& os = std::cout) { os << value.dump(2) << "\n"; }

/// The entries of an Eigen vector or matrix (column-major order) as a JSON array.
template <class Derived>
JsonValue json_array(const Eigen::DenseBase<Derived>& m) {
  JsonValue a = JsonValue::array();
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) a.push_back(static_cast<double>(m(i, j)));
  return a;
}

/// An output folder could not be made or written: exit status 2 (see guarded_main).
class OutputError : public UsageError {
 public:
  using UsageError::UsageError;
};

/// The folder an example writes into.
class OutputDir {
 public:
  /// Creates `dir` (and its parents) if missing, then proves it writable by creating and removing a
  /// probe file, before the example computes anything.
  /// \throws OutputError naming the folder and the reason.
  explicit OutputDir(std::filesystem::path dir) : dir_(std::move(dir)) {
    if (dir_.empty()) dir_ = ".";
    std::error_code ec;
    std::filesystem::create_directories(dir_, ec);
    if (ec)
      throw OutputError(fmt::format("cannot create the output folder '{}': {}", dir_.string(), ec.message()));
    if (!std::filesystem::is_directory(dir_, ec))
      throw OutputError(fmt::format("the output folder '{}' is not a folder", dir_.string()));
    const std::filesystem::path probe = temporary(".probe");
    std::ofstream f(probe);
    if (!f) {
      throw OutputError(
          fmt::format("cannot write into the output folder '{}': {}", dir_.string(), std::strerror(errno)));
    }
    f.close();
    std::filesystem::remove(probe, ec);
  }

  [[nodiscard]] const std::filesystem::path& path() const { return dir_; }
  /// `name` inside the folder.
  [[nodiscard]] std::filesystem::path file(std::string_view name) const { return dir_ / name; }

  /// A temporary name beside the final file `name` (hidden, unique to this process).
  [[nodiscard]] std::filesystem::path temporary(std::string_view name) const {
    return dir_ / fmt::format(".{}.tmp{}", name, static_cast<long>(::getpid()));
  }

  /// Writes the file `name` whole or not at all: `fill(std::ostream&)` writes it under a temporary
  /// name, which is flushed, closed, checked and renamed to `name`. On any failure the temporary file
  /// is removed and the existing `name` (if any) is left as it was.
  /// \return the written file's path.
  /// \throws OutputError naming the file and the reason.
  template <class Fill>
  std::filesystem::path write(std::string_view name, Fill&& fill) const {
    const std::filesystem::path tmp = temporary(name), final_path = file(name);
    std::error_code ec;
    {
      std::ofstream f(tmp, std::ios::binary);
      if (!f)
        throw OutputError(fmt::format("cannot write '{}': {}", final_path.string(), std::strerror(errno)));
      try {
        std::forward<Fill>(fill)(static_cast<std::ostream&>(f));
      } catch (...) {
        f.close();
        std::filesystem::remove(tmp, ec);
        throw;
      }
      f.flush();
      f.close();
      if (f.fail()) {
        std::filesystem::remove(tmp, ec);
        throw OutputError(fmt::format("writing '{}' failed (disk full?)", final_path.string()));
      }
    }
    commit(tmp, final_path);
    return final_path;
  }

  /// Moves a finished temporary file to its final name.
  /// \throws OutputError if the rename fails (the temporary file is then removed).
  void commit(const std::filesystem::path& tmp, const std::filesystem::path& final_path) const {
    std::error_code ec;
    std::filesystem::rename(tmp, final_path, ec);
    if (ec) {
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      throw OutputError(fmt::format("cannot write '{}': {}", final_path.string(), ec.message()));
    }
  }

 private:
  std::filesystem::path dir_;
};

/// A CSV table: a header line of column names, then one line per row, numbers in the shortest text
/// that reads back to the same double ("nan", "inf" for non-finite values).
class Csv {
 public:
  explicit Csv(std::vector<std::string> columns) : columns_(std::move(columns)) {}

  /// Appends a row; it must have one value per column.
  Csv& row(std::span<const double> values) {
    CTRLKIT_REQUIRE(values.size() == columns_.size(), "example::Csv::row", "expected ", columns_.size(),
                    " values, got ", values.size());
    values_.insert(values_.end(), values.begin(), values.end());
    return *this;
  }
  Csv& row(std::initializer_list<double> values) {
    return row(std::span<const double>(values.begin(), values.size()));
  }

  [[nodiscard]] std::size_t rows() const { return columns_.empty() ? 0 : values_.size() / columns_.size(); }

  /// Writes the table.
  void write(std::ostream& os) const {
    os << fmt::format("{}\n", fmt::join(columns_, ","));
    std::string line;
    for (std::size_t r = 0; r < rows(); ++r) {
      line.clear();
      for (std::size_t c = 0; c < columns_.size(); ++c) {
        if (c > 0) line += ',';
        fmt::format_to(std::back_inserter(line), "{}", values_[r * columns_.size() + c]);
      }
      line += '\n';
      os << line;
    }
  }

  /// Writes the table into `dir` as `name` (whole or not at all) and logs it.
  std::filesystem::path save(const OutputDir& dir, std::string_view name, std::ostream& log) const {
    const std::filesystem::path p = dir.write(name, [this](std::ostream& os) { write(os); });
    log << "wrote " << p.string() << "\n";
    return p;
  }

 private:
  std::vector<std::string> columns_;
  std::vector<double> values_;
};

/// A number as a file-name part: shortest round-trip text, so nearby values never share a name
/// (eps 0.001 and 0.002 give "0.001" and "0.002").
inline std::string name_part(double x) { return fmt::format("{}", x); }

}  // namespace example
