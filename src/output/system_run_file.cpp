#include "deltasim/output/system_run_file.hpp"

#include <vector>

#include <fmt/format.h>

#include "deltasim/enum_names.hpp"
#include "deltasim/output/hdf5_file.hpp"
#include "deltasim/version.hpp"

namespace deltasim {

namespace {

std::vector<double> row_major(const Eigen::MatrixXd& m) {
  std::vector<double> out(static_cast<std::size_t>(m.size()));
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(out.data(), m.rows(), m.cols()) =
      m;
  return out;
}

}  // namespace

void write_system_run_group(Hdf5File& file, const std::string& group, const MechanicalSystem& system,
                            const SystemRun& run) {
  const std::string at = group.empty() ? "" : group + "/";
  const int n = system.coordinates(), m = system.constraints();
  std::vector<std::string> names, units, rates, accelerations, multipliers, multiplier_units, constraints, g_units,
      gv_units;
  for (int k = 0; k < n; ++k) {
    // (fmt, not operator+: GCC 12 misreads appending to a string just pushed as an overlap)
    const std::string unit = system.coordinate_unit(k);
    names.push_back(system.coordinate_name(k));
    units.push_back(unit);
    rates.push_back(fmt::format("{}/s", unit));
    accelerations.push_back(fmt::format("{}/s^2", unit));
  }
  for (int i = 0; i < m; ++i) {
    multipliers.push_back(fmt::format("lambda{}", i + 1));
    multiplier_units.push_back(system.multiplier_unit(i));
    constraints.push_back(fmt::format("g{}", i + 1));
    g_units.push_back(system.constraint_unit(i));
    gv_units.push_back(fmt::format("{}/s", system.constraint_unit(i)));
  }
  const std::size_t samples = run.time.size();
  file.write_table(at + "time", run.time, samples, 1, {"t"}, {"s"});
  file.write_table(at + "state/q", row_major(run.q), samples, n, names, units);
  file.write_table(at + "state/v", row_major(run.v), samples, n, names, rates);
  file.write_table(at + "state/a", row_major(run.a), samples, n, names, accelerations);
  file.write_table(at + "state/lambda", row_major(run.lambda), samples, m, multipliers, multiplier_units);
  file.write_table(at + "diagnostics/constraint", row_major(run.constraint), samples, m, constraints, g_units);
  file.write_table(at + "diagnostics/constraint_velocity", row_major(run.constraint_velocity), samples, m, constraints,
                   gv_units);
  if (run.energy.size() > 0)
    file.write_table(at + "diagnostics/energy",
                     std::vector<double>(run.energy.data(), run.energy.data() + run.energy.size()), samples, 1, {"E"},
                     {"J"});
  for (const auto& [name, value] : {std::pair{"steps", run.stats.steps},
                                    {"residual_evals", run.stats.residual_evals},
                                    {"jacobian_evals", run.stats.jacobian_evals},
                                    {"linear_setups", run.stats.linear_setups},
                                    {"nonlinear_iters", run.stats.nonlinear_iters},
                                    {"nonlinear_conv_fails", run.stats.nonlinear_conv_fails},
                                    {"error_test_fails", run.stats.error_test_fails},
                                    {"projections", run.projections}})
    file.set_group_attribute(at + "solver", name, value);
  file.set_group_number(at + "diagnostics", "max_abs_constraint", run.max_constraint);
  file.set_group_number(at + "diagnostics", "max_abs_constraint_velocity", run.max_constraint_velocity);
  file.set_group_number(at + "diagnostics", "max_abs_energy_error", run.max_energy_error);
  if (!group.empty()) {
    file.set_group_attribute(group, "status", run.complete ? "complete" : "incomplete");
    file.set_group_attribute(group, "failure", run.failure);
    file.set_group_number(group, "t_end", run.t_end);
    file.set_group_attribute(group, "samples", static_cast<long long>(samples));
  }
}

void write_system_case_attributes(Hdf5File& file, const SystemCaseConfig& config) {
  file.set_root_attribute("program", "deltasim");
  file.set_root_attribute("version", kVersion);
  file.set_root_attribute("case_name", config.name);
  file.set_root_attribute("case_source", config.source);
  file.set_root_attribute("case_text", config.text);
  file.set_root_attribute("system", config.system);
  file.set_root_attribute("formulation", to_string(config.solver.formulation));
  file.set_root_attribute("integrator", "ida");
  file.set_root_attribute("linear_solver", to_string(config.solver.linear_solver));
  file.set_root_number("rtol", config.solver.rtol);
  file.set_root_number("duration", config.simulation.duration);
  file.set_root_number("output_interval", config.output.interval);
}

void write_system_run(const std::string& path, const SystemCaseConfig& config, const MechanicalSystem& system,
                      const SystemRun& run) {
  Hdf5File file(path, {config.source});
  write_system_run_group(file, "", system, run);
  write_system_case_attributes(file, config);
  file.set_root_number("t_end", run.t_end);
  file.set_root_attribute("samples", static_cast<long long>(run.time.size()));
  file.set_status(run.complete, run.failure);
  file.close();
}

}  // namespace deltasim
