// internal/sundials_raii.h: RAII owners for the SUNDIALS C handles that CVODE users need
// (sim/src/trajectory.cc, solvers/src/gradient.cc). Private to axxb's sources: never included
// by a public header, so SUNDIALS stays out of the installed API.
#pragma once

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <memory>
#include <type_traits>

namespace axxb::sundials {

/// Owns a SUNContext; ctx is nullptr when creation failed (callers check).
struct SunContext {
  SUNContext ctx = nullptr;
  SunContext() {
    // v6.4 signature: the first argument is the MPI communicator (nullptr without MPI). v7
    // changes it to SUN_COMM_NULL, so this call is kept in this one place.
    if (SUNContext_Create(nullptr, &ctx) != 0) ctx = nullptr;
  }
  ~SunContext() {
    if (ctx) SUNContext_Free(&ctx);
  }
  SunContext(const SunContext&) = delete;
  SunContext& operator=(const SunContext&) = delete;
};
struct NVectorDeleter {
  void operator()(std::remove_pointer_t<N_Vector>* v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(std::remove_pointer_t<SUNMatrix>* m) const { SUNMatDestroy(m); }
};
struct LinSolDeleter {
  void operator()(std::remove_pointer_t<SUNLinearSolver>* s) const { SUNLinSolFree(s); }
};
struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};
using NVectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, NVectorDeleter>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinSolPtr = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinSolDeleter>;
using CvodePtr = std::unique_ptr<void, CvodeDeleter>;

}  // namespace axxb::sundials
