// SPDX-License-Identifier: BSD-3-Clause
// Subspace identification of the DaISy hair dryer (Feedback PT326): heater voltage -> outlet air
// temperature, 1000 samples at 0.08 s. First half estimation, second half validation, means removed,
// n = 4, s = 10 (MOESP); the validation fit uses an initial state estimated on the validation half.
// Expected output: the model, singular values (a clear drop after the 4th), fit about 89 % (SLICOT: 85.9 %);
// exit code 1 if the fit falls below SLICOT's. The data are read from CTRLKIT_DATA_DIR/daisy/dryer.dat
// (or --data FILE --inputs K); without them the program prints "skipped: data not found" and exits 0.
#include "identify_common.hpp"

int main(int argc, char** argv) {
  example::Settings s;
  s.name = "dryer";
  s.data = std::string(CTRLKIT_DATA_DIR) + "/daisy/dryer.dat";
  s.inputs = 1;
  s.order = 4;
  s.block_rows = 10;
  s.min_fit = 85.9;
  return example::run(argc, argv, s);
}
