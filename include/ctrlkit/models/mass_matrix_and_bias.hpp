// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// The mass matrix and the bias forces of a mechanical model at one state, as one result: the
/// return type of the optional `LagrangianModel` member `mass_matrix_and_bias_forces(q, qd)`.

#include <ctrlkit/core/types.hpp>

namespace ctrlkit::models {
/// The mass matrix and the bias forces of a mechanical model at one state. A `LagrangianModel` may
/// provide `mass_matrix_and_bias_forces(q, qd)` returning this when it can evaluate both for less than
/// the two members separately (`forward_dynamics` then uses it); `Biped5` does.
/// \tparam SM scalar of the mass matrix (that of q), \tparam SB scalar of the bias forces (the richer of
/// q and q'), \tparam N degrees of freedom.
template <class SM, class SB, int N>
struct MassMatrixAndBias {
  Matrix<SM, N, N> mass_matrix;  ///< M(q)
  Vector<SB, N> bias_forces;     ///< h(q, q') + G(q) − Q(q, q')
};
}  // namespace ctrlkit::models
