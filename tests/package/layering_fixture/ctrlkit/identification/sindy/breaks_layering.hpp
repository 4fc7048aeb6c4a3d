// A header that breaks the layering on purpose: identification may not include control. The test
// package.layering_detects_violation runs the layering check on this folder and expects it to fail.
#pragma once
#include <ctrlkit/core/types.hpp>
#include <ctrlkit/control/feedback_linearization.hpp>
