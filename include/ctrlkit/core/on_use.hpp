// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// `on_use_t<T, CompiledOnUse>`: the type `T`, spelled so that it depends on a template parameter.

namespace ctrlkit {

/// Holds `T`; its member `type` depends on `CompiledOnUse` (see `on_use_t`).
template <class T, class CompiledOnUse>
struct on_use {
  using type = T;  ///< always `T`
};

/// The type `T`, dependent on `CompiledOnUse`. A compiled-on-use template (docs/architecture.md,
/// "Conventions") defers only what depends on its parameter: an expression in a plain `Eigen::MatrixXd`
/// is type-checked where the template is defined, which instantiates Eigen's expression and solver
/// classes in every program that includes the header. Written in `on_use_t<Eigen::MatrixXd,
/// CompiledOnUse>`, the same code is checked and instantiated only in a program that uses it.
template <class T, class CompiledOnUse>
using on_use_t = typename on_use<T, CompiledOnUse>::type;

}  // namespace ctrlkit
