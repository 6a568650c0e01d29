// The schema of the robot's sections: [robot] (with [robot.links]), [model] and [initial]:
// the mechanism, how it is modelled, and where it starts.
#include <fmt/format.h>

#include "case_schema.hpp"

namespace deltasim::case_reader {

void read_robot(Section s, RobotConfig& r) {
  auto positive = [&](const std::string& key, double fallback) {
    const double x = s.number(key, fallback);
    if (!(x > 0)) s.fail(key, fmt::format("must be positive, got {}", x));
    return x;
  };
  // Geometry: one number for the three chains, or one per chain.
  enum class Sign { above_zero, non_negative, any };
  auto per_chain = [&](Section& t, const std::string& key, PerChain& field, Sign sign, double lo, double hi,
                       const char* unit) {
    if (auto v = t.per_motor(key, field)) field = *v;
    for (int i = 0; i < 3; ++i) {
      const std::string which = t.arm_prefix(key, i);
      if (sign == Sign::above_zero && !(field[i] > 0))
        t.fail(key, fmt::format("{}must be positive, got {}", which, field[i]));
      if (sign == Sign::non_negative && !(field[i] >= 0)) t.fail(key, fmt::format("{}must not be negative", which));
      t.check_range(key, field[i], lo, hi, unit, which);
    }
  };
  per_chain(s, "upper_arm_length", r.upper_arm_length, Sign::above_zero, kMinLength, kMaxLength, "m");
  per_chain(s, "forearm_length", r.forearm_length, Sign::above_zero, kMinLength, kMaxLength, "m");
  per_chain(s, "base_radius", r.base_radius, Sign::above_zero, kMinLength, kMaxLength, "m");
  per_chain(s, "platform_radius", r.platform_radius, Sign::non_negative, 0, kMaxLength, "m");
  // A chain's direction: a full turn either way (a value in degrees, 120, is out of it).
  per_chain(s, "chain_angles", r.chain_angles, Sign::any, -2 * kPi, 2 * kPi, "rad");
  r.platform_mass = positive("platform_mass", r.platform_mass);
  r.payload_mass = s.number("payload_mass", r.payload_mass);
  if (!(r.payload_mass >= 0)) s.fail("payload_mass", "must not be negative");
  r.gravity = s.number("gravity", r.gravity);
  if (!(r.gravity >= 0)) s.fail("gravity", "must not be negative (it acts along -Z)");
  if (auto f = s.vec3("external_force")) r.external_force = *f;
  s.check_range("platform_mass", r.platform_mass, kMinMass, kMaxMass, "kg");
  s.check_range("payload_mass", r.payload_mass, 0, kMaxMass, "kg");
  s.check_range("gravity", r.gravity, 0, 100, "m/s^2");
  s.check_range("external_force", r.external_force, -1e6, 1e6, "N");

  Section l = s.sub("links");
  LinkConfig& k = r.links;
  auto optional_positive = [&](const std::string& key) {
    auto x = l.number(key);
    if (x && !(*x > 0)) l.fail(key, fmt::format("must be positive, got {}", *x));
    return x;
  };
  // The links' masses and inertia: one number for the three chains, or one per chain.
  auto optional_per_chain = [&](const std::string& key, double lo, double hi, const char* unit,
                                std::optional<std::array<double, 3>> fallback = std::nullopt) {
    std::optional<PerChain> v;
    if (auto x = l.per_motor(key, fallback)) v = PerChain(*x);
    if (v)
      for (int i = 0; i < 3; ++i) {
        if (!((*v)[i] > 0)) l.fail(key, fmt::format("{}must be positive, got {}", l.arm_prefix(key, i), (*v)[i]));
        l.check_range(key, (*v)[i], lo, hi, unit, l.arm_prefix(key, i));
      }
    return v;
  };
  k.upper_arm_mass = optional_per_chain("upper_arm_mass", kMinMass, kMaxMass, "kg");
  k.forearm_mass = optional_per_chain("forearm_mass", kMinMass, kMaxMass, "kg");
  k.width = optional_positive("width");
  k.thickness = optional_positive("thickness");
  k.density = optional_positive("density");
  // Its default (eq. 78, m1 L1^2 / 3) is what an element `--set robot.links.upper_arm_inertia[i]` changes.
  std::optional<std::array<double, 3>> bar_inertia;
  if (k.upper_arm_mass || (k.width && k.thickness && k.density)) {
    bar_inertia.emplace();
    for (int i = 0; i < 3; ++i) {
      const double L1 = r.upper_arm_length[i];
      const double m1 = k.upper_arm_mass ? (*k.upper_arm_mass)[i] : *k.width * *k.thickness * *k.density * L1;
      (*bar_inertia)[i] = m1 * L1 * L1 / 3.0;
    }
  }
  k.upper_arm_inertia = optional_per_chain("upper_arm_inertia", 1e-10, 1e5, "kg m^2", bar_inertia);
  auto in_range = [&](const std::string& key, const std::optional<double>& x, double lo, double hi, const char* unit) {
    if (x) l.check_range(key, *x, lo, hi, unit);
  };
  in_range("width", k.width, 1e-4, 1, "m");
  in_range("thickness", k.thickness, 1e-4, 1, "m");
  in_range("density", k.density, 1, 1e5, "kg/m^3");
  const bool direct = k.upper_arm_mass || k.forearm_mass;
  const bool geometric = k.width || k.thickness || k.density;
  if (direct && geometric)
    l.fail(k.width ? "width" : (k.thickness ? "thickness" : "density"),
           "give the link masses either directly (upper_arm_mass, forearm_mass) or from width, thickness and "
           "density, not both");
  if (direct && !(k.upper_arm_mass && k.forearm_mass))
    l.fail(k.upper_arm_mass ? "forearm_mass" : "upper_arm_mass", "missing required key (both masses are needed)");
  if (geometric && !(k.width && k.thickness && k.density))
    l.fail(!k.width ? "width" : (!k.thickness ? "thickness" : "density"),
           "missing required key (masses from geometry need width, thickness and density)");
  if (!direct && !geometric) l.fail("", "give upper_arm_mass and forearm_mass, or width, thickness and density");
  if (geometric) {  // the masses of eq. 77 must be in the range given masses have
    const double section = *k.width * *k.thickness * *k.density;
    for (int i = 0; i < 3; ++i)
      for (const double m : {section * r.upper_arm_length[i], section * r.forearm_length[i]})
        if (!(m >= kMinMass && m <= kMaxMass))
          l.fail("density",
                 fmt::format("gives a link mass of {} kg (width thickness length density), outside [{}, {}] kg", m,
                             kMinMass, kMaxMass));
  }
  l.finish();
  s.finish();
}

void read_model(Section s, ModelConfig& m) {
  if (auto v = s.choice("variant", name_pairs(kVariantNames))) m.variant = *v;
  m.alpha = s.number("alpha", m.alpha);
  if (!(m.alpha >= 0 && m.alpha <= 1)) s.fail("alpha", fmt::format("must be in [0, 1], got {}", m.alpha));
  s.finish();
}

void read_initial(Section s, InitialConfig& initial) {
  initial.phi = s.vec3("phi");
  // An upper arm's angle is within a half turn of the base plane; 30 there is 30 degrees.
  if (initial.phi) s.check_range("phi", *initial.phi, -kPi, kPi, "rad");
  initial.position = s.vec3("position");
  initial.phi_rate = s.vec3("phi_rate");
  initial.platform_velocity = s.vec3("platform_velocity");
  if (initial.phi && initial.position) s.fail("position", "give initial.phi or initial.position, not both");
  if (!initial.phi && !initial.position) s.fail("phi", "missing required key (or give initial.position)");
  if (initial.phi_rate && initial.platform_velocity)
    s.fail("platform_velocity", "give initial.phi_rate or initial.platform_velocity, not both");
  // The robot hangs below its base (z = 0); above it, inverse kinematics finds the mirrored
  // assembly, which forward kinematics (the lower solution) never returns to.
  if (initial.position && !((*initial.position)[2] < 0))
    s.fail("position",
           fmt::format("z = {} m: the platform must be below the base plane (z < 0)", (*initial.position)[2]));
  if (initial.position) s.check_range("position", *initial.position, -kMaxLength, kMaxLength, "m");
  if (initial.phi_rate) s.check_range("phi_rate", *initial.phi_rate, -1e4, 1e4, "rad/s");
  if (initial.platform_velocity) s.check_range("platform_velocity", *initial.platform_velocity, -1e3, 1e3, "m/s");
  s.finish();
}

}  // namespace deltasim::case_reader
