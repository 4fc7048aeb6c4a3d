// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The energies of a `PlanarLinkEnergies` with the link structure hidden: `LagrangianSystem` then
// derives M, h and G from T and V alone (the route for energies that are not built from links), so
// tests and benchmarks can set the two routes side by side.

#include <ctrlkit/core/concepts.hpp>
#include <ctrlkit/core/types.hpp>

namespace ctrlkit::testing {

template <class E>
struct EnergiesOnly {
  static constexpr int dof = E::dof;
  static constexpr int input_dim = E::input_dim;
  E energies{};

  template <Scalar Q, Scalar V>
  [[nodiscard]] auto kinetic(const Vector<Q, dof>& q, const Vector<V, dof>& qd) const {
    return energies.kinetic(q, qd);
  }
  template <Scalar S>
  [[nodiscard]] S potential(const Vector<S, dof>& q) const {
    return energies.potential(q);
  }
};

}  // namespace ctrlkit::testing
