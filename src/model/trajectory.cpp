#include "deltasim/model/trajectory.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/reach.hpp"
#include "deltasim/model/safety.hpp"
#include "deltasim/model/segment_clearance.hpp"

namespace deltasim {
namespace {

/// Double-S (jerk-limited) profile on [0, 1]: piecewise-constant jerk +J, 0, -J, 0 (cruise),
/// -J, 0, +J, integrated exactly and scaled so that s(1) = 1.
Vec3 double_s(double ta, double tj, double tau) {
  const std::array<double, 7> duration{tj, ta - 2 * tj, tj, 1 - 2 * ta, tj, ta - 2 * tj, tj};
  const std::array<double, 7> jerk{1, 0, -1, 0, -1, 0, 1};
  // Integrate with unit jerk to find the scale, then evaluate.
  auto advance = [](Vec3 x, double j, double d) {  // x = (s, v, a)
    return Vec3(x[0] + x[1] * d + x[2] * d * d / 2 + j * d * d * d / 6, x[1] + x[2] * d + j * d * d / 2, x[2] + j * d);
  };
  Vec3 end = Vec3::Zero();
  for (int k = 0; k < 7; ++k) end = advance(end, jerk[k], duration[k]);
  Vec3 x = Vec3::Zero();
  double start = 0;
  for (int k = 0; k < 7; ++k) {
    if (tau <= start + duration[k] || k == 6) {
      const Vec3 y = advance(x, jerk[k], std::min(tau - start, duration[k]));
      return y / end[0];
    }
    x = advance(x, jerk[k], duration[k]);
    start += duration[k];
  }
  return x / end[0];
}

/// Every segment of the path shown clear by segment_clear, each distinct one once.
bool path_clear(const Model& model, const SafetyConfig& safety, const Trajectory& path) {
  if (!path.stays_on_segments()) return false;
  const auto& w = path.waypoints();
  if (w.size() == 1) return segment_clear(model, safety, w[0], w[0]);
  std::vector<std::pair<Vec3, Vec3>> shown;
  for (std::size_t k = 1; k < w.size(); ++k) {
    const auto same = [&](const std::pair<Vec3, Vec3>& s) {
      return (s.first == w[k - 1] && s.second == w[k]) || (s.first == w[k] && s.second == w[k - 1]);
    };
    if (std::any_of(shown.begin(), shown.end(), same)) continue;
    if (!segment_clear(model, safety, w[k - 1], w[k])) return false;
    shown.emplace_back(w[k - 1], w[k]);
  }
  return true;
}

/// The pick-and-place cycle's timing: a pick dwell at the start point, up, across and down to
/// the place point, the place dwell there, and back; each cycle lasts cycle_time. The Trajectory
/// and the payload schedule both take their times from here, summed in the same order, so that
/// a pick or a place falls exactly on a segment's start.
struct CycleTiming {
  double lead = 0;                       ///< the first cycle's pick dwell, before any motion [s]
  std::vector<double> durations, dwell;  ///< per segment, 6 per cycle
};

CycleTiming cycle_timing(const TrajectoryConfig& config) {
  CycleTiming out;
  const double motion = config.cycle_time - config.dwell_pick - config.dwell_place;
  const double half = motion / 2, vertical = config.vertical_fraction * half;
  const double horizontal = half - 2 * vertical;
  out.lead = config.dwell_pick;
  for (int c = 0; c < config.cycles; ++c) {
    const double back_home = c + 1 < config.cycles ? config.dwell_pick : 0.0;  // the next cycle's pick
    for (double d : {vertical, horizontal, vertical, vertical, horizontal, vertical}) out.durations.push_back(d);
    for (double d : {0.0, 0.0, config.dwell_place, 0.0, 0.0, back_home}) out.dwell.push_back(d);
  }
  return out;
}

}  // namespace

Vec3 motion_profile(const TrajectoryConfig& config, double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  if (config.profile == ProfileKind::double_s)
    return double_s(config.accel_fraction, config.jerk_fraction * config.accel_fraction, tau);
  const double t2 = tau * tau, t3 = t2 * tau;
  return {10 * t3 - 15 * t3 * tau + 6 * t3 * t2, 30 * t2 - 60 * t3 + 30 * t2 * t2, 60 * tau - 180 * t2 + 120 * t3};
}

PayloadSchedule payload_schedule(const TrajectoryConfig& config) {
  PayloadSchedule out;
  if (!config.carry_payload || config.kind != TrajectoryKind::pick_and_place) return out;
  out.always = false;
  const CycleTiming timing = cycle_timing(config);
  double t = timing.lead;
  for (std::size_t k = 0; k < timing.durations.size(); ++k) {
    if (k % 6 == 0) out.picks.push_back(t);   // the pick dwell ends: lift off with the payload
    if (k % 6 == 3) out.places.push_back(t);  // the place dwell ends: rise without it
    t += timing.durations[k] + timing.dwell[k];
  }
  return out;
}

bool PayloadSchedule::carried_after(double t) const {
  if (always) return true;
  for (std::size_t c = 0; c < picks.size(); ++c)
    if (t >= picks[c] && t < places[c]) return true;
  return false;
}

bool PayloadSchedule::carried_at(double t, double t0) const {
  if (always || t == t0) return carried_after(t);
  for (std::size_t c = 0; c < picks.size(); ++c)
    if (t > picks[c] && t <= places[c]) return true;
  return false;
}

std::vector<PayloadSchedule::Change> PayloadSchedule::changes(double t0, double t_end) const {
  std::vector<Change> out;
  for (std::size_t c = 0; c < picks.size(); ++c) {
    if (picks[c] > t0 && picks[c] < t_end) out.push_back({picks[c], true});
    if (places[c] > t0 && places[c] < t_end) out.push_back({places[c], false});
  }
  std::sort(out.begin(), out.end(), [](const Change& a, const Change& b) { return a.t < b.t; });
  return out;
}

Trajectory::Trajectory(const Model& model, const TrajectoryConfig& config, const Vec3& start) : config_(config) {
  waypoints_.push_back(start);
  std::vector<double> durations, dwell;
  double t = 0;
  if (config.kind == TrajectoryKind::pick_and_place) {
    if (!(config.cycle_time > 0)) throw std::invalid_argument("trajectory.cycle_time must be positive");
    const Vec3 dir = to_vec3(config.direction).normalized();
    const Vec3 up(0, 0, config.lift);
    const Vec3 far = start + config.across * dir;
    for (int c = 0; c < config.cycles; ++c)
      for (const Vec3& target : std::array<Vec3, 6>{start + up, far + up, far, far + up, start + up, start})
        waypoints_.push_back(target);
    CycleTiming timing = cycle_timing(config);
    durations = std::move(timing.durations);
    dwell = std::move(timing.dwell);
    t = timing.lead;
  } else {
    const bool joint = !config.waypoints_phi.empty();
    const auto& targets = joint ? config.waypoints_phi : config.waypoints;
    for (std::size_t k = 0; k < targets.size(); ++k) {
      Vec3 p = to_vec3(targets[k]);
      if (joint) {
        const auto fk = forward_kinematics(model, p);
        if (!fk)
          throw std::invalid_argument(fmt::format("trajectory: waypoint {} phi = ({}, {}, {}) rad cannot be assembled",
                                                  k + 1, p[0], p[1], p[2]));
        p = *fk;
      } else if (config.relative) {
        p += start;
      }
      waypoints_.push_back(p);
    }
    durations = config.durations;
    dwell = config.dwell.empty() ? std::vector<double>(durations.size(), 0.0) : config.dwell;
  }
  for (std::size_t k = 0; k < durations.size(); ++k) {
    segments_.push_back({static_cast<int>(k + 1), t, durations[k], dwell[k]});
    t += durations[k] + dwell[k];
  }
}

PathPoint Trajectory::at(double t) const {
  PathPoint out{waypoints_.back(), Vec3::Zero(), Vec3::Zero()};
  for (const Segment& s : segments_) {
    if (t >= s.t0 + s.T + s.dwell) continue;
    const Vec3& from = waypoints_[s.to - 1];
    const Vec3& to = waypoints_[s.to];
    if (t >= s.t0 + s.T) return {to, Vec3::Zero(), Vec3::Zero()};
    if (t <= s.t0) return {from, Vec3::Zero(), Vec3::Zero()};  // at rest before it starts (a leading dwell)
    const Vec3 prof = motion_profile(config_, (t - s.t0) / s.T);
    const Vec3 d = to - from;
    return {from + prof[0] * d, prof[1] / s.T * d, prof[2] / (s.T * s.T) * d};
  }
  return out;
}

std::vector<double> Trajectory::breakpoints() const {
  std::vector<double> fractions{0.0, 1.0};
  if (config_.profile == ProfileKind::double_s) {
    const double ta = config_.accel_fraction, tj = config_.jerk_fraction * ta;
    fractions = {0.0, tj, ta - tj, ta, 1 - ta, 1 - ta + tj, 1 - tj, 1.0};
  }
  std::vector<double> out;
  for (const Segment& s : segments_) {
    for (double f : fractions) out.push_back(s.t0 + f * s.T);
    out.push_back(s.t0 + s.T + s.dwell);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

bool Trajectory::stays_on_segments() const {
  // Both profiles rise monotonically from 0 to 1 (double_s when its phases have non-negative lengths).
  if (config_.profile == ProfileKind::double_s && !(config_.accel_fraction > 0 && config_.accel_fraction <= 0.5 &&
                                                    config_.jerk_fraction > 0 && config_.jerk_fraction <= 0.5))
    return false;
  return std::isfinite(end_time()) && std::all_of(segments_.begin(), segments_.end(), [](const Segment& s) {
           return std::isfinite(s.t0) && s.T > 0 && s.dwell >= 0;
         });
}

int Trajectory::target_at(double t) const {
  for (const Segment& s : segments_)
    if (t < s.t0 + s.T + s.dwell) return s.to;
  return static_cast<int>(waypoints_.size()) - 1;
}

std::optional<std::string> check_trajectory(const Model& model, const SafetyConfig& safety, const Trajectory& path) {
  // Waypoints first, so the message names the target the user wrote.
  const auto& w = path.waypoints();
  for (std::size_t k = 1; k < w.size(); ++k) {
    const auto phi = inverse_kinematics(model, w[k]);
    if (!phi)
      return fmt::format("trajectory: waypoint {} at ({:.6g}, {:.6g}, {:.6g}) m is outside the workspace: {}", k,
                         w[k].x(), w[k].y(), w[k].z(), out_of_reach_reason(model, w[k]));
    if (auto v = singularity_violation(model, safety, (Vec6() << w[k], *phi).finished()))
      return fmt::format("trajectory: waypoint {} at ({:.6g}, {:.6g}, {:.6g}) m is at or near a {}", k, w[k].x(),
                         w[k].y(), w[k].z(), *v);
  }
  // Then the path between them. Every point of it lies on a straight segment between two
  // waypoints, and what is checked depends on the point alone: bounds that show each distinct
  // segment clear (the cycle's legs repeat) accept the path at a small share of the scan's cost.
  if (path_clear(model, safety, path)) return std::nullopt;
  // Otherwise the scan decides and says where: sampled finely enough to catch a crossing.
  const double end = path.end_time();
  // Every 0.1 ms, at least 2000 and at most 200 000 points (a fuzzer found hour-long segments).
  const int samples = static_cast<int>(std::clamp(end / 1e-4, 2000.0, 200000.0));
  for (int k = 0; k <= samples; ++k) {
    const double t = end * k / samples;
    const PathPoint pt = path.at(t);
    const auto phi = inverse_kinematics(model, pt.p);
    if (!phi)
      return fmt::format(
          "trajectory: the path from waypoint {} to waypoint {} leaves the workspace at t = {:.6g} s, "
          "p = ({:.6g}, {:.6g}, {:.6g}) m: {}",
          path.target_at(t) - 1, path.target_at(t), t, pt.p.x(), pt.p.y(), pt.p.z(), out_of_reach_reason(model, pt.p));
    if (auto v = singularity_violation(model, safety, (Vec6() << pt.p, *phi).finished()))
      return fmt::format(
          "trajectory: the path from waypoint {} to waypoint {} crosses a {} at t = {:.6g} s, "
          "p = ({:.6g}, {:.6g}, {:.6g}) m",
          path.target_at(t) - 1, path.target_at(t), *v, t, pt.p.x(), pt.p.y(), pt.p.z());
  }
  return std::nullopt;
}

}  // namespace deltasim
