#include "deltasim/model/model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "deltasim/model/drive.hpp"

namespace deltasim {

double longest_reach(const Model& model) {
  double reach = 0.0;
  for (const Chain& c : model.chains) reach = std::max(reach, c.L1 + c.L2);
  return reach;
}

double shortest_forearm(const Model& model) {
  return std::min({model.chains[0].L2, model.chains[1].L2, model.chains[2].L2});
}

Model build_model(const RobotConfig& robot, const ModelConfig& model) {
  Model m;
  const LinkConfig& links = robot.links;
  const bool from_geometry = links.width || links.thickness || links.density;
  if (from_geometry && !(links.width && links.thickness && links.density))
    throw std::invalid_argument("link masses from geometry need width, thickness and density");
  if (!from_geometry && !(links.upper_arm_mass && links.forearm_mass))
    throw std::invalid_argument("give upper_arm_mass and forearm_mass, or width, thickness and density");
  for (int i = 0; i < kNumChains; ++i) {
    Chain& c = m.chains[i];
    c.L1 = robot.upper_arm_length[i];
    c.L2 = robot.forearm_length[i];
    c.rA = robot.base_radius[i];
    c.rB = robot.platform_radius[i];
    c.r = c.rA - c.rB;
    c.theta = robot.chain_angles[i];
    c.cos_theta = std::cos(c.theta);
    c.sin_theta = std::sin(c.theta);
    if (from_geometry) {
      // eq. 77: m_i = h w L_i rho
      const double section = *links.width * *links.thickness * *links.density;
      c.m1 = section * c.L1;
      c.m2 = section * c.L2;
    } else {
      c.m1 = (*links.upper_arm_mass)[i];
      c.m2 = (*links.forearm_mass)[i];
    }
    // eq. 78: a uniform bar pivoting about its end.
    c.I1 = links.upper_arm_inertia ? (*links.upper_arm_inertia)[i] : c.m1 * c.L1 * c.L1 / 3.0;
  }
  const PerChain symmetric_angles = default_chain_angles();
  m.symmetric = true;
  for (int i = 1; i < kNumChains; ++i) {
    const Chain &a = m.chains[0], &b = m.chains[i];
    m.symmetric = m.symmetric && a.L1 == b.L1 && a.L2 == b.L2 && a.rA == b.rA && a.rB == b.rB;
  }
  for (int i = 0; i < kNumChains; ++i) m.symmetric = m.symmetric && robot.chain_angles[i] == symmetric_angles[i];

  m.mp = robot.platform_mass + robot.payload_mass;
  m.gravity = robot.gravity;
  m.external_force = Vec3(robot.external_force[0], robot.external_force[1], robot.external_force[2]);
  m.variant = model.variant;
  m.alpha = model.alpha;
  return m;
}

}  // namespace deltasim
