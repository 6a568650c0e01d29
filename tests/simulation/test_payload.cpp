// A payload that is picked and placed (trajectory.carry_payload): the cycle's dwells and timing,
// the schedule on the trajectory's own segment starts, the model changing at those instants in
// every formulation, the holding torque in each dwell against statics, the energy balance across
// the changes, the inverse dynamics on the same schedule, and the case-file rules.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "deltasim/analysis/inverse_run.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/error.hpp"
#include "deltasim/model/initial_pose.hpp"
#include "deltasim/model/statics.hpp"
#include "deltasim/model/trajectory.hpp"
#include "deltasim/simulation/run_result.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

using test::source_path;

// The default case with a 0.5 kg payload picked after a 0.4 s dwell and placed after another
// 0.4 s, in cycles of 1.4 s (0.6 s of motion: well within the drives, so that each dwell settles).
std::vector<std::string> carrying(std::vector<std::string> more = {}) {
  std::vector<std::string> o = {"robot.payload_mass=0.5",    "trajectory.carry_payload=true",
                                "trajectory.dwell_pick=0.4", "trajectory.dwell_place=0.4",
                                "trajectory.cycle_time=1.4", "simulation.duration=2.8"};
  o.insert(o.end(), more.begin(), more.end());
  return o;
}

CaseConfig default_case(const std::vector<std::string>& overrides = {}) {
  return load_case(source_path("cases/pick-and-place.toml"), overrides);
}

const Sample& sample_at(const RunResult& r, double t) {
  const auto it = std::min_element(r.samples.begin(), r.samples.end(), [&](const Sample& a, const Sample& b) {
    return std::abs(a.t - t) < std::abs(b.t - t);
  });
  return *it;
}

TEST(Payload, CycleRestsAtThePickAndThePlaceAndKeepsItsPeriod) {
  const CaseConfig c = default_case(carrying());
  const Model model = build_model(c);
  const MechanicalPose pose = resolve_initial_pose(model, c.initial);
  const Trajectory path(model, c.trajectory, pose.q.head<3>());
  const Vec3 start = pose.q.head<3>(), far = start + Vec3(c.trajectory.across, 0, 0);
  EXPECT_DOUBLE_EQ(path.end_time(), 2.8);
  // Pick dwell [0, 0.4], 0.3 s to the place point, place dwell [0.7, 1.1], back by 1.4.
  for (double t : {0.0, 0.2, 0.4, 1.4, 1.6, 1.8}) {
    const PathPoint p = path.at(t);
    EXPECT_LT((p.p - start).norm(), 1e-15) << t;
    EXPECT_LT(p.v.norm(), 1e-20) << t;
  }
  for (double t : {0.7, 0.9, 1.1, 2.1, 2.5}) {
    const PathPoint p = path.at(t);
    EXPECT_LT((p.p - far).norm(), 1e-12) << t;
    EXPECT_LT(p.v.norm(), 1e-20) << t;
  }
  EXPECT_GT(path.at(0.55).v.norm(), 0.1);  // moving in between
  EXPECT_GT(path.at(1.25).v.norm(), 0.1);
}

TEST(Payload, ScheduleFallsOnTheTrajectorysSegmentStarts) {
  const CaseConfig c = default_case(carrying());
  const Model model = build_model(c);
  const Trajectory path(model, c.trajectory, resolve_initial_pose(model, c.initial).q.head<3>());
  const PayloadSchedule s = payload_schedule(c.trajectory);
  ASSERT_FALSE(s.always);
  ASSERT_EQ(s.picks.size(), 2u);
  ASSERT_EQ(s.places.size(), 2u);
  const std::vector<double> b = path.breakpoints();
  for (double t : s.picks) EXPECT_TRUE(std::find(b.begin(), b.end(), t) != b.end()) << t;
  for (double t : s.places) EXPECT_TRUE(std::find(b.begin(), b.end(), t) != b.end()) << t;
  EXPECT_NEAR(s.picks[0], 0.4, 1e-15);
  EXPECT_NEAR(s.places[0], 1.1, 1e-15);
  EXPECT_NEAR(s.picks[1], 1.8, 1e-15);
  EXPECT_NEAR(s.places[1], 2.5, 1e-15);
  // A sample at a change still sees the model before it; just after, the new one.
  EXPECT_FALSE(s.carried_at(s.picks[0]));
  EXPECT_TRUE(s.carried_after(s.picks[0]));
  EXPECT_TRUE(s.carried_at(s.places[0]));
  EXPECT_FALSE(s.carried_after(s.places[0]));
  EXPECT_FALSE(s.carried_at(0.0));
  // Without the schedule the payload rides throughout; with a zero pick dwell it is on from the start.
  EXPECT_TRUE(payload_schedule(default_case().trajectory).carried_at(0.5));
  const PayloadSchedule at_once = payload_schedule(default_case(carrying({"trajectory.dwell_pick=0"})).trajectory);
  EXPECT_TRUE(at_once.carried_at(0.0));
  EXPECT_TRUE(at_once.changes(0.0, 2.8).front().picked == false);  // the first change inside the run is a place
}

