#pragma once
// A mechanical system's run (simulate_system.hpp) as a run file in the Delta's layout
// (docs/output-format.md): /time, /state/q, /state/v, /state/a, /state/lambda with their columns
// and units, /diagnostics/constraint, constraint_velocity and (where the system has one) energy,
// the solver's counters on /solver, and the case on the root. Written through PATH.partial and
// renamed into place; a run that stopped early is kept, marked incomplete with its reason.
#include <string>

#include "deltasim/model/mechanical_system.hpp"
#include "deltasim/output/hdf5_file.hpp"
#include "deltasim/simulation/simulate_system.hpp"
#include "deltasim/simulation/system_case.hpp"

namespace deltasim {

/// Throws OutputError (an output that is the case file, an unwritable path, a full disk).
void write_system_run(const std::string& path, const SystemCaseConfig& config, const MechanicalSystem& system,
                      const SystemRun& run);

/// The run's datasets and counters into `group` of `file` ("" for the root), with its own
/// `status` and `failure` (a drift study: one group per formulation).
void write_system_run_group(Hdf5File& file, const std::string& group, const MechanicalSystem& system,
                            const SystemRun& run);
/// The case on the root: program, version, case text, system, formulation and tolerances.
void write_system_case_attributes(Hdf5File& file, const SystemCaseConfig& config);

}  // namespace deltasim
