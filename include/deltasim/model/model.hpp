#pragma once
// The immutable robot description: geometry, inertia and loads with derived constants.
// Built once from the configuration; every algorithm takes it by const reference.
#include <array>

#include <Eigen/Core>

#include "deltasim/model/robot_config.hpp"

namespace deltasim {

using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat36 = Eigen::Matrix<double, 3, 6>;

/// Coordinate order of q and v: platform (Xp, Yp, Zp), then motor angles (phi1, phi2, phi3).
inline constexpr int kNumCoords = 6;
inline constexpr int kNumChains = 3;
inline constexpr int kPlatform = 0;  ///< offset of (Xp, Yp, Zp) in q
inline constexpr int kArms = 3;      ///< offset of (phi1, phi2, phi3) in q

/// One kinematic chain: shoulder A_i at rA on the base ray theta_i, upper arm A_i B_i, forearm
/// B_i D_i to the platform joint D_i at rB on the same ray from P. Each chain has its own numbers
/// (manufacturing tolerances, asymmetric designs); the symmetric Delta has three equal ones.
struct Chain {
  // geometry [m]
  double L1 = 0;     ///< upper arm |A_i B_i|
  double L2 = 0;     ///< forearm |B_i D_i|
  double rA = 0;     ///< base radius |O A_i|
  double rB = 0;     ///< platform radius |P D_i|
  double r = 0;      ///< rA - rB: the platform offset folded into the base (report eq. 5)
  double theta = 0;  ///< the chain's direction on the base [rad]
  double cos_theta = 1, sin_theta = 0;
  // links
  double m1 = 0;  ///< upper arm mass [kg]
  double m2 = 0;  ///< forearm mass [kg]
  double I1 = 0;  ///< upper arm inertia about the motor axis [kg m^2]
};

struct Model {
  std::array<Chain, 3> chains{};
  /// The three chains' geometry equal (lengths and radii) and at 0, 2pi/3, 4pi/3: closed forms of
  /// the symmetric robot apply (the workspace's hexagonal bound). The link masses may differ.
  bool symmetric = true;

  // inertia
  double mp = 0;               ///< platform mass including payload [kg]
  std::array<double, 3> Jr{};  ///< reflected drive inertia N^2 Jm of arm 1..3 [kg m^2] (0 without drives)

  // loads
  double gravity = 9.81;               ///< [m/s^2] along -Z
  Vec3 external_force = Vec3::Zero();  ///< on the platform [N]

  Variant variant = Variant::lumped;
  double alpha = 0.5;  ///< elbow share of the forearm mass (`lumped`)
};

/// The longest chain stretched out: max_i (L1_i + L2_i) [m].
double longest_reach(const Model& model);
/// The shortest forearm: min_i L2_i [m].
double shortest_forearm(const Model& model);

/// Build the model from configuration (masses from eq. 77 when not given). Throws
/// std::invalid_argument if the configuration is physically meaningless.
Model build_model(const RobotConfig& robot, const ModelConfig& model);
/// The case's model, with the drives' reflected inertia N^2 Jm on each arm.

}  // namespace deltasim

namespace deltasim {
inline Vec3 to_vec3(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }
}  // namespace deltasim
