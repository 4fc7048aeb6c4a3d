// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// RAII owners of the SUNDIALS objects one CVODE integration needs. Each owner is a move-only
// std::unique_ptr with a deleter that calls the matching SUNDIALS destroy function, so every
// exit path (including exceptions rethrown from user callbacks) releases everything.

#include <cstdlib>
#include <memory>
#include <string>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nonlinearsolver.h>
#include <sundials/sundials_nvector.h>

#include <ctrlkit/core/assert.hpp>

namespace ctrlkit::simulation::detail {

struct SunContextDeleter {
  void operator()(SUNContext ctx) const noexcept { SUNContext_Free(&ctx); }
};
struct NVectorDeleter {
  void operator()(N_Vector v) const noexcept { N_VDestroy(v); }
};
struct SunMatrixDeleter {
  void operator()(SUNMatrix m) const noexcept { SUNMatDestroy(m); }
};
struct SunLinearSolverDeleter {
  void operator()(SUNLinearSolver ls) const noexcept { SUNLinSolFree(ls); }
};
struct SunNonlinearSolverDeleter {
  void operator()(SUNNonlinearSolver nls) const noexcept { SUNNonlinSolFree(nls); }
};
struct CvodeMemoryDeleter {
  void operator()(void* mem) const noexcept { CVodeFree(&mem); }
};

using SunContextHandle = std::unique_ptr<std::remove_pointer_t<SUNContext>, SunContextDeleter>;
using NVectorHandle = std::unique_ptr<std::remove_pointer_t<N_Vector>, NVectorDeleter>;
using SunMatrixHandle = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, SunMatrixDeleter>;
using SunLinearSolverHandle = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, SunLinearSolverDeleter>;
using SunNonlinearSolverHandle =
    std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>, SunNonlinearSolverDeleter>;
using CvodeMemoryHandle = std::unique_ptr<void, CvodeMemoryDeleter>;

/// A new SUNContext; throws numerical_error if SUNDIALS cannot allocate it.
template <class CompiledOnUse = void>
[[nodiscard]] SunContextHandle make_sun_context() {
  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0 || ctx == nullptr)
    throw numerical_error("ctrlkit::simulation: SUNContext_Create failed");
  return SunContextHandle(ctx);
}

/// Throws numerical_error naming the SUNDIALS call when a set-up call returned a null handle.
template <class Handle>
[[nodiscard]] Handle checked(Handle h, const char* what) {
  if (!h)
    throw numerical_error(
        ::ctrlkit::detail::concat("ctrlkit::simulation: ", what, " failed (out of memory?)"));
  return h;
}

/// Throws numerical_error when a CVODE set-up call returned a non-zero flag.
template <class CompiledOnUse = void>
void check_flag(int flag, const char* what) {
  if (flag < 0)
    throw numerical_error(
        ::ctrlkit::detail::concat("ctrlkit::simulation: ", what, " failed with flag ", flag));
}

/// CVODE's symbolic name of a return flag, e.g. "CV_TOO_MUCH_WORK" (CVODE allocates the string).
template <class CompiledOnUse = void>
[[nodiscard]] std::string cvode_flag_name(int flag) {
  std::unique_ptr<char, decltype(&std::free)> name(CVodeGetReturnFlagName(flag), &std::free);
  return name ? std::string(name.get()) : std::string("CV_UNKNOWN");
}

}  // namespace ctrlkit::simulation::detail
