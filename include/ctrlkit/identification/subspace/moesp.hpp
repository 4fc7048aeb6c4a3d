// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// PO-MOESP: `identify_subspace` with W1 = I, W2 = Π⊥_{U_f}.

#include <ctrlkit/identification/subspace/identify.hpp>

namespace ctrlkit::identification {

/// PO-MOESP identification (see `identify_subspace`; `options.method` is overridden).
/// \param u N x m, \param y N x p (samples as rows), \param options block rows, order, ...
/// \throws ctrlkit::invalid_argument as `identify_subspace`.
template <class CompiledOnUse = void>
[[nodiscard]] SubspaceResult moesp(Eigen::Ref<const Eigen::MatrixXd> u, Eigen::Ref<const Eigen::MatrixXd> y,
                                   SubspaceOptions options = {}) {
  options.method = SubspaceMethod::moesp;
  return identify_subspace(u, y, options);
}

}  // namespace ctrlkit::identification
