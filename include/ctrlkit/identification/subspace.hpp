// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Umbrella of subspace identification (N4SID, MOESP, CVA) and realization tools.

#include <ctrlkit/core.hpp>
