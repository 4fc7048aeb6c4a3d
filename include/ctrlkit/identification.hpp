// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Umbrella of the identification module.

#include <ctrlkit/identification/behavioral.hpp>
#include <ctrlkit/identification/pde.hpp>
#include <ctrlkit/identification/sindy.hpp>
#include <ctrlkit/identification/subspace.hpp>
