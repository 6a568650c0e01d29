#include "deltasim/simulation/case.hpp"

#include "deltasim/model/drive.hpp"
#include "deltasim/model/trajectory.hpp"

namespace deltasim {

std::vector<std::filesystem::path> input_paths(const CaseConfig& config) {
  std::vector<std::filesystem::path> out;
  if (!config.source.empty()) out.emplace_back(config.source);
  for (const std::string& f : config.files) out.emplace_back(f);
  return out;
}

Model build_model(const CaseConfig& config) {
  return build_model(config, payload_schedule(config.trajectory).carried_after(0.0));
}

Model build_model(const CaseConfig& config, bool carrying) {
  RobotConfig robot = config.robot;
  if (!carrying) robot.payload_mass = 0.0;
  Model m = build_model(robot, config.model);
  // The drives' motors add their inertia to the arms.
  if (config.drive.mode != DriveMode::none)
    for (int i = 0; i < kNumChains; ++i) m.Jr[i] = reflected_inertia(config.drive.arm(i));
  return m;
}

bool sampled_control(const CaseConfig& config) {
  if (config.drive.mode != DriveMode::none)
    return config.drive.mode == DriveMode::position && config.drive.position_loop.sample_rate > 0;
  if (!(config.input.sample_rate > 0)) return false;
  for (const MotorInputConfig& m : config.input.motors)
    if (m.kind == InputKind::pd || m.kind == InputKind::tracking) return true;
  return false;
}

SolverConfig resolved_solver(const CaseConfig& config) {
  SolverConfig s = config.solver;
  if (s.integrator == IntegratorKind::automatic) {
    s.integrator = sampled_control(config) ? IntegratorKind::arkode : IntegratorKind::ida;
    if (s.integrator == IntegratorKind::arkode) s.formulation = FormulationKind::minimal;
  }
  if (s.integrator == IntegratorKind::arkode && !s.arkode_order)
    s.arkode_order = sampled_control(config) ? SolverConfig::kArkodeOrderSampled : SolverConfig::kArkodeOrderContinuous;
  return s;
}

}  // namespace deltasim
