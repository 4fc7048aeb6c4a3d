// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// ctrlkit's version; a test checks it against the CMake project version.

#define CTRLKIT_VERSION_MAJOR 0  ///< Major version: incompatible API changes.
#define CTRLKIT_VERSION_MINOR 1  ///< Minor version: compatible additions.
#define CTRLKIT_VERSION_PATCH 0  ///< Patch version: fixes.
