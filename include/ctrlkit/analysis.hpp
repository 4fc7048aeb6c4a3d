// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Umbrella of the analysis module.

#include <ctrlkit/core.hpp>
#include <ctrlkit/analysis/lyapunov.hpp>
#include <ctrlkit/analysis/riccati.hpp>
#include <ctrlkit/analysis/stability.hpp>
#include <ctrlkit/analysis/transient_metrics.hpp>
#include <ctrlkit/analysis/convergence_certificate.hpp>
#include <ctrlkit/analysis/disturbance_gains.hpp>
