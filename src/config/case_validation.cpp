#include "deltasim/config/case_validation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "deltasim/formulation/initial_state.hpp"
#include "deltasim/model/drive.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/model.hpp"
#include "deltasim/model/safety.hpp"
#include "deltasim/model/statics.hpp"
#include "deltasim/model/trajectory.hpp"

namespace deltasim {

std::string unit_slip_hint(double value, double lo, double hi, const std::string& unit) {
  if (value >= lo && value <= hi) return "";
  // Millimetres for metres and grams for kilograms are the slips a factor of 1000 explains;
  // degrees for radians, a factor of 180 / pi.
  const double meant = value / 1000.0;
  if (meant >= lo && meant <= hi) {
    if (unit == "m") return " m: a length in millimetres? lengths are in metres";
    if (unit == "kg") return " kg: a mass in grams? masses are in kilograms";
  }
  const double radians = value * 3.14159265358979323846 / 180.0;
  if (unit == "rad" && radians >= lo && radians <= hi) return " rad: an angle in degrees? angles are in radians";
  return "";
}

namespace {

/// The first arm whose holding torque needs more current or voltage than the drive allows.
std::optional<KeyedProblem> hold_beyond_limits(const CaseConfig& config, const Vec3& torque, const char* moment) {
  const CurrentLoopConfig& loop = config.drive.current_loop;
  for (int i = 0; i < 3; ++i) {
    const double current = std::abs(torque[i]) / torque_per_ampere(config.drive.arm(i));
    const double voltage = config.drive.motors[i].resistance * current;
    const bool over_current = current > loop.current_limit, over_voltage = voltage > loop.voltage_limit;
    if (!over_current && !over_voltage) continue;
    // A mass typed in grams is the slip that makes a start need 1000 times the current.
    std::string hint;
    const RobotConfig& r = config.robot;
    auto heaviest = [](const std::optional<PerChain>& m) {
      return m ? std::optional<double>(std::max({(*m)[0], (*m)[1], (*m)[2]})) : std::nullopt;
    };
    for (auto [key, mass] : {std::pair{"robot.payload_mass", std::optional<double>(r.payload_mass)},
                             std::pair{"robot.platform_mass", std::optional<double>(r.platform_mass)},
                             std::pair{"robot.links.upper_arm_mass", heaviest(r.links.upper_arm_mass)},
                             std::pair{"robot.links.forearm_mass", heaviest(r.links.forearm_mass)}})
      if (mass && *mass > 20 && *mass / 1000 <= 20) {
        hint = fmt::format(" ({} = {:g} kg: a mass in grams? masses are in kilograms)", key, *mass);
        break;
      }
    return KeyedProblem{
        over_current ? "drive.current_loop.current_limit" : "drive.current_loop.voltage_limit",
        fmt::format("{} cannot be held: arm {}'s holding torque {:.4g} N m at {} needs {:.4g} A{}, above "
                    "the {} limit {:.4g} {}{}",
                    moment, i + 1, torque[i],
                    std::string_view(moment) == "the place" ? "the place point" : "the initial pose", current,
                    over_current ? "" : fmt::format(" and {:.4g} V", voltage), over_current ? "current" : "voltage",
                    over_current ? loop.current_limit : loop.voltage_limit, over_current ? "A" : "V", hint)};
  }
  return std::nullopt;
}

}  // namespace

std::optional<KeyedProblem> check_start_within_drive_limits(const CaseConfig& config) {
  if (config.drive.mode != DriveMode::position) return std::nullopt;
  // The start; where the payload is picked later (trajectory.carry_payload), the pick (the
  // initial pose is the pick point); and the place point with the payload, where the cycle rests
  // there before the run ends.
  const TrajectoryConfig& plan = config.trajectory;
  const double duration = config.simulation.duration;
  const bool picked_later = !payload_schedule(plan).carried_after(0.0);
  std::vector<std::pair<Vec3, const char*>> holds;
  try {
    const Model start = build_model(config), loaded = build_model(config, true);
    const Vec6 q = resolve_initial_pose(start, config.initial).q;
    holds.emplace_back(static_equilibrium(start, q).torque, "the start");
    if (picked_later && plan.dwell_pick < duration)
      holds.emplace_back(static_equilibrium(loaded, q).torque, "the pick");
    const double at_place = plan.dwell_pick + (plan.cycle_time - plan.dwell_pick - plan.dwell_place) / 2;
    if (plan.kind == TrajectoryKind::pick_and_place && plan.dwell_place > 0 && at_place < duration) {
      const Vec3 place = q.head<3>() + plan.across * to_vec3(plan.direction).normalized();
      if (const auto phi = inverse_kinematics(loaded, place))
        holds.emplace_back(static_equilibrium(loaded, (Vec6() << place, *phi).finished()).torque, "the place");
    }
  } catch (const std::exception&) {
    return std::nullopt;  // the pose's own check says what is wrong
  }
  for (const auto& [torque, moment] : holds)
    if (auto problem = hold_beyond_limits(config, torque, moment)) return problem;
  return std::nullopt;
}

std::optional<std::string> check_initial_pose(const CaseConfig& config) {
  try {
    const Model model = build_model(config);
    const MechanicalPose pose = resolve_initial_pose(model, config.initial);
    if (auto problem = singularity_violation(model, config.safety, pose.q))
      return "the initial pose is at or near a " + *problem;
  } catch (const std::invalid_argument& e) {
    return std::string(e.what());
  }
  return std::nullopt;
}

std::optional<std::string> check_planned_trajectory(const CaseConfig& config) {
  if (config.trajectory.kind == TrajectoryKind::none) return std::nullopt;
  try {
    const Model model = build_model(config);
    const MechanicalPose pose = resolve_initial_pose(model, config.initial);
    const Trajectory path(model, config.trajectory, pose.q.head<3>());
    return check_trajectory(model, config.safety, path);
  } catch (const std::invalid_argument& e) {
    return std::string(e.what());
  }
}

}  // namespace deltasim
