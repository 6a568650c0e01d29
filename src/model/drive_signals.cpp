// The command signals of voltage and current mode (drive.command): the voltage or the ideal
// source's current each motor is given as a function of time, and its rate, which the voltage
// an ideal current source applies needs (L di/dt). Apart because they are the drives' only
// open-loop input and are defined by the case, not by the motor or the loops.
#include "deltasim/model/drive_system.hpp"

#include <cmath>
#include <cstddef>
#include <numbers>

namespace deltasim {

double DriveSystem::command(int i, double t) const {
  const SignalConfig& s = config_.command;
  const auto k = static_cast<std::size_t>(i);
  switch (s.kind) {
    case SignalKind::constant:
      return s.value[k];
    case SignalKind::step:
      return t >= s.time ? s.value[k] : 0.0;
    case SignalKind::ramp:
      return s.value[k] + (t > s.time ? s.slope[k] * (t - s.time) : 0.0);
    case SignalKind::sinusoid:
      return s.value[k] + s.amplitude[k] * std::sin(2.0 * std::numbers::pi * s.frequency * t + s.phase);
  }
  return 0.0;
}

double DriveSystem::command_rate(int i, double t) const {
  const SignalConfig& s = config_.command;
  const auto k = static_cast<std::size_t>(i);
  const double w = 2.0 * std::numbers::pi * s.frequency;
  switch (s.kind) {
    case SignalKind::ramp:
      return t > s.time ? s.slope[k] : 0.0;
    case SignalKind::sinusoid:
      return s.amplitude[k] * w * std::cos(w * t + s.phase);
    default:
      return 0.0;
  }
}

}  // namespace deltasim
