#pragma once
// The case the case-file compiler produces: CaseConfig and the settings of every layer, which
// live with their layers (model/robot_config.hpp, model/actuation_config.hpp,
// formulation/solver_config.hpp, simulation/case.hpp). Code below config/ includes those.
#include "deltasim/simulation/case.hpp"
