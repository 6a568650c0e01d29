#include "deltasim/formulation/make_formulation.hpp"

#include "deltasim/formulation/ggl.hpp"
#include "deltasim/formulation/index1.hpp"
#include "deltasim/formulation/minimal.hpp"

namespace deltasim {

std::unique_ptr<Formulation> make_formulation(const Model& model, const ActuatorView& input,
                                              const SolverConfig& solver) {
  switch (solver.formulation) {
    case FormulationKind::index1:
    case FormulationKind::baumgarte:
    case FormulationKind::projection:
      return std::make_unique<Index1Formulation>(model, input, solver, solver.formulation);
    case FormulationKind::ggl:
      return std::make_unique<GglFormulation>(model, input, solver);
    case FormulationKind::minimal:
      return std::make_unique<MinimalFormulation>(model, input, solver);
  }
  return nullptr;
}

}  // namespace deltasim
