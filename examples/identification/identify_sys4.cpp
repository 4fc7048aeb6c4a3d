// SPDX-License-Identifier: BSD-3-Clause
// Subspace identification of the sys4 reference system (n = 4, 2 inputs, 2 outputs, 5 % output noise):
// estimation on tests/data/subspace/est_1e4.csv (10^4 samples; pass --data .../est.csv for 10^5),
// validation on val.csv against the noisy outputs, n = 4, s = 10 (MOESP), x0 = 0 as in the reference.
// Expected output: eigenvalues near 0.85 ± 0.35i, 0.6, -0.5, fits about 95 % (the noise floor), and an
// identification time of a few ms; exit code 1 if a validation fit drops below 94 %.
#include "identify_common.hpp"

int main(int argc, char** argv) {
  example::Settings s;
  s.name = "sys4";
  s.data = std::string(CTRLKIT_SOURCE_DIR) + "/tests/data/subspace/est_1e4.csv";
  s.validation = std::string(CTRLKIT_SOURCE_DIR) + "/tests/data/subspace/val.csv";
  s.inputs = 2;
  s.outputs = 2;
  s.order = 4;
  s.block_rows = 10;
  s.demean = false;
  s.validation_x0 = false;
  s.min_fit = 94.0;
  return example::run(argc, argv, s);
}
