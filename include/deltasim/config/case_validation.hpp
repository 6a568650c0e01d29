#pragma once
// Checks of a parsed case: a number that looks like it was given in the wrong unit, and (with
// the model) the initial pose assembles, its velocity is defined, and it is clear of the serial
// and parallel singularities.
#include <optional>
#include <string>

#include "deltasim/config/case_config.hpp"

namespace deltasim {

/// For a value outside [lo, hi] `unit` that would be inside in the unit a user may have meant
/// instead (millimetres for "m", grams for "kg"): " <unit>: a length in millimetres? lengths are
/// in metres" (or the mass's words), to follow "got <value>". Empty otherwise.
std::string unit_slip_hint(double value, double lo, double hi, const std::string& unit);

/// A description of what is wrong with the initial pose, or nothing.
std::optional<std::string> check_initial_pose(const CaseConfig& config);

/// A start the drives cannot hold (drive.mode position): the current the holding torque at the
/// initial pose needs, or the voltage R i of that current, above the drive's limit. The key to
/// name and the message (arm, need, limit, and a units hint for a mass 1000 times too large).
struct KeyedProblem {
  std::string key;  ///< dotted, e.g. "drive.current_loop.current_limit"
  std::string message;
};
std::optional<KeyedProblem> check_start_within_drive_limits(const CaseConfig& config);

/// What is wrong with the case's trajectory (an unreachable or singular waypoint, a path that
/// leaves the workspace or crosses a singularity), or nothing.
std::optional<std::string> check_planned_trajectory(const CaseConfig& config);

}  // namespace deltasim
