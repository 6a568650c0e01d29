#pragma once
// Compiled replacements for the serial N_Vector kernels the integrators spend their time in.
// Debian 12's SUNDIALS (static and shared) is built without optimisation: its vector kernels run
// several times slower than the same loops compiled here. Each replacement does the same
// products and sums in the same order as SUNDIALS 6.4's nvector_serial (its special cases for
// coefficients of 1 and -1 included), so results are bit-identical; only the speed changes.
// Internal to src/integrator.
#include <nvector/nvector_serial.h>

namespace deltasim::sundials {

/// Point v's operations at the compiled kernels (call after N_VEnableFusedOps_Serial; vectors
/// cloned from v inherit them).
void use_compiled_vector_ops(N_Vector v);

}  // namespace deltasim::sundials
