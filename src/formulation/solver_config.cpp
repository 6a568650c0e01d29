#include "deltasim/formulation/solver_config.hpp"

namespace deltasim {

const char* to_string(LinearSolverKind k) { return name_of(kLinearSolverNames, k); }
const char* to_string(FormulationKind k) { return name_of(kFormulationNames, k); }
const char* to_string(IntegratorKind k) { return name_of(kIntegratorNames, k); }

}  // namespace deltasim
