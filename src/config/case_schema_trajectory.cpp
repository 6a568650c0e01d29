// The schema of [trajectory]: waypoints (in task or joint space) or a pick-and-place cycle, and
// the motion profile. Whether the path is reachable is checked later, with the model.
#include <algorithm>

#include <fmt/format.h>

#include "case_schema.hpp"
#include "deltasim/model/model.hpp"

namespace deltasim::case_reader {

void read_trajectory(Section s, TrajectoryConfig& c) {
  if (auto k = s.choice("kind", name_pairs(kTrajectoryKindNames))) c.kind = *k;
  if (auto p = s.choice("profile", name_pairs(kProfileKindNames))) c.profile = *p;
  c.accel_fraction = s.number("accel_fraction", c.accel_fraction);
  if (!(c.accel_fraction > 0 && c.accel_fraction <= 0.5)) s.fail("accel_fraction", "must be in (0, 0.5]");
  c.jerk_fraction = s.number("jerk_fraction", c.jerk_fraction);
  if (!(c.jerk_fraction > 0 && c.jerk_fraction <= 0.5)) s.fail("jerk_fraction", "must be in (0, 0.5]");
  if (auto r = s.boolean("relative")) c.relative = *r;
  if (auto w = s.vec3_list("waypoints")) c.waypoints = *w;
  if (auto w = s.vec3_list("waypoints_phi")) c.waypoints_phi = *w;
  if (auto d = s.number_list("durations")) c.durations = *d;
  if (auto d = s.number_list("dwell")) c.dwell = *d;
  c.cycle_time = s.number("cycle_time", c.cycle_time);
  c.lift = s.number("lift", c.lift);
  c.across = s.number("across", c.across);
  if (auto d = s.vec3("direction")) c.direction = *d;
  c.vertical_fraction = s.number("vertical_fraction", c.vertical_fraction);
  if (auto n = s.integer("cycles")) c.cycles = static_cast<int>(*n);
  c.dwell_pick = s.number("dwell_pick", c.dwell_pick);
  c.dwell_place = s.number("dwell_place", c.dwell_place);
  if (auto b = s.boolean("carry_payload")) c.carry_payload = *b;
  // These checks read the kind and the waypoints too: a --set of one of them is the place.
  const std::vector<std::string> kind = {"trajectory.kind"};
  const std::vector<std::string> targets = {"trajectory.kind", "trajectory.waypoints", "trajectory.waypoints_phi"};
  if (c.kind == TrajectoryKind::waypoints) {
    if (!c.waypoints.empty() && !c.waypoints_phi.empty())
      s.fail("waypoints_phi", "give waypoints or waypoints_phi, not both");
    const std::size_t n = std::max(c.waypoints.size(), c.waypoints_phi.size());
    if (n == 0) s.fail("waypoints", "missing required key (or waypoints_phi)", kind);
    if (c.durations.size() != n)
      s.fail("durations", fmt::format("needs one duration per waypoint ({}), got {}", n, c.durations.size()), targets);
    for (double d : c.durations)
      if (!(d > 0)) s.fail("durations", "every duration must be positive");
    if (!c.dwell.empty() && c.dwell.size() != n)
      s.fail("dwell", fmt::format("needs one dwell time per waypoint ({})", n), targets);
    for (double d : c.dwell)
      if (!(d >= 0)) s.fail("dwell", "dwell times must not be negative");
  }
  if (c.kind == TrajectoryKind::pick_and_place) {
    if (!(c.cycle_time > 0)) s.fail("cycle_time", "must be positive");
    if (!(c.lift >= 0) || !(c.across >= 0)) s.fail(c.lift >= 0 ? "across" : "lift", "must not be negative");
    if (!(c.vertical_fraction > 0 && c.vertical_fraction < 0.5)) s.fail("vertical_fraction", "must be in (0, 0.5)");
    if (c.cycles < 1 || c.cycles > 10000) s.fail("cycles", "must be 1 to 10000");
    if (!(to_vec3(c.direction).norm() > 0)) s.fail("direction", "must not be zero");
    for (const auto& [key, value] : {std::pair{"dwell_pick", c.dwell_pick}, std::pair{"dwell_place", c.dwell_place}})
      if (!(value >= 0)) s.fail(key, "must not be negative");
    if (!(c.dwell_pick + c.dwell_place < c.cycle_time))
      s.fail(c.dwell_place > 0 ? "dwell_place" : "dwell_pick",
             fmt::format(
                 "the dwells ({:g} s + {:g} s) leave no time to move in a cycle_time of {:g} s: they are part of it",
                 c.dwell_pick, c.dwell_place, c.cycle_time),
             {"trajectory.cycle_time"});
  } else {
    // Only the cycle has a pick and a place.
    const std::vector<std::string> kind_key = {"trajectory.kind"};
    for (const char* key : {"dwell_pick", "dwell_place"})
      if (s.has(key)) s.fail(key, "only a pick_and_place trajectory has a pick and a place", kind_key);
    if (c.carry_payload) s.fail("carry_payload", "only a pick_and_place trajectory has a pick and a place", kind_key);
  }
  s.finish();
}

}  // namespace deltasim::case_reader
