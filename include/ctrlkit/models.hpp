// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Umbrella of the models module: model concepts and the bundled models.

#include <ctrlkit/models/concepts.hpp>
#include <ctrlkit/models/atan_system.hpp>
#include <ctrlkit/models/flexible_joint.hpp>
