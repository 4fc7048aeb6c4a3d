// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Umbrella of subspace identification (N4SID, MOESP, CVA) and realization tools.

#include <ctrlkit/core.hpp>
#include <ctrlkit/identification/subspace/controllability.hpp>
#include <ctrlkit/identification/subspace/cva.hpp>
#include <ctrlkit/identification/subspace/era.hpp>
#include <ctrlkit/identification/subspace/hankel.hpp>
#include <ctrlkit/identification/subspace/hankel_correlation.hpp>
#include <ctrlkit/identification/subspace/hankel_factor.hpp>
#include <ctrlkit/identification/subspace/identify.hpp>
#include <ctrlkit/identification/subspace/input_matrices.hpp>
#include <ctrlkit/identification/subspace/kalman_decomposition.hpp>
#include <ctrlkit/identification/subspace/minimal_realization.hpp>
#include <ctrlkit/identification/subspace/moesp.hpp>
#include <ctrlkit/identification/subspace/n4sid.hpp>
#include <ctrlkit/identification/subspace/read_table.hpp>
#include <ctrlkit/identification/subspace/state_space.hpp>
