// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Umbrella of PDE-FIND (sparse identification of partial differential equations from field data).

#include <ctrlkit/core.hpp>
#include <ctrlkit/identification/pde/derivative.hpp>
#include <ctrlkit/identification/pde/field.hpp>
#include <ctrlkit/identification/pde/library.hpp>
#include <ctrlkit/identification/pde/linear_system.hpp>
#include <ctrlkit/identification/pde/model.hpp>
#include <ctrlkit/identification/pde/train_stridge.hpp>
#include <ctrlkit/identification/pde/weak_form.hpp>
