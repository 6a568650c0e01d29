#pragma once
// The robot's settings, owned by the model layer: geometry, masses, model variant, the initial
// pose and the singularity margins, with their defaults and units. build_model() reads them.
#include "deltasim/enum_names.hpp"
#include <array>
#include <optional>

namespace deltasim {

using Vec3Config = std::array<double, 3>;

/// Link masses: given directly or computed from bar geometry and density (report eq. 77).
struct LinkConfig {
  std::optional<double> upper_arm_mass;     ///< m1 [kg]
  std::optional<double> forearm_mass;       ///< m2 [kg]
  std::optional<double> width;              ///< bar width w [m] (eq. 77)
  std::optional<double> thickness;          ///< bar thickness h [m] (eq. 77)
  std::optional<double> density;            ///< material density rho [kg/m^3] (eq. 77)
  std::optional<double> upper_arm_inertia;  ///< I1 about the motor axis [kg m^2]; default m1 L1^2 / 3
};

struct RobotConfig {
  double upper_arm_length = 0.5;   ///< L1 = |A_i B_i| [m]
  double forearm_length = 0.6;     ///< L2 = |B_i D_i| [m]
  double base_radius = 0.1;        ///< rA = |O A_i| [m]
  double platform_radius = 0.05;   ///< rB = |P D_i| [m]
  double platform_mass = 0.5;      ///< mp [kg]
  double payload_mass = 0.0;       ///< added to mp [kg]
  double gravity = 9.81;           ///< along -Z [m/s^2]
  Vec3Config external_force{0.0, 0.0, 0.0};  ///< constant force on the platform [N]
  LinkConfig links;
};

enum class Variant { seed, lumped, rod };
inline constexpr EnumNames<Variant, 3> kVariantNames{{{"seed", Variant::seed}, {"lumped", Variant::lumped}, {"rod", Variant::rod}}};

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
