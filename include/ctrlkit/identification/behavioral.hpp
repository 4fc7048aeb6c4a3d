// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Umbrella of the behavioral (Hankel matrix) toolbox.

#include <ctrlkit/core.hpp>
