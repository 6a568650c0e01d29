#pragma once
// The formulation a case asks for (solver.formulation).
#include <memory>

#include "deltasim/formulation/formulation.hpp"
#include "deltasim/formulation/solver_config.hpp"
#include "deltasim/model/actuation_config.hpp"
#include "deltasim/model/actuator.hpp"

namespace deltasim {

/// The model, the actuator and the run state `input` views must outlive the formulation (it
/// keeps a copy of the view, so it sees every change the run makes to the state).
std::unique_ptr<Formulation> make_formulation(const Model& model, const ActuatorView& input,
                                              const SolverConfig& solver);

}  // namespace deltasim
