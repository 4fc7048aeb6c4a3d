// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// ctrlkit's version; a test checks it against the CMake project version.

#define CTRLKIT_VERSION_MAJOR 0
#define CTRLKIT_VERSION_MINOR 1
#define CTRLKIT_VERSION_PATCH 0
