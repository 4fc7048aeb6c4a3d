// SPDX-License-Identifier: BSD-3-Clause
// The Hankel and persistency-of-excitation functions on fuzz-derived signals and orders. Beyond "no
// crash": excitation of order L implies order L - 1, and a numerical rank lies within the matrix's sizes.
#include <ctrlkit/identification/behavioral.hpp>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace id = ctrlkit::identification::behavioral;
  ctrlkit::fuzz::Input in(data, size);
  const Eigen::Index rows = in.in_range(0, 60), m = in.in_range(0, 3), p = in.in_range(0, 2);
  const Eigen::Index order = in.in_range(-1, 12);
  const Eigen::MatrixXd u = in.matrix(rows, m), y = in.matrix(rows, p);
  return ctrlkit::fuzz::run([&] {
    const Eigen::MatrixXd h = id::trajectory_hankel(u, y, order);
    const Eigen::Index rank = id::numerical_rank(h);
    if (rank < 0 || rank > std::min(h.rows(), h.cols()))
      ctrlkit::fuzz::finding("numerical_rank out of range");
    if (order >= 2 && id::is_persistently_exciting(u, order) && !id::is_persistently_exciting(u, order - 1))
      ctrlkit::fuzz::finding("persistently exciting of order L but not of L - 1");
    const Eigen::Index l = id::excitation_order(u, std::max<Eigen::Index>(order, 1));
    if (l > 0 && !id::is_persistently_exciting(u, l)) ctrlkit::fuzz::finding("excitation_order not exciting");
  });
}
