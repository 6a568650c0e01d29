#pragma once
// The `drift` study: one case under several formulations, each judged against a much tighter
// reference run (the drift-free `minimal`; `baumgarte` with drives, whose states minimal does
// not carry): how far g and G v wander, what that does to accuracy, and what it costs.
#include <string>
#include <vector>

#include "deltasim/config/case_config.hpp"
#include "deltasim/simulation/simulate.hpp"

namespace deltasim {

class Hdf5File;

/// One formulation's run summary plus what the study adds to it.
struct DriftRow : RunSummary {
  FormulationKind formulation = FormulationKind::index1;
  double final_constraint = 0;            ///< max_i |g_i| at the last sample [m^2]
  double final_constraint_velocity = 0;   ///< max_i |(G v)_i| at the last sample [m^2/s]
  double max_angle_deviation = 0;         ///< max |phi - phi_reference| [rad]
  double max_position_deviation = 0;      ///< max |p - p_reference| [m]
};

/// Run `config` under each formulation (`minimal` is always included, first, except with drives),
/// and judge each against the reference formulation with tolerances 1e-3 times the case's (at
/// most down to 1e-13). With a file, each run goes into group /<formulation> and the table into
/// /drift_table. Throws std::invalid_argument if no formulation can run the case.
std::vector<DriftRow> run_drift_study(const CaseConfig& config, std::vector<FormulationKind> formulations,
                                      Hdf5File* file);

/// The formulation the study judges accuracy against: minimal, or baumgarte with drives.
FormulationKind drift_reference(const CaseConfig& config);

/// The table as text, one formulation per line.
std::string format_drift_table(const std::vector<DriftRow>& rows, FormulationKind reference);

/// "index1,ggl" -> kinds; throws std::invalid_argument naming an unknown one.
std::vector<FormulationKind> parse_formulation_list(const std::string& list);

}  // namespace deltasim
