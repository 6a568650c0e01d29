#include "deltasim/simulation/case.hpp"

#include "deltasim/model/drive.hpp"

namespace deltasim {

Model build_model(const CaseConfig& config) {
  Model m = build_model(config.robot, config.model);
  m.Jr = reflected_inertia(config.drive);  // the drives' motors add their inertia to the arms
  return m;
}

}  // namespace deltasim
