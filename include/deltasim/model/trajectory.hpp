#pragma once
// Planned platform trajectories: rest-to-rest segments between waypoints with a quintic or a
// jerk-limited (double-S) time profile, dwell times, and the built-in pick-and-place cycle.
// Every path is checked against the workspace and the singularity margins before use.
#include <optional>
#include <string>
#include <vector>

#include "deltasim/model/actuation_config.hpp"
#include "deltasim/model/model.hpp"

namespace deltasim {

struct PathPoint {
  Vec3 p, v, a;  ///< platform position [m], velocity [m/s], acceleration [m/s^2]
};

/// Normalised rest-to-rest profile s(tau) on [0, 1] with s(0) = 0, s(1) = 1 and zero rate and
/// acceleration at both ends; returns (s, ds/dtau, d2s/dtau2).
Vec3 motion_profile(const TrajectoryConfig& config, double tau);

class Trajectory {
 public:
  /// Throws std::invalid_argument naming the offending key or waypoint.
  Trajectory(const Model& model, const TrajectoryConfig& config, const Vec3& start);

  PathPoint at(double t) const;  ///< holds the last waypoint after the end
  double end_time() const {
    return segments_.empty() ? 0.0 : segments_.back().t0 + segments_.back().T + segments_.back().dwell;
  }
  const std::vector<Vec3>& waypoints() const { return waypoints_; }  ///< [0] is the start
  /// Index of the waypoint the motion at t heads for (1 .. n).
  int target_at(double t) const;
  /// Times where the motion is not smooth (segment ends, profile phase changes), ascending:
  /// the integrator stops there rather than step across a kink.
  std::vector<double> breakpoints() const;
  /// True when every point of the path lies on the straight segment between two consecutive
  /// waypoints: a profile whose s(tau) stays in [0, 1] and finite, non-negative times.
  bool stays_on_segments() const;

 private:
  struct Segment {
    int to;        ///< index of the target waypoint
    double t0, T;  ///< start and motion time [s]
    double dwell;  ///< rest at the target [s]
  };
  TrajectoryConfig config_;
  std::vector<Vec3> waypoints_;
  std::vector<Segment> segments_;
};

/// When the platform carries robot.payload_mass: for the whole run, or with
/// trajectory.carry_payload, from each pick (the end of a pick dwell) to the next place (the end
/// of the place dwell). The times are those of the Trajectory's segment starts, bit for bit.
struct PayloadSchedule {
  struct Change {
    double t;     ///< [s]
    bool picked;  ///< true: the payload joins the platform; false: it is released
  };
  bool always = true;                 ///< no schedule: the payload is on the platform throughout
  std::vector<double> picks, places;  ///< one of each per cycle, ascending
  /// On the platform just after t (the model the run integrates with from t on).
  bool carried_after(double t) const;
  /// As a sample at t sees it: the model up to and including a change (the run samples at the
  /// change before it applies it), except at the start t0, where the run begins with the
  /// model just after it.
  bool carried_at(double t, double t0 = 0.0) const;
  /// The changes strictly inside (t0, t_end), in time order.
  std::vector<Change> changes(double t0, double t_end) const;
};
PayloadSchedule payload_schedule(const TrajectoryConfig& config);

/// The first waypoint that is unreachable or too close to a singularity, or the first point of
/// a segment that leaves the workspace or crosses a singularity, described; nothing when the
/// whole path is safe.
std::optional<std::string> check_trajectory(const Model& model, const SafetyConfig& safety, const Trajectory& path);

}  // namespace deltasim
