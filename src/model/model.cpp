#include "deltasim/model/model.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "deltasim/model/drive.hpp"

namespace deltasim {

Model build_model(const RobotConfig& robot, const ModelConfig& model) {
  Model m;
  m.L1 = robot.upper_arm_length;
  m.L2 = robot.forearm_length;
  m.rA = robot.base_radius;
  m.rB = robot.platform_radius;
  m.r = m.rA - m.rB;
  for (int i = 0; i < kNumChains; ++i) {
    const double theta = 2.0 * std::numbers::pi * i / 3.0;
    m.cos_theta[i] = std::cos(theta);
    m.sin_theta[i] = std::sin(theta);
  }

  const LinkConfig& links = robot.links;
  const bool from_geometry = links.width || links.thickness || links.density;
  if (from_geometry) {
    if (!(links.width && links.thickness && links.density))
      throw std::invalid_argument("link masses from geometry need width, thickness and density");
    // eq. 77: m_i = h w L_i rho
    const double section = *links.width * *links.thickness * *links.density;
    m.m1 = section * m.L1;
    m.m2 = section * m.L2;
  } else {
    if (!(links.upper_arm_mass && links.forearm_mass))
      throw std::invalid_argument("give upper_arm_mass and forearm_mass, or width, thickness and density");
    m.m1 = *links.upper_arm_mass;
    m.m2 = *links.forearm_mass;
  }
  // eq. 78: a uniform bar pivoting about its end.
  m.I1 = links.upper_arm_inertia ? *links.upper_arm_inertia : m.m1 * m.L1 * m.L1 / 3.0;

  m.mp = robot.platform_mass + robot.payload_mass;
  m.gravity = robot.gravity;
  m.external_force = Vec3(robot.external_force[0], robot.external_force[1], robot.external_force[2]);
  m.variant = model.variant;
  m.alpha = model.alpha;
  return m;
}

}  // namespace deltasim
