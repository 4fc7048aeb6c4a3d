// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Umbrella of the optimization module: the convex QP solver.

#include <ctrlkit/optimization/qp_result.hpp>
#include <ctrlkit/optimization/qp_solver.hpp>
