// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Umbrella of SINDy (sparse identification of nonlinear dynamics).

#include <ctrlkit/core.hpp>
