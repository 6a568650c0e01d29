#pragma once
// The formulation a case asks for (solver.formulation).
#include <memory>

#include "deltasim/formulation/solver_config.hpp"
#include "deltasim/model/actuation_config.hpp"
#include "deltasim/formulation/formulation.hpp"
#include "deltasim/model/actuator.hpp"

namespace deltasim {

/// The model and input must outlive the formulation.
std::unique_ptr<Formulation> make_formulation(const Model& model, const Actuator& input, const SolverConfig& solver);

}  // namespace deltasim