TEST(Payload, TheRunChangesItsModelAtEachPickAndPlaceAndListsThem) {
  const CaseConfig c = default_case(carrying());
  const RunResult r = run_in_memory(c);
  ASSERT_TRUE(r.summary.complete) << r.summary.failure;
  const Eigen::MatrixXd events = r.dataset("payload/events");
  ASSERT_EQ(events.rows(), 4);
  const double platform = c.robot.platform_mass, loaded = platform + c.robot.payload_mass;
  const std::vector<std::array<double, 3>> expected = {
      {0.4, 1, loaded}, {1.1, 0, platform}, {1.8, 1, loaded}, {2.5, 0, platform}};
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(events(k, 0), expected[k][0], 1e-12);
    EXPECT_EQ(events(k, 1), expected[k][1]);
    EXPECT_EQ(events(k, 2), expected[k][2]);
    // At rest at z = -0.75 m: the payload brings in m g z and takes it out again.
    const double mgz = c.robot.payload_mass * c.robot.gravity * -0.75;
    EXPECT_NEAR(events(k, 3), expected[k][1] == 1 ? mgz : -mgz, 0.02 * std::abs(mgz)) << k;
  }
  EXPECT_GE(r.summary.restarts, 4);
}

TEST(Payload, HoldingTorqueInEachDwellIsTheStaticTorqueOfWhatTheArmsCarry) {
  const CaseConfig c = default_case(carrying());
  const RunResult r = run_in_memory(c);
  ASSERT_TRUE(r.summary.complete) << r.summary.failure;
  const Model with = build_model(c, true), without = build_model(c, false);
  const PayloadSchedule s = payload_schedule(c.trajectory);
  // At the end of each dwell (one sample before the change): the arms at rest hold exactly what
  // is on the platform; the other model's statics differ by far more than the tolerance.
  for (const auto& [t, model, other] :
       {std::tuple{s.places[0] - 1e-3, &with, &without}, std::tuple{s.picks[1] - 1e-3, &without, &with},
        std::tuple{s.places[1] - 1e-3, &with, &without}}) {
    const Sample& x = sample_at(r, t);
    const Vec3 held = static_equilibrium(*model, x.q).torque, wrong = static_equilibrium(*other, x.q).torque;
    EXPECT_LT((x.tau - held).norm(), 2e-3 * held.norm())
        << "t = " << t << ": " << x.tau.transpose() << " vs " << held.transpose();
    EXPECT_GT((x.tau - wrong).norm(), 0.1 * held.norm()) << t;
  }
}

TEST(Payload, EnergyBalanceClosesAcrossTheChanges) {
  const CaseConfig c = default_case(carrying());
  const RunResult r = run_in_memory(c);
  ASSERT_TRUE(r.summary.complete) << r.summary.failure;
  // T + V - W - (what the payload brought in) is constant to the integration error; the jumps
  // it absorbs are 100 times larger.
  double jumps = 0;
  for (const PayloadChange& p : r.summary.payload_changes) jumps += std::abs(p.energy);
  const Eigen::MatrixXd e = r.dataset("diagnostics/energy");
  const double spread = e.maxCoeff() - e.minCoeff();
  EXPECT_LT(spread, 1e-3 * jumps) << spread << " J against " << jumps << " J of changes";
  EXPECT_LT(r.summary.max_energy_error, 1e-3 * jumps);
}

TEST(Payload, ALimitTheChangeCarriesAcrossSwitchesAtTheChange) {
  // 12 kg set down after a 20 ms dwell: motor 1 is still at its current limit braking the load
  // when it is placed; the need drops below the limit at that instant, so the limit is released
  // there, not a step later (or never: the next engage would then be on the other side).
  const CaseConfig c = default_case({"robot.payload_mass=12", "trajectory.carry_payload=true",
                                     "trajectory.dwell_pick=0.1", "trajectory.dwell_place=0.02",
                                     "trajectory.cycle_time=0.8", "trajectory.cycles=1", "simulation.duration=0.8"});
  const RunResult r = run_in_memory(c);
  ASSERT_TRUE(r.summary.complete) << r.summary.failure;
  ASSERT_EQ(r.summary.payload_changes.size(), 2u);
  const double place = r.summary.payload_changes[1].t;
  bool released_at_place = false;
  std::array<std::array<int, 2>, 3> engaged{};  // per motor and limit: the side engaged, 0 when free
  for (const ActuatorEvent& e : r.summary.events) {
    int& side = engaged[static_cast<std::size_t>(e.motor)][e.limit == ActuatorEvent::current ? 0 : 1];
    if (e.engaged) {
      EXPECT_EQ(side, 0) << "motor " << e.motor + 1 << " engaged again at t = " << e.t << " without a release";
      side = e.side;
    } else {
      side = 0;
      released_at_place = released_at_place || std::abs(e.t - place) < 1e-12;
    }
  }
  EXPECT_TRUE(released_at_place);
}

