#include "deltasim/config/case_validation.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "deltasim/formulation/initial_state.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/model.hpp"

namespace deltasim {

std::optional<std::string> check_initial_pose(const CaseConfig& config) {
  try {
    const Model model = build_model(config.robot, config.model);
    const MechanicalPose pose = resolve_initial_pose(model, config.initial);
    const SingularityMeasures s = singularity_measures(model, pose.q);
    if (!(s.serial.minCoeff() >= config.safety.serial_margin))
      return fmt::format("the initial pose is at or near a serial singularity (measure {:.3e} < safety.serial_margin {:.1e})",
                         s.serial.minCoeff(), config.safety.serial_margin);
    if (!(s.parallel >= config.safety.parallel_margin))
      return fmt::format("the initial pose is at or near a parallel singularity (measure {:.3e} < safety.parallel_margin {:.1e})",
                         s.parallel, config.safety.parallel_margin);
  } catch (const std::invalid_argument& e) {
    return std::string(e.what());
  }
  return std::nullopt;
}

}  // namespace deltasim
