#pragma once
// A case of a mechanical system other than the Delta (`system = "andrews"`), as read from its
// file (config/system_case.hpp): the system, the solver, the duration and the sampling.
#include <string>
#include <vector>

#include "deltasim/formulation/solver_config.hpp"
#include "deltasim/simulation/case.hpp"

namespace deltasim {

struct SystemCaseConfig {
  std::string name;    ///< case name (file stem unless given)
  std::string source;  ///< path of the case file
  std::string text;    ///< the case file as read
  std::vector<std::string> overrides;
  std::string system;  ///< e.g. "andrews"
  SolverConfig solver;
  SimulationConfig simulation;
  OutputConfig output;
};

}  // namespace deltasim
