// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Umbrella of SINDy (sparse identification of nonlinear dynamics).

#include <ctrlkit/core.hpp>
#include <ctrlkit/identification/sindy/constrained_lstsq.hpp>
#include <ctrlkit/identification/sindy/control_affine_sindy.hpp>
#include <ctrlkit/identification/sindy/custom_library.hpp>
#include <ctrlkit/identification/sindy/ensemble.hpp>
#include <ctrlkit/identification/sindy/feature_library.hpp>
#include <ctrlkit/identification/sindy/finite_difference.hpp>
#include <ctrlkit/identification/sindy/fit.hpp>
#include <ctrlkit/identification/sindy/fourier_library.hpp>
#include <ctrlkit/identification/sindy/identity_library.hpp>
#include <ctrlkit/identification/sindy/model.hpp>
#include <ctrlkit/identification/sindy/model_io.hpp>
#include <ctrlkit/identification/sindy/normal_equations.hpp>
#include <ctrlkit/identification/sindy/optimizer_result.hpp>
#include <ctrlkit/identification/sindy/polynomial_library.hpp>
#include <ctrlkit/identification/sindy/savitzky_golay.hpp>
#include <ctrlkit/identification/sindy/sindy_stream.hpp>
#include <ctrlkit/identification/sindy/spectral_derivative.hpp>
#include <ctrlkit/identification/sindy/sr3.hpp>
#include <ctrlkit/identification/sindy/stlsq.hpp>
#include <ctrlkit/identification/sindy/weak_sindy.hpp>
