// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Umbrella of the core module: types, concepts, status, exceptions.

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/concepts.hpp>
#include <ctrlkit/core/math.hpp>
#include <ctrlkit/core/on_use.hpp>
#include <ctrlkit/core/status.hpp>
#include <ctrlkit/core/types.hpp>
#include <ctrlkit/version.hpp>
