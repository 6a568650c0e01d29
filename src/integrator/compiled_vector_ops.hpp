#pragma once
// Compiled replacements for the serial N_Vector kernels the integrators spend their time in.
// Debian 12's SUNDIALS (static and shared) is built without optimisation: its vector kernels run
// several times slower than the same loops compiled here. Each replacement does the same
// products and sums in the same order as SUNDIALS 6.4's nvector_serial (its special cases for
// coefficients of 1 and -1 included), so results are bit-identical; only the speed changes.
// Debian 13's SUNDIALS 7.1 does the same arithmetic (and is also built without optimisation).
// Bit-identity is checked against the library in use by tests/integrator/test_compiled_vector_ops.cpp;
// on a release other than 6.4 and 7.1 SUNDIALS' own kernels stay until that test has been run on it.
// Internal to src/integrator.
#include <nvector/nvector_serial.h>

namespace deltasim::sundials {

/// Point v's operations at the compiled kernels (call after N_VEnableFusedOps_Serial; vectors
/// cloned from v inherit them).
void use_compiled_vector_ops(N_Vector v);

/// Whether this SUNDIALS release is one the kernels were checked against (else use_compiled_vector_ops
/// leaves v as it is).
bool compiled_vector_ops_apply();

}  // namespace deltasim::sundials
