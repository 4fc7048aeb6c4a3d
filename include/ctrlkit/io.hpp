// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Umbrella of the io module: reading numeric tables (docs/io.md).

#include <ctrlkit/io/read_table.hpp>
