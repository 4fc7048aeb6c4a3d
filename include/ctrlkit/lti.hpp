// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Umbrella of the lti module: the linear time-invariant state-space model (continuous or discrete),
/// its simulation, frequency response and comparison with data, the realization tools
/// (controllability/observability, Kalman decomposition, minimal realization, ERA) and discretisation.

#include <ctrlkit/core.hpp>
#include <ctrlkit/lti/compare.hpp>
#include <ctrlkit/lti/controllability.hpp>
#include <ctrlkit/lti/discretize.hpp>
#include <ctrlkit/lti/era.hpp>
#include <ctrlkit/lti/kalman_decomposition.hpp>
#include <ctrlkit/lti/minimal_realization.hpp>
#include <ctrlkit/lti/model_io.hpp>
#include <ctrlkit/lti/state_space.hpp>
