#include "deltasim/model/drive_checks.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace deltasim {

namespace {

// Kt and Ke of a permanent-magnet motor are one constant in SI units; data sheets round and
// measure them apart by a few per cent.
constexpr double kConstantsTolerance = 0.05;
// Gains within this factor of the bandwidth's are a choice; beyond it, likely another motor's.
constexpr double kGainFactor = 3.0;

}  // namespace

std::vector<std::string> drive_warnings(const DriveConfig& d) {
  std::vector<std::string> out;
  if (d.mode == DriveMode::none) return out;
  const MotorConfig& m = d.motor;
  const CurrentLoopConfig& c = d.current_loop;
  const double back_emf = m.back_emf_constant * m.max_speed, drop = m.resistance * c.current_limit;
  if (back_emf + drop > c.voltage_limit)
    out.push_back(fmt::format(
        "drive.motor: at max_speed = {:.4g} rad/s the back-EMF Ke w = {:.4g} V plus R Imax = {:.4g} V need {:.4g} V, above "
        "drive.current_loop.voltage_limit = {:.4g} V: the drive cannot give its peak current at top speed",
        m.max_speed, back_emf, drop, back_emf + drop, c.voltage_limit));
  const double larger = std::max(m.torque_constant, m.back_emf_constant);
  if (larger > 0 && std::abs(m.torque_constant - m.back_emf_constant) > kConstantsTolerance * larger)
    out.push_back(fmt::format(
        "drive.motor: torque_constant = {:.4g} N m/A and back_emf_constant = {:.4g} V s/rad differ by {:.0f} %: in SI units "
        "they are one constant (a Ke in V/krpm is 104.7 times the value in V s/rad)",
        m.torque_constant, m.back_emf_constant, 100 * std::abs(m.torque_constant - m.back_emf_constant) / larger));
  auto check_gain = [&](const char* key, const std::optional<double>& given, double derived, const char* unit,
                        const char* formula) {
    if (!given || derived <= 0 || *given <= 0) return;
    const double ratio = *given / derived;
    if (ratio > kGainFactor || ratio < 1.0 / kGainFactor)
      out.push_back(fmt::format(
          "drive.current_loop.{} = {:.4g} {} is {:.2g} times the {} = {:.4g} {} this motor gives at bandwidth {:.4g} rad/s: "
          "tuned for another motor? Leave kp and ki out to derive them from the motor",
          key, *given, unit, ratio, formula, derived, unit, c.bandwidth));
  };
  check_gain("kp", c.kp, m.inductance * c.bandwidth, "V/A", "L wc");
  check_gain("ki", c.ki, m.resistance * c.bandwidth, "V/(A s)", "R wc");
  return out;
}

}  // namespace deltasim
