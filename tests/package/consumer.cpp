// Uses the installed library: build the report's robot and check its holding torque.
#include <cmath>
#include <cstdio>

#include <deltasim/model/kinematics.hpp>
#include <deltasim/model/statics.hpp>
#include <deltasim/version.hpp>

int main() {
  deltasim::RobotConfig robot;
  robot.links.upper_arm_mass = 0.103;
  robot.links.forearm_mass = 0.124;
  const deltasim::Model model = deltasim::build_model(robot, deltasim::ModelConfig{});
  const auto q = deltasim::pose_from_angles(model, deltasim::Vec3(0.5, 0.5, 0.5));
  if (!q) return 1;
  const double tau = deltasim::static_equilibrium(model, *q).torque[0];
  std::printf("deltasim %s: holding torque %.12f N m\n", deltasim::kVersion, tau);
  return std::abs(tau + 2.228214890990) < 1e-9 ? 0 : 1;
}
