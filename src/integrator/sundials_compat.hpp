#pragma once
// What differs between the SUNDIALS generations deltasim builds against: 6.4 (Debian 12) and
// 7.1 (Debian 13). 7.0 removed the per-solver error handlers (errors go to handlers on the
// context) and takes a communicator in SUNContext_Create; 7.1 moved the functions that every
// ARKODE stepper shares from ARKStep* to ARKode* (the ARKStep names deprecated). Internal to
// src/integrator.
#include <string>

#include <sundials/sundials_config.h>
#include <sundials/sundials_context.h>

#if SUNDIALS_VERSION_MAJOR < 6 || SUNDIALS_VERSION_MAJOR > 7
#error "deltasim is built and tested against SUNDIALS 6 and 7"
#endif

#define DELTASIM_SUNDIALS_AT_LEAST(major, minor) \
  (SUNDIALS_VERSION_MAJOR > (major) || (SUNDIALS_VERSION_MAJOR == (major) && SUNDIALS_VERSION_MINOR >= (minor)))

// ARKODE's shared functions under the generation's name: ARKODE_FN(Evolve) is ARKodeEvolve on
// 7.1 and later, ARKStepEvolve before.
#if DELTASIM_SUNDIALS_AT_LEAST(7, 1)
#define ARKODE_FN(name) ARKode##name
#else
#define ARKODE_FN(name) ARKStep##name
#endif

namespace deltasim::sundials {

/// A context without MPI.
inline int create_context(SUNContext* ctx) {
#if SUNDIALS_VERSION_MAJOR >= 7
  return SUNContext_Create(SUN_COMM_NULL, ctx);
#else
  return SUNContext_Create(nullptr, ctx);
#endif
}

/// The solver's last error message, "(function: message)", kept in a string instead of printed.
#if SUNDIALS_VERSION_MAJOR >= 7
inline void record_error(int, const char* function, const char*, const char* msg, SUNErrCode, void* sink,
                         SUNContext) noexcept {
#else
inline void record_error(int, const char*, const char* function, char* msg, void* sink) noexcept {
#endif
  try {
    *static_cast<std::string*>(sink) = std::string("(") + (function ? function : "?") + ": " + (msg ? msg : "") + ")";
  } catch (...) {
  }
}

#if SUNDIALS_VERSION_MAJOR >= 7
/// SUNDIALS 7 takes error handlers on the context: this one replaces the one that prints.
inline int keep_errors(SUNContext ctx, std::string* sink) {
  if (SUNContext_ClearErrHandlers(ctx) != 0) return -1;
  return SUNContext_PushErrHandler(ctx, &record_error, sink);
}
#endif

}  // namespace deltasim::sundials

// KEEP_SOLVER_ERRORS(IDA, mem, ctx, &message): the solver's errors go to message, not stderr
// (SUNDIALS 6: IDASetErrHandlerFn on the solver; 7: a handler on the context).
#if SUNDIALS_VERSION_MAJOR >= 7
#define KEEP_SOLVER_ERRORS(solver, mem, ctx, sink) ::deltasim::sundials::keep_errors((ctx), (sink))
#else
#define KEEP_SOLVER_ERRORS(solver, mem, ctx, sink) \
  solver##SetErrHandlerFn((mem), &::deltasim::sundials::record_error, (sink))
#endif
