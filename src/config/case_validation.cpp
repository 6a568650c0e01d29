#include "deltasim/config/case_validation.hpp"

#include <stdexcept>

#include "deltasim/formulation/initial_state.hpp"
#include "deltasim/model/safety.hpp"
#include "deltasim/model/trajectory.hpp"
#include "deltasim/model/model.hpp"

namespace deltasim {

std::string unit_slip_hint(double value, double lo, double hi, const std::string& unit) {
  // Millimetres for metres and grams for kilograms are the slips a factor of 1000 explains.
  const double meant = value / 1000.0;
  if (value >= lo && value <= hi) return "";
  if (!(meant >= lo && meant <= hi)) return "";
  if (unit == "m") return " m: a length in millimetres? lengths are in metres";
  if (unit == "kg") return " kg: a mass in grams? masses are in kilograms";
  return "";
}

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
