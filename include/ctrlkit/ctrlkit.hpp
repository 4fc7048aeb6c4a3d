// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Umbrella of every ctrlkit module except simulation (which needs SUNDIALS: include ctrlkit/simulation.hpp and link ctrlkit::simulation).

#include <ctrlkit/analysis.hpp>
#include <ctrlkit/autodiff.hpp>
#include <ctrlkit/control.hpp>
#include <ctrlkit/core.hpp>
#include <ctrlkit/identification.hpp>
#include <ctrlkit/io.hpp>
#include <ctrlkit/lti.hpp>
#include <ctrlkit/models.hpp>
#include <ctrlkit/optimization.hpp>
