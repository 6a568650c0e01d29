#pragma once
// The report's control procedure (steps 1-5): from the planned platform motion to the motor
// torques. IK gives phi, the velocity constraint phi', the acceleration constraint phi''; the
// platform rows of M q'' = Q + S tau + G^T lambda give lambda (report eqs. 66-68, with p'' as
// the slip note says, and for `rod` the coupled rows), and the arm rows give tau (eqs. 63-65).
#include <optional>

#include "deltasim/model/model.hpp"
#include "deltasim/model/trajectory.hpp"

namespace deltasim {

struct InverseDynamicsPoint {
  Vec6 q, v, a;  ///< joint-space position, velocity, acceleration
  Vec3 lambda;   ///< multipliers [N/m]
  Vec3 tau;      ///< motor torques [N m]
};

/// Empty if p is outside the workspace.
std::optional<InverseDynamicsPoint> inverse_dynamics(const Model& model, const PathPoint& path);

}  // namespace deltasim
