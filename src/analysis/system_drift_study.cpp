#include "deltasim/analysis/system_drift_study.hpp"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

namespace deltasim {

namespace {

constexpr double kReferenceTighter = 1e-3;

}  // namespace

std::vector<SystemDriftRow> run_system_drift_study(const MechanicalSystem& system, const SolverConfig& solver,
                                                   double duration, double interval,
                                                   std::vector<FormulationKind> formulations) {
  if (formulations.empty())
    formulations = {FormulationKind::index1, FormulationKind::baumgarte, FormulationKind::projection,
                    FormulationKind::ggl};
  SolverConfig tight = solver;
  tight.formulation = FormulationKind::index1;
  tight.rtol = std::max(solver.rtol * kReferenceTighter, 1e-13);
  // The tolerances that follow rtol follow it; those the case set are tightened with it.
  for (auto* atol : {&tight.atol_position, &tight.atol_angle, &tight.atol_velocity, &tight.atol_multiplier})
    if (*atol) **atol = std::max(**atol * kReferenceTighter, 1e-13);
  const SystemRun reference = simulate_system(system, tight, duration, interval);
  if (!reference.complete)
    throw std::runtime_error(
        fmt::format("drift study: the index1 reference run (rtol {:g}) failed: {}", tight.rtol, reference.failure));
  std::vector<SystemDriftRow> rows;
  for (const FormulationKind kind : formulations) {
    SolverConfig c = solver;
    c.formulation = kind;
    SystemDriftRow row;
    row.formulation = kind;
    row.run = simulate_system(system, c, duration, interval);
    const SystemRun& r = row.run;
    const Eigen::Index last = r.q.rows() - 1;
    row.final_constraint = r.constraint.row(last).cwiseAbs().maxCoeff();
    row.final_constraint_velocity = r.constraint_velocity.row(last).cwiseAbs().maxCoeff();
    const Eigen::Index common = std::min(r.q.rows(), reference.q.rows());
    row.max_deviation = (r.q.topRows(common) - reference.q.topRows(common)).cwiseAbs().maxCoeff();
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string format_system_drift_table(const MechanicalSystem& system, const std::vector<SystemDriftRow>& rows) {
  const std::string g = system.constraint_unit(0), q = system.coordinate_unit(0);
  std::string out = fmt::format("dq: deviation from index1 at {:g} times the case's tolerances\n", kReferenceTighter);
  out += fmt::format("{:<11} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>6} {:>6} {:>5} {:>5} {:>8}\n", "formulation",
                     "max|g|", "end|g|", "max|Gv|", "end|Gv|", "max|dE|", "dq", "steps", "res", "jac", "proj", "wall");
  out += fmt::format("{:<11} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>6} {:>6} {:>5} {:>5} {:>8}\n", "", "[" + g + "]",
                     "[" + g + "]", "[" + g + "/s]", "[" + g + "/s]", "[J]", "[" + q + "]", "", "", "", "", "[ms]");
  for (const SystemDriftRow& row : rows) {
    const SystemRun& r = row.run;
    out += fmt::format("{:<11} {:9.2e} {:9.2e} {:9.2e} {:9.2e} {:9.2e} {:9.2e} {:>6} {:>6} {:>5} {:>5} {:8.2f}{}\n",
                       to_string(row.formulation), r.max_constraint, row.final_constraint, r.max_constraint_velocity,
                       row.final_constraint_velocity, r.max_energy_error, row.max_deviation, r.stats.steps,
                       r.stats.residual_evals, r.stats.jacobian_evals, r.projections, r.wall_seconds * 1e3,
                       r.complete ? "" : "  INCOMPLETE: " + r.failure);
  }
  return out;
}

}  // namespace deltasim