TEST(Payload, EveryFormulationGivesTheSameRun) {
  // Continuous computed-torque tracking (no sampling): IDA on every formulation, and ARKODE on the ODE.
  const std::vector<std::string> tracking = {"drive.mode=none", "input.kind=tracking", "input.kp=400", "input.kd=40",
                                             "solver.rtol=1e-8"};
  std::vector<std::string> base = carrying(tracking);
  const RunResult reference = run_in_memory(default_case(base));
  ASSERT_TRUE(reference.summary.complete) << reference.summary.failure;
  ASSERT_EQ(reference.summary.payload_changes.size(), 4u);
  for (const std::string f : {"baumgarte", "ggl", "projection", "minimal"}) {
    std::vector<std::string> o = base;
    o.push_back("solver.formulation=" + f);
    const RunResult r = run_in_memory(default_case(o));
    ASSERT_TRUE(r.summary.complete) << f << ": " << r.summary.failure;
    ASSERT_EQ(r.samples.size(), reference.samples.size());
    double worst = 0;
    for (std::size_t k = 0; k < r.samples.size(); ++k)
      worst = std::max(worst, (r.samples[k].q - reference.samples[k].q).lpNorm<Eigen::Infinity>());
    EXPECT_LT(worst, 1e-5) << f;
  }
  std::vector<std::string> o = base;
  o.insert(o.end(), {"solver.integrator=arkode", "solver.formulation=minimal"});
  const RunResult r = run_in_memory(default_case(o));
  ASSERT_TRUE(r.summary.complete) << r.summary.failure;
  EXPECT_LT((r.samples.back().q - reference.samples.back().q).lpNorm<Eigen::Infinity>(), 1e-5);
}

TEST(Payload, InverseDynamicsFollowsTheSameSchedule) {
  const CaseConfig c = default_case(carrying());
  test::Recorder keep;
  const InverseSummary s = run_inverse(c, &keep);
  const Model with = build_model(c, true), without = build_model(c, false);
  ASSERT_EQ(s.sizing.payload_changes.size(), 4u);
  for (const Sample& x : keep.samples) {
    const bool carried = payload_schedule(c.trajectory).carried_at(x.t);
    const Vec3 held = static_equilibrium(carried ? with : without, x.q).torque;
    // In the dwells the plan is at rest: its torque is the statics of what it carries.
    if (x.v.norm() == 0 && x.acceleration.norm() == 0) {
      EXPECT_LT((x.tau - held).norm(), 1e-9 * held.norm()) << x.t;
    }
  }
  // And its energy balance closes across the changes (the trapezoid's work error only).
  double lo = INFINITY, hi = -INFINITY;
  for (const Sample& x : keep.samples) lo = std::min(lo, x.energy), hi = std::max(hi, x.energy);
  EXPECT_LT(hi - lo, 0.05);
}

TEST(Payload, CaseFileRules) {
  auto error_of = [](const std::vector<std::string>& o) {
    try {
      default_case(o);
    } catch (const CaseError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of(carrying({"trajectory.dwell_place=1.0"})).find("trajectory.dwell_place"), std::string::npos);
  EXPECT_NE(error_of({"trajectory.dwell_pick=-0.1"}).find("trajectory.dwell_pick"), std::string::npos);
  // The start is the pick point: a payload the drives cannot hold there is refused before the run.
  EXPECT_NE(error_of(carrying({"robot.payload_mass=30"})).find("the pick cannot be held"), std::string::npos);
  EXPECT_NE(error_of({"robot.payload_mass=30"}).find("the start cannot be held"), std::string::npos);
  // The place point, where the payload rests longer out over the workspace, needs more.
  const std::string place = error_of(carrying({"robot.payload_mass=21"}));
  EXPECT_NE(place.find("the place cannot be held"), std::string::npos) << place;
  EXPECT_NE(place.find("at the place point"), std::string::npos) << place;
  EXPECT_NE(error_of({"trajectory.carry_payload=true"}).find("trajectory.carry_payload: robot.payload_mass is 0"),
            std::string::npos);
  const std::string waypoints = "cases/report-quintic.toml";  // kind = "waypoints"
  for (const std::string key : {"trajectory.carry_payload=true", "trajectory.dwell_pick=0.1"}) {
    try {
      load_case(source_path(waypoints), {key});
      ADD_FAILURE() << key << " accepted on a waypoints trajectory";
    } catch (const CaseError& e) {
      EXPECT_NE(std::string(e.what()).find(key.substr(0, key.find('='))), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("pick_and_place"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace deltasim
