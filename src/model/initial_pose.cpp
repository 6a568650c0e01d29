#include "deltasim/model/initial_pose.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/reach.hpp"

namespace deltasim {

MechanicalPose resolve_initial_pose(const Model& model, const InitialConfig& initial) {
  MechanicalPose pose;
  if (initial.phi) {
    const Vec3 phi = to_vec3(*initial.phi);
    const auto q = pose_from_angles(model, phi);
    if (!q)
      throw std::invalid_argument(fmt::format(
          "initial.phi = ({}, {}, {}) rad cannot be assembled: the forearms cannot reach a common platform point",
          phi[0], phi[1], phi[2]));
    pose.q = *q;
  } else if (initial.position) {
    const Vec3 p = to_vec3(*initial.position);
    const auto phi = inverse_kinematics(model, p);
    if (!phi)
      throw std::invalid_argument(fmt::format("initial.position = ({}, {}, {}) m is outside the workspace: {}", p[0],
                                              p[1], p[2], out_of_reach_reason(model, p)));
    pose.q << p, *phi;
  } else {
    throw std::invalid_argument("the initial pose needs initial.phi or initial.position");
  }
  if (initial.platform_velocity)
    pose.v = velocity_from_platform(model, pose.q, to_vec3(*initial.platform_velocity));
  else if (initial.phi_rate)
    pose.v = velocity_from_angles(model, pose.q, to_vec3(*initial.phi_rate));
  else
    pose.v.setZero();
  if (!pose.v.allFinite()) throw std::invalid_argument("the initial velocity is undefined: the pose is singular");
  return pose;
}

}  // namespace deltasim
