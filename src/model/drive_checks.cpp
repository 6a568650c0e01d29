#include "deltasim/model/drive_checks.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>

namespace deltasim {

namespace {

// Kt and Ke of a permanent-magnet motor are one constant in SI units; data sheets round and
// measure them apart by a few per cent.
constexpr double kConstantsTolerance = 0.05;
// Gains within this factor of the bandwidth's are a choice; beyond it, likely another motor's.
constexpr double kGainFactor = 3.0;

/// One check of one arm's motor: its finding ("" when none); `arm` names the arm in the text
/// ("" when the finding holds for every arm alike).
using MotorCheck = std::function<std::string(const MotorConfig& m, const std::string& arm)>;

std::vector<MotorCheck> motor_checks(const CurrentLoopConfig& c) {
  std::vector<MotorCheck> checks;
  checks.push_back([&c](const MotorConfig& m, const std::string& arm) -> std::string {
    const double back_emf = m.back_emf_constant * m.max_speed, drop = m.resistance * c.current_limit;
    if (back_emf + drop <= c.voltage_limit) return "";
    return fmt::format(
        "drive.motor{}: at max_speed = {:.4g} rad/s the back-EMF Ke w = {:.4g} V plus R Imax = {:.4g} V need {:.4g} V, "
        "above "
        "drive.current_loop.voltage_limit = {:.4g} V: the drive cannot give its peak current at top speed",
        arm, m.max_speed, back_emf, drop, back_emf + drop, c.voltage_limit);
  });
  checks.push_back([](const MotorConfig& m, const std::string& arm) -> std::string {
    const double larger = std::max(m.torque_constant, m.back_emf_constant);
    if (!(larger > 0 && std::abs(m.torque_constant - m.back_emf_constant) > kConstantsTolerance * larger)) return "";
    return fmt::format(
        "drive.motor{}: torque_constant = {:.4g} N m/A and back_emf_constant = {:.4g} V s/rad differ by {:.0f} %: in "
        "SI units "
        "they are one constant (a Ke in V/krpm is 104.7 times the value in V s/rad)",
        arm, m.torque_constant, m.back_emf_constant, 100 * std::abs(m.torque_constant - m.back_emf_constant) / larger);
  });
  auto gain = [&c](const char* key, const std::optional<double>& given, double MotorConfig::*constant, const char* unit,
                   const char* formula) {
    return [&c, key, &given, constant, unit, formula](const MotorConfig& m, const std::string& arm) -> std::string {
      const double derived = m.*constant * c.bandwidth;
      if (!given || derived <= 0 || *given <= 0) return "";
      const double ratio = *given / derived;
      if (ratio <= kGainFactor && ratio >= 1.0 / kGainFactor) return "";
      return fmt::format(
          "drive.current_loop.{} = {:.4g} {} is {:.2g} times the {} = {:.4g} {} this motor{} gives at bandwidth {:.4g} "
          "rad/s: tuned for another motor? Leave kp and ki out to derive them from the motor",
          key, *given, unit, ratio, formula, derived, unit, arm, c.bandwidth);
    };
  };
  checks.push_back(gain("kp", c.kp, &MotorConfig::inductance, "V/A", "L wc"));
  checks.push_back(gain("ki", c.ki, &MotorConfig::resistance, "V/(A s)", "R wc"));
  return checks;
}

}  // namespace

std::vector<std::string> said_per_arm(const std::function<std::string(int i, const std::string& arm)>& say) {
  const std::array<std::string, 3> plain = {say(0, ""), say(1, ""), say(2, "")};
  if (plain[0] == plain[1] && plain[1] == plain[2])
    return plain[0].empty() ? std::vector<std::string>{} : std::vector<std::string>{plain[0]};
  std::vector<std::string> out;
  for (int i = 0; i < 3; ++i)
    if (!plain[i].empty()) out.push_back(say(i, fmt::format(" (arm {})", i + 1)));
  return out;
}

std::vector<std::string> drive_warnings(const DriveConfig& d) {
  std::vector<std::string> out;
  if (d.mode == DriveMode::none) return out;
  for (const MotorCheck& check : motor_checks(d.current_loop))
    for (std::string& w : said_per_arm([&](int i, const std::string&arm) { return check(d.motors[i], arm); }))
      out.push_back(std::move(w));
  return out;
}

}  // namespace deltasim
