// The schema of [drive]: the mode, and per arm the motor, the gearbox, the current and position
// loops and the open-loop command, each sub-table refused where the mode does not use it.
#include <tuple>

#include <fmt/format.h>

#include "case_schema.hpp"

namespace deltasim::case_reader {

namespace {

/// How a number is checked before its range: > 0, or >= 0.
enum class Sign { positive, non_negative };

}  // namespace

void read_drive(Section s, DriveConfig& d) {
  if (auto m = s.choice("mode", name_pairs(kDriveModeNames))) d.mode = *m;
  // Each number: its sign, then its physical range (lo, hi, unit); `which` names the arm of an
  // array.
  auto check = [](Section& t, const std::string& key, double x, Sign sign, double lo, double hi, const char* unit,
                  const std::string& which = "") {
    if (sign == Sign::positive ? !(x > 0) : !(x >= 0))
      t.fail(key,
             fmt::format("{}must {}, got {}", which, sign == Sign::positive ? "be positive" : "not be negative", x));
    t.check_range(key, x, lo, hi, unit, which);
  };
  auto positive = [&](Section& t, const std::string& key, double& field, double lo, double hi, const char* unit) {
    field = t.number(key, field);
    check(t, key, field, Sign::positive, lo, hi, unit);
  };
  auto non_negative = [&](Section& t, const std::string& key, double& field, double hi, const char* unit) {
    field = t.number(key, field);
    check(t, key, field, Sign::non_negative, 0, hi, unit);
  };
  // Motor and gearbox numbers: one for all three arms, or an array of one per arm.
  auto assign_per_arm = [](Section& t, const std::string& key, auto& arms, auto field) {
    if (auto v = t.per_motor(key, std::array<double, 3>{arms[0].*field, arms[1].*field, arms[2].*field}))
      for (int i = 0; i < 3; ++i) arms[i].*field = (*v)[i];
  };
  auto per_arm = [&](Section& t, const std::string& key, auto& arms, auto field, Sign sign, double lo, double hi,
                     const char* unit) {
    assign_per_arm(t, key, arms, field);
    for (int i = 0; i < 3; ++i) check(t, key, arms[i].*field, sign, lo, hi, unit, t.arm_prefix(key, i));
  };
  (void)s.string("catalog_file");  // (its entries were written in by name_catalog_entries)
  const char* mode_name = to_string(d.mode);
  // A sub-table the mode does not use is an error rather than silently ignored.
  auto unused = [&](const std::string& key, bool used) {
    if (!used && s.has(key)) s.fail(key, fmt::format("is not used by drive mode {}", mode_name), {"drive.mode"});
  };
  const bool driven = d.mode != DriveMode::none;
  unused("motor", driven);
  unused("gearbox", driven);
  unused("current_loop", driven);
  unused("position_loop", d.mode == DriveMode::position);
  unused("command", d.mode == DriveMode::voltage || d.mode == DriveMode::current);
  {
    Section t = s.sub("motor");
    using M = MotorConfig;
    (void)t.per_motor_string("catalog");
    per_arm(t, "resistance", d.motors, &M::resistance, Sign::positive, 1e-4, 1e3, "ohm");
    per_arm(t, "inductance", d.motors, &M::inductance, Sign::positive, 1e-7, 1, "H");
    per_arm(t, "torque_constant", d.motors, &M::torque_constant, Sign::positive, 1e-4, 100, "N m/A");
    per_arm(t, "back_emf_constant", d.motors, &M::back_emf_constant, Sign::non_negative, 0, 100, "V s/rad");
    per_arm(t, "rotor_inertia", d.motors, &M::rotor_inertia, Sign::non_negative, 0, 1, "kg m^2");
    per_arm(t, "rated_current", d.motors, &M::rated_current, Sign::positive, 1e-3, kMaxCurrent, "A");
    per_arm(t, "max_speed", d.motors, &M::max_speed, Sign::positive, 1e-2, 1e5, "rad/s");
    per_arm(t, "winding_thermal_resistance", d.motors, &M::winding_thermal_resistance, Sign::positive, 1e-4, 1e3,
            "K/W");
    per_arm(t, "winding_time_constant", d.motors, &M::winding_time_constant, Sign::positive, 1e-3, 1e6, "s");
    per_arm(t, "housing_thermal_resistance", d.motors, &M::housing_thermal_resistance, Sign::positive, 1e-4, 1e3,
            "K/W");
    per_arm(t, "housing_time_constant", d.motors, &M::housing_time_constant, Sign::positive, 1e-3, 1e7, "s");
    assign_per_arm(t, "resistance_temperature", d.motors, &M::resistance_temperature);
    assign_per_arm(t, "max_winding_temperature", d.motors, &M::max_winding_temperature);
    for (int i = 0; i < 3; ++i) {
      t.check_range("resistance_temperature", d.motors[i].resistance_temperature, -50, 200, "degC",
                    t.arm_prefix("resistance_temperature", i));
      t.check_range("max_winding_temperature", d.motors[i].max_winding_temperature, 0, 300, "degC",
                    t.arm_prefix("max_winding_temperature", i));
    }
    // The envelope: given per arm or defaulted from Kt (DriveConfig::rated_torque, peak_torque).
    for (auto [key, field] : {std::pair{"rated_torque", &M::rated_torque}, std::pair{"peak_torque", &M::peak_torque}})
      if (auto v = t.per_motor(key))
        for (int i = 0; i < 3; ++i) {
          check(t, key, (*v)[i], Sign::positive, 1e-4, 1e4, "N m", t.arm_prefix(key, i));
          d.motors[i].*field = (*v)[i];
        }
    t.finish();
  }
  {
    Section t = s.sub("gearbox");
    using G = GearboxConfig;
    (void)t.per_motor_string("catalog");
    per_arm(t, "ratio", d.gearboxes, &G::ratio, Sign::positive, 1e-2, 1e4, "");
    assign_per_arm(t, "efficiency", d.gearboxes, &G::efficiency);
    for (int i = 0; i < 3; ++i)
      if (const double eta = d.gearboxes[i].efficiency; !(eta >= 0.5 && eta <= 1))
        t.fail("efficiency", fmt::format("{}must be in [0.5, 1], got {} (below 0.5 a gear self-locks when back-driven, "
                                         "which this model does not describe)",
                                         t.arm_prefix("efficiency", i), eta));
    per_arm(t, "power_smoothing", d.gearboxes, &G::power_smoothing, Sign::positive, 1e-6, 1e4, "W");
    per_arm(t, "viscous", d.gearboxes, &G::viscous, Sign::non_negative, 0, 1e4, "N m s/rad");
    per_arm(t, "coulomb", d.gearboxes, &G::coulomb, Sign::non_negative, 0, 1e4, "N m");
    per_arm(t, "coulomb_speed", d.gearboxes, &G::coulomb_speed, Sign::positive, 1e-6, 1e3, "rad/s");
    per_arm(t, "inertia", d.gearboxes, &G::inertia, Sign::non_negative, 0, 1, "kg m^2");
    for (auto [key, field] : {std::pair{"rated_torque", &G::rated_torque}, std::pair{"peak_torque", &G::peak_torque}})
      if (auto v = t.per_motor(key))
        for (int i = 0; i < 3; ++i) {
          check(t, key, (*v)[i], Sign::positive, 1e-4, 1e6, "N m", t.arm_prefix(key, i));
          d.gearboxes[i].*field = (*v)[i];
        }
    for (int i = 0; i < 3; ++i) {
      const GearboxConfig& g = d.gearboxes[i];
      if (g.rated_torque && g.peak_torque && *g.peak_torque < *g.rated_torque)
        t.fail("peak_torque", fmt::format("{}{} N m is below the rated torque {} N m", t.arm_prefix("peak_torque", i),
                                          *g.peak_torque, *g.rated_torque));
    }
    t.finish();
  }
  {
    Section t = s.sub("current_loop");
    CurrentLoopConfig& c = d.current_loop;
    positive(t, "bandwidth", c.bandwidth, 1.0, 1e7, "rad/s");
    // Gains not given follow the motor and the bandwidth (CurrentLoopConfig's accessors).
    for (auto [key, field, hi, unit] : {std::tuple{"kp", &c.kp, 1e4, "V/A"}, std::tuple{"ki", &c.ki, 1e8, "V/(A s)"}}) {
      if (!t.has(key)) continue;
      double value = 0;
      non_negative(t, key, value, hi, unit);
      *field = value;
    }
    positive(t, "voltage_limit", c.voltage_limit, 1e-2, kMaxVoltage, "V");
    positive(t, "current_limit", c.current_limit, 1e-3, kMaxCurrent, "A");
    if (auto b = t.boolean("back_emf_feedforward")) c.back_emf_feedforward = *b;
    for (const MotorConfig& m : d.motors)
      if (d.mode == DriveMode::position && !(c.proportional_gain(m) > 0 || c.integral_gain(m) > 0))
        t.fail("kp", "kp or ki must be positive");
    t.finish();
  }
  {
    Section t = s.sub("position_loop");
    PositionLoopConfig& p = d.position_loop;
    non_negative(t, "kp", p.kp, kMaxStiffness, "N m/rad");
    non_negative(t, "ki", p.ki, 1e9, "N m/(rad s)");
    non_negative(t, "kd", p.kd, kMaxDamping, "N m s/rad");
    p.velocity_feedforward = t.number("velocity_feedforward", p.velocity_feedforward);
    if (!(p.velocity_feedforward >= 0 && p.velocity_feedforward <= 1))
      t.fail("velocity_feedforward", fmt::format("must be in [0, 1], got {}", p.velocity_feedforward));
    if (auto b = t.boolean("dynamics_feedforward")) p.dynamics_feedforward = *b;
    if (auto b = t.boolean("friction_feedforward")) p.friction_feedforward = *b;
    non_negative(t, "sample_rate", p.sample_rate, 1e6, "Hz");
    t.finish();
  }
  {
    Section t = s.sub("command");
    SignalConfig& c = d.command;
    if (auto k = t.choice("kind", name_pairs(kSignalKindNames))) c.kind = *k;
    if (auto v = t.per_motor("value", c.value)) c.value = *v;
    if (auto v = t.per_motor("slope", c.slope)) c.slope = *v;
    if (auto v = t.per_motor("amplitude", c.amplitude)) c.amplitude = *v;
    // Volts or amperes, by mode: the larger of the two ranges.
    t.check_range("value", c.value, -kMaxVoltage, kMaxVoltage, "(V or A)");
    t.check_range("slope", c.slope, -1e8, 1e8, "(V/s or A/s)");
    t.check_range("amplitude", c.amplitude, -kMaxVoltage, kMaxVoltage, "(V or A)");
    c.time = t.number("time", c.time);
    non_negative(t, "frequency", c.frequency, 1e5, "Hz");
    c.phase = t.number("phase", c.phase);
    t.finish();
  }
  // An envelope that contradicts itself (once the current limit is known for the peak's default).
  {
    Section t = s.sub("motor");
    for (int i = 0; i < 3; ++i) {
      const MotorConfig& m = d.motors[i];
      const double rated = d.rated_torque(i), peak = d.peak_torque(i), kt_rated = m.torque_constant * m.rated_current;
      if (m.rated_torque && rated > 1.1 * kt_rated)
        t.fail("rated_torque",
               fmt::format("{}{} N m is more than 10 % above torque_constant x rated_current = {:.4g} N m",
                           t.arm_prefix("rated_torque", i), rated, kt_rated),
               {"drive.motor.torque_constant", "drive.motor.rated_current"});
      if (peak < rated &&
          (m.rated_torque || m.peak_torque))  // (both defaults: a current limit below the rated current)
        t.fail(
            m.peak_torque ? "peak_torque" : "rated_torque",
            fmt::format("{}peak torque {:.4g} N m is below the rated torque {:.4g} N m{}",
                        t.arm_prefix(m.peak_torque ? "peak_torque" : "rated_torque", i), peak, rated,
                        m.peak_torque ? "" : " (the peak defaults to torque_constant x current_loop.current_limit)"));
    }
  }
  unused("ambient_temperature", driven);
  d.ambient_temperature = s.number("ambient_temperature", d.ambient_temperature);
  s.check_range("ambient_temperature", d.ambient_temperature, -50, 100, "degC");
  for (int i = 0; i < 3; ++i)
    if (!(d.motors[i].max_winding_temperature > d.ambient_temperature))
      s.sub("motor").fail("max_winding_temperature",
                          fmt::format("{}{} degC is not above drive.ambient_temperature = {} degC",
                                      s.sub("motor").arm_prefix("max_winding_temperature", i),
                                      d.motors[i].max_winding_temperature, d.ambient_temperature),
                          {"drive.ambient_temperature"});
  unused("thermal", driven);
  if (auto b = s.boolean("thermal")) d.thermal = *b;
  if (d.thermal && !drive_has_states(d.mode))
    s.fail("thermal",
           "needs the motor current as a state: drive.mode voltage or position (an ideal current source "
           "has no electrical equation for the winding's resistance to enter)",
           {"drive.mode"});
  unused("regenerative_supply", driven);
  if (auto r = s.boolean("regenerative_supply")) d.regenerative_supply = *r;
  s.finish();
}

}  // namespace deltasim::case_reader
