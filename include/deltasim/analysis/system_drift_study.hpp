#pragma once
// The `drift` study on any mechanical system: the case under several formulations, each judged
// against index1 at 1e-3 times the case's tolerances (at most down to 1e-13): how far g and G v
// wander, what that does to the solution, and what it costs (docs/drift.md).
#include <string>
#include <vector>

#include "deltasim/formulation/solver_config.hpp"
#include "deltasim/model/mechanical_system.hpp"
#include "deltasim/simulation/simulate_system.hpp"

namespace deltasim {

struct SystemDriftRow {
  FormulationKind formulation = FormulationKind::index1;
  SystemRun run;
  double final_constraint = 0;           ///< max_i |g_i| at the last sample
  double final_constraint_velocity = 0;  ///< max_i |(G v)_i| at the last sample
  double max_deviation = 0;              ///< max |q - q_reference| over the samples, in q's units
};

/// `formulations` empty: index1, baumgarte, projection and ggl. The reference run is the
/// study's, not a row. Throws std::invalid_argument for minimal (the Delta's).
std::vector<SystemDriftRow> run_system_drift_study(const MechanicalSystem& system, const SolverConfig& solver,
                                                   double duration, double interval,
                                                   std::vector<FormulationKind> formulations);

/// The table as text, one formulation per line, in the system's units.
std::string format_system_drift_table(const MechanicalSystem& system, const std::vector<SystemDriftRow>& rows);

}  // namespace deltasim
