// The one place that bridges SUNDIALS 6 (Debian 12) and SUNDIALS 7 (Debian 13, MPI-enabled).
// Private to cpp/sim: no public header includes SUNDIALS, so consumers never need MPI flags.
#pragma once

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_config.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <string>

namespace activeseat::sundials_compat {

/// Creates a SUNContext (v7 takes SUN_COMM_NULL, v6 a null pointer). Returns nullptr on failure.
inline SUNContext MakeContext() {
  SUNContext ctx = nullptr;
#if SUNDIALS_VERSION_MAJOR >= 7
  if (SUNContext_Create(SUN_COMM_NULL, &ctx) != 0) return nullptr;
#else
  if (SUNContext_Create(nullptr, &ctx) != 0) return nullptr;
#endif
  return ctx;
}

/// Routes SUNDIALS/CVODE error messages into `*sink` instead of stderr.
inline void CaptureErrors(SUNContext ctx, void* cvode_mem, std::string* sink) {
#if SUNDIALS_VERSION_MAJOR >= 7
  (void)cvode_mem;
  SUNContext_ClearErrHandlers(ctx);
  SUNContext_PushErrHandler(
      ctx,
      [](int line, const char* func, const char* file, const char* msg, SUNErrCode code, void* data,
         SUNContext) {
        auto* s = static_cast<std::string*>(data);
        *s = std::string(func ? func : "") + ": " + (msg ? msg : "") + " (code " +
             std::to_string(code) + ")";
      },
      sink);
#else
  (void)ctx;
  CVodeSetErrHandlerFn(
      cvode_mem,
      [](int code, const char* module, const char* func, char* msg, void* data) {
        auto* s = static_cast<std::string*>(data);
        *s = std::string(module ? module : "") + "/" + (func ? func : "") + ": " +
             (msg ? msg : "") + " (code " + std::to_string(code) + ")";
      },
      sink);
#endif
}

}  // namespace activeseat::sundials_compat
