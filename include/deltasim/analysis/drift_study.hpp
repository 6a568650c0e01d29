#pragma once
// The `drift` study: one case under several formulations, each judged against a much tighter
// reference run (the drift-free `minimal`; `baumgarte` with drives, whose states minimal does
// not carry): how far g and G v wander, what that does to accuracy, and what it costs.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "deltasim/simulation/case.hpp"
#include "deltasim/simulation/simulate.hpp"

namespace deltasim {

/// One formulation's run summary plus what the study adds to it.
struct DriftRow : RunSummary {
  FormulationKind formulation = FormulationKind::index1;
  double final_constraint = 0;           ///< max_i |g_i| at the last sample [m^2]
  double final_constraint_velocity = 0;  ///< max_i |(G v)_i| at the last sample [m^2/s]
  double max_angle_deviation = 0;        ///< max |phi - phi_reference| [rad]
  double max_position_deviation = 0;     ///< max |p - p_reference| [m]
};

/// Run `config` under each formulation (`minimal` is always included, first, except with drives),
/// Where each formulation's run goes (its case has that formulation); may return nullptr.
using RunSinkFactory = std::function<std::unique_ptr<RunSink>(FormulationKind, const CaseConfig&)>;

/// and judge each against the reference formulation with tolerances 1e-3 times the case's (at
/// most down to 1e-13). Each run goes to the sink `sinks` makes for it (the drift file: one group
/// per formulation, output/drift_table.hpp). Throws std::invalid_argument if no formulation can
/// run the case.
std::vector<DriftRow> run_drift_study(const CaseConfig& config, std::vector<FormulationKind> formulations,
                                      const RunSinkFactory& sinks = {});

/// The formulation the study judges accuracy against: minimal (the drift-free task-space ODE).
FormulationKind drift_reference(const CaseConfig& config);

/// The table as text, one formulation per line.
std::string format_drift_table(const std::vector<DriftRow>& rows, FormulationKind reference);

/// "index1,ggl" -> kinds; throws std::invalid_argument naming an unknown one.
std::vector<FormulationKind> parse_formulation_list(const std::string& list);

}  // namespace deltasim
