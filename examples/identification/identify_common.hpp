// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The shared driver of the identify_* examples: the contract of docs/examples.md (example::App,
// OutputDir, Csv, plot, print_json) around subspace identification and its validation. Each program
// gives its defaults (a Case); the options, outputs and exit statuses are the same for both. The
// driver is compiled once (identify_driver.cpp, the library ctrlkit_identify_driver).
//
// Writes <name>_output.csv (t, y1..yp measured, yhat1..yhatp simulated, on the validation record; t is
// the time of the sample in --data when the validation record is its second half) and
// <name>_singular_values.csv (i, sigma), and with plots on <name>_output.png (the first --plot-samples
// validation samples against time, the fit of each output in its legend) and <name>_singular_values.png.
// Exit status 77 ("skipped") when the default record is third-party data that is not on this machine.

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "common/cli.hpp"

namespace example::identify {

/// An estimation and a validation record, inputs then outputs in the columns.
struct Records {
  Eigen::MatrixXd estimation, validation;
};

/// What one identify_* program identifies by default.
struct Case {
  std::string program;  ///< the program's name (message prefix)
  std::string name;     ///< prefix of the output files
  std::string summary;  ///< --help's paragraph
  /// The default record: a file below the data folder (CTRLKIT_DATA_DIR), e.g. "daisy/dryer.dat";
  /// empty when `generate` makes the data.
  std::string data_file;
  std::string data_help;              ///< --data's help: what the default record is
  std::function<Records()> generate;  ///< the default records, when they are computed
  Eigen::Index inputs = 1;
  std::optional<Eigen::Index> outputs;  ///< empty: every column after the inputs
  Eigen::Index order = 4, block_rows = 10;
  std::string method = "moesp";
  bool demean = true;             ///< remove each record's column means
  bool validation_x0 = true;      ///< estimate x0 on the validation record (else x0 = 0)
  double ts = 1;                  ///< sampling time [s] of the default record
  Eigen::Index plot_samples = 0;  ///< validation samples the plot shows (0: all)
  double min_fit = 0;             ///< the sanity check on the default record: every fit >= min_fit %
};

/// The data folder: the environment variable CTRLKIT_DATA_DIR if set, else the folder configured at
/// build time (the CMake option of the same name); empty if neither.
inline std::filesystem::path data_folder() {
  if (const char* env = std::getenv("CTRLKIT_DATA_DIR"); env != nullptr && *env != '\0') return env;
#ifdef CTRLKIT_DATA_DIR
  return CTRLKIT_DATA_DIR;
#else
  return {};
#endif
}

/// Runs the identify_* program described by `c` on the command line `argv` (compiled once, in
/// identify_driver.cpp, for both programs).
/// \return the exit status (docs/examples.md); throws what guarded_main turns into one.
int run(int argc, char** argv, const Case& c);

}  // namespace example::identify
