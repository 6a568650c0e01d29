#include <stdexcept>

#include "deltasim/integrator/arkode_integrator.hpp"
#include "deltasim/integrator/ida_integrator.hpp"

namespace deltasim {

std::unique_ptr<Integrator> make_integrator(const ImplicitSystem& formulation, const SolverConfig& config, double t0,
                                            const Eigen::VectorXd& y0, const Eigen::VectorXd& yp0, double t_stop,
                                            SolverWorkspace* workspace) {
  if (config.integrator == IntegratorKind::arkode) {
    if (!formulation.has_explicit_form())
      throw std::invalid_argument(std::string("solver.integrator = arkode integrates the task-space ODE: it needs "
                                              "solver.formulation = minimal, not ") +
                                  to_string(config.formulation));
    return std::make_unique<ArkodeIntegrator>(formulation, config, t0, y0, t_stop);
  }
  return std::make_unique<IdaIntegrator>(formulation, config, t0, y0, yp0, t_stop, workspace);
}

}  // namespace deltasim
