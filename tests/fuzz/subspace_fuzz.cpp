// SPDX-License-Identifier: BSD-3-Clause
// Subspace identification on short fuzz-derived records with fuzzed options. A result whose status is
// success must hold a finite model.
#include <ctrlkit/identification/subspace.hpp>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace id = ctrlkit::identification::subspace;
  ctrlkit::fuzz::Input in(data, size);
  const Eigen::Index rows = in.in_range(0, 120), m = in.in_range(0, 2), p = in.in_range(0, 2);
  id::SubspaceOptions options;
  options.method = static_cast<id::SubspaceMethod>(in.byte() % 3);
  options.block_rows = in.in_range(-1, 8);
  if (in.byte() == 255) options.block_rows = Eigen::Index(1) << 62;  // overflowing size arithmetic
  options.order = in.in_range(0, 6);
  const std::uint8_t flags = in.byte();
  options.estimate_d = (flags & 1) != 0;
  options.estimate_noise = (flags & 2) != 0;
  options.enforce_stability = (flags & 4) != 0;
  const Eigen::MatrixXd u = in.matrix(rows, m), y = in.matrix(rows, p);
  return ctrlkit::fuzz::run([&] {
    const id::SubspaceResult r = id::identify_subspace(u, y, options);
    if (r.status == ctrlkit::Status::success) {
      const char* what = "identify_subspace: success with a non-finite model";
      ctrlkit::fuzz::require_finite(r.model.A, what);
      ctrlkit::fuzz::require_finite(r.model.B, what);
      ctrlkit::fuzz::require_finite(r.model.C, what);
      ctrlkit::fuzz::require_finite(r.model.D, what);
    }
  });
}
