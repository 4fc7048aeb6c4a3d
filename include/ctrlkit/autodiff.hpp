// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Umbrella of the automatic differentiation module.

#include <ctrlkit/autodiff/dual.hpp>
