#include "deltasim/simulation/case_warnings.hpp"

#include <algorithm>
#include <numeric>

#include <fmt/format.h>

namespace deltasim {

double planned_trajectory_time(const TrajectoryConfig& t) {
  switch (t.kind) {
    case TrajectoryKind::none:
      return 0.0;
    case TrajectoryKind::pick_and_place:
      return t.cycles * t.cycle_time;
    case TrajectoryKind::waypoints:
      return std::accumulate(t.durations.begin(), t.durations.end(), 0.0) +
             std::accumulate(t.dwell.begin(), t.dwell.end(), 0.0);
  }
  return 0.0;
}

namespace {

bool follows_trajectory(const CaseConfig& c) {
  if (c.drive.mode != DriveMode::none) return c.drive.mode == DriveMode::position;
  return std::any_of(c.input.motors.begin(), c.input.motors.end(),
                     [](const MotorInputConfig& m) { return m.kind == InputKind::tracking; });
}

/// "hold", or "hold, hold, pd" when the motors differ.
std::string input_kinds(const InputConfig& in) {
  const auto& m = in.motors;
  if (m[0].kind == m[1].kind && m[1].kind == m[2].kind) return to_string(m[0].kind);
  return fmt::format("{}, {}, {}", to_string(m[0].kind), to_string(m[1].kind), to_string(m[2].kind));
}

}  // namespace

std::vector<std::string> case_warnings(const CaseConfig& c, CaseUse use) {
  std::vector<std::string> out;
  if (c.trajectory.kind == TrajectoryKind::none) return out;
  if (use == CaseUse::run && !follows_trajectory(c)) {
    const std::string who = c.drive.mode == DriveMode::none ? fmt::format("input kind {}", input_kinds(c.input))
                                                            : fmt::format("drive mode {}", to_string(c.drive.mode));
    const std::string fix =
        c.drive.mode == DriveMode::none
            ? "set input.kind = \"tracking\" (torque mode) or drive.mode = \"position\" to follow it"
            : "set drive.mode = \"position\" to follow it";
    out.push_back(fmt::format(
        "the case plans a [trajectory] but {} does not follow it (only deltasim inverse uses it): {}", who, fix));
    return out;  // the duration checks below are about a motion that is followed
  }
  const double motion = planned_trajectory_time(c.trajectory), duration = c.simulation.duration;
  // A little slack: durations typed as the sum of the segments may differ in the last bits.
  const double slack = 1e-9 * std::max(1.0, motion);
  if (duration < motion - slack) {
    out.push_back(
        fmt::format("simulation.duration = {:.6g} s is shorter than the trajectory ({:.6g} s): the motion is cut "
                    "at {:.6g} s",
                    duration, motion, duration));
  } else if (const double hold = duration - motion; hold > 0.5 * motion && hold > 0.1) {
    // Some time after the motion is for settling; more than half the motion again is mostly waiting.
    out.push_back(
        fmt::format("simulation.duration = {:.6g} s is {:.6g} s longer than the trajectory ({:.6g} s): the "
                    "reference holds its last point for the last {:.0f} % of the run",
                    duration, hold, motion, 100.0 * hold / duration));
  }
  return out;
}

}  // namespace deltasim
