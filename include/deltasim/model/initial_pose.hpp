#pragma once
// The case's initial pose on the constraints, by the kinematics: q from the initial angles (FK) or
// platform position (IK), v from the platform velocity or motor rates.
#include "deltasim/model/model.hpp"
#include "deltasim/model/robot_config.hpp"

namespace deltasim {

struct MechanicalPose {
  Vec6 q;  ///< on g(q) = 0
  Vec6 v;  ///< on G(q) v = 0
};

/// Throws std::invalid_argument naming what is wrong (which arm cannot reach, a singular pose).
MechanicalPose resolve_initial_pose(const Model& model, const InitialConfig& initial);

}  // namespace deltasim
