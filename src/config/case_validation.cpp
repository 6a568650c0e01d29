#include "deltasim/config/case_validation.hpp"

#include <stdexcept>

#include "deltasim/formulation/initial_state.hpp"
#include "deltasim/model/safety.hpp"
#include "deltasim/model/trajectory.hpp"
#include "deltasim/model/model.hpp"

namespace deltasim {

std::optional<std::string> check_initial_pose(const CaseConfig& config) {
  try {
    const Model model = build_model(config);
    const MechanicalPose pose = resolve_initial_pose(model, config.initial);
    if (auto problem = singularity_violation(model, config.safety, pose.q))
      return "the initial pose is at or near a " + *problem;
  } catch (const std::invalid_argument& e) {
    return std::string(e.what());
  }
  return std::nullopt;
}

std::optional<std::string> check_planned_trajectory(const CaseConfig& config) {
  if (config.trajectory.kind == TrajectoryKind::none) return std::nullopt;
  try {
    const Model model = build_model(config);
    const MechanicalPose pose = resolve_initial_pose(model, config.initial);
    const Trajectory path(model, config.trajectory, pose.q.head<3>());
    return check_trajectory(model, config.safety, path);
  } catch (const std::invalid_argument& e) {
    return std::string(e.what());
  }
}

}  // namespace deltasim
