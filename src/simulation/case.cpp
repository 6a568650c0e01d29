#include "deltasim/simulation/case.hpp"

#include "deltasim/model/drive.hpp"

namespace deltasim {

Model build_model(const CaseConfig& config) {
  Model m = build_model(config.robot, config.model);
  // The drives' motors add their inertia to the arms.
  if (config.drive.mode != DriveMode::none)
    for (int i = 0; i < kNumChains; ++i) m.Jr[i] = reflected_inertia(config.drive.arm(i));
  return m;
}

}  // namespace deltasim
