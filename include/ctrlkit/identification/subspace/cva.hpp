// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// CVA: `identify_subspace` with W1 = (Y_f Π⊥ Y_fᵀ)^{-1/2}, W2 = Π⊥_{U_f}.

#include <ctrlkit/identification/subspace/identify.hpp>

namespace ctrlkit::identification {

/// CVA (canonical variate analysis) identification (see `identify_subspace`; `options.method` is overridden).
/// \param u N x m, \param y N x p (samples as rows), \param options block rows, order, ...
/// \throws ctrlkit::invalid_argument as `identify_subspace`.
template <class CompiledOnUse = void>
[[nodiscard]] SubspaceResult cva(Eigen::Ref<const Eigen::MatrixXd> u, Eigen::Ref<const Eigen::MatrixXd> y,
                                 SubspaceOptions options = {}) {
  options.method = SubspaceMethod::cva;
  return identify_subspace(u, y, options);
}

}  // namespace ctrlkit::identification
