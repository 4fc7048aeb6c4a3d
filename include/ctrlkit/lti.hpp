// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Umbrella of the lti module: linear time-invariant models as plain matrices (discretisation).

#include <ctrlkit/core.hpp>
#include <ctrlkit/lti/discretize.hpp>
