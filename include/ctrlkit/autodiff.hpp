// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Umbrella of the automatic differentiation module.

#include <ctrlkit/autodiff/dual.hpp>
#include <ctrlkit/autodiff/hessian_dual.hpp>
#include <ctrlkit/autodiff/taylor.hpp>
#include <ctrlkit/autodiff/lie_derivative.hpp>
#include <ctrlkit/autodiff/lie_bracket.hpp>
