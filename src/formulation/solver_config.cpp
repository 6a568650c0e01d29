#include "deltasim/formulation/solver_config.hpp"

namespace deltasim {

const char* to_string(LinearSolverKind k) { return k == LinearSolverKind::klu ? "klu" : "dense"; }
const char* to_string(FormulationKind k) {
  switch (k) {
    case FormulationKind::index1: return "index1";
    case FormulationKind::baumgarte: return "baumgarte";
    case FormulationKind::ggl: return "ggl";
    case FormulationKind::minimal: return "minimal";
    case FormulationKind::projection: return "projection";
  }
  return "?";
}

}  // namespace deltasim
