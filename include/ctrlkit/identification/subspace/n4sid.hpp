// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// N4SID: `identify_subspace` with W1 = I, W2 = I.

#include <ctrlkit/identification/subspace/identify.hpp>

namespace ctrlkit::identification {

/// N4SID identification (see `identify_subspace`; `options.method` is overridden).
/// \param u N x m, \param y N x p (samples as rows), \param options block rows, order, ...
/// \throws ctrlkit::invalid_argument as `identify_subspace`.
template <class CompiledOnUse = void>
[[nodiscard]] SubspaceResult n4sid(Eigen::Ref<const Eigen::MatrixXd> u, Eigen::Ref<const Eigen::MatrixXd> y,
                                   SubspaceOptions options = {}) {
  options.method = SubspaceMethod::n4sid;
  return identify_subspace(u, y, options);
}

}  // namespace ctrlkit::identification
