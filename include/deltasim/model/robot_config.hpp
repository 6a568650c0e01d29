#pragma once
// The robot's settings, owned by the model layer: geometry, masses, model variant, the initial
// pose and the singularity margins, with their defaults and units. build_model() reads them.
#include <array>
#include <optional>
#include "deltasim/enum_names.hpp"

namespace deltasim {

using Vec3Config = std::array<double, 3>;

/// One value per kinematic chain i = 0, 1, 2 (the chain of motor phi_{i+1}); a single number
/// stands for all three, so that a symmetric robot is written as before.
struct PerChain : std::array<double, 3> {
  PerChain(double x = 0.0) : std::array<double, 3>{x, x, x} {}  // NOLINT(google-explicit-constructor)
  PerChain(double a, double b, double c) : std::array<double, 3>{a, b, c} {}
  PerChain(const std::array<double, 3>& a) : std::array<double, 3>(a) {}  // NOLINT(google-explicit-constructor)
  /// True when the three chains agree (the symmetric robot).
  bool uniform() const { return (*this)[0] == (*this)[1] && (*this)[1] == (*this)[2]; }
};

/// Link masses: given directly or computed from bar geometry and density (report eq. 77).
struct LinkConfig {
  std::optional<PerChain> upper_arm_mass;     ///< m1 [kg]
  std::optional<PerChain> forearm_mass;       ///< m2 [kg]
  std::optional<double> width;                ///< bar width w [m] (eq. 77)
  std::optional<double> thickness;            ///< bar thickness h [m] (eq. 77)
  std::optional<double> density;              ///< material density rho [kg/m^3] (eq. 77)
  std::optional<PerChain> upper_arm_inertia;  ///< I1 about the motor axis [kg m^2]; default m1 L1^2 / 3
};

/// 0, 2 pi / 3, 4 pi / 3: the symmetric Delta.
PerChain default_chain_angles();

struct RobotConfig {
  PerChain upper_arm_length = 0.5;  ///< L1 = |A_i B_i| [m]
  PerChain forearm_length = 0.6;    ///< L2 = |B_i D_i| [m]
  PerChain base_radius = 0.1;       ///< rA = |O A_i| [m]
  PerChain platform_radius = 0.05;  ///< rB = |P D_i| [m]
  /// theta_i: each chain's direction on the base, from +X towards +Y [rad]; the platform joint D_i
  /// lies on the same ray from P as A_i from O.
  PerChain chain_angles = default_chain_angles();
  double platform_mass = 0.5;                ///< mp [kg]
  double payload_mass = 0.0;                 ///< added to mp [kg]
  double gravity = 9.81;                     ///< along -Z [m/s^2]
  Vec3Config external_force{0.0, 0.0, 0.0};  ///< constant force on the platform [N]
  LinkConfig links;
};

enum class Variant { seed, lumped, rod };
inline constexpr EnumNames<Variant, 3> kVariantNames{
    {{"seed", Variant::seed}, {"lumped", Variant::lumped}, {"rod", Variant::rod}}};

struct ModelConfig {
  Variant variant = Variant::lumped;
  double alpha = 0.5;  ///< fraction of the forearm mass lumped at the elbow (`lumped`)
};

/// Initial pose and velocity; exactly one of each pair may be given.
struct InitialConfig {
  std::optional<Vec3Config> phi;                ///< motor angles [rad]
  std::optional<Vec3Config> position;           ///< platform position p [m]
  std::optional<Vec3Config> phi_rate;           ///< motor rates [rad/s]
  std::optional<Vec3Config> platform_velocity;  ///< platform velocity p' [m/s]
};

struct SafetyConfig {
  double serial_margin = 1e-3;    ///< min |forearm . elbow direction| / (L1 L2) allowed
  double parallel_margin = 1e-3;  ///< min |det(forearm directions)| allowed
};

const char* to_string(Variant v);

}  // namespace deltasim
