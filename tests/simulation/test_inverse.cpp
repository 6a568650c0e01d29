// Trajectories and inverse dynamics: profiles start and end at rest, the inverse-dynamics
// torques satisfy the forward equations, feeding them back as a torque table reproduces the
// trajectory, and unreachable or singular paths are rejected before anything runs.
#include <gtest/gtest.h>

#include <fstream>

#include <fmt/format.h>

#include "deltasim/analysis/inverse_run.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/model/dynamics.hpp"
#include "deltasim/model/inverse_dynamics.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/statics.hpp"
#include "deltasim/model/trajectory.hpp"
#include "deltasim/simulation/simulate.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

using test::source_path;

using test::Recorder;

class Profiles : public ::testing::TestWithParam<ProfileKind> {};
INSTANTIATE_TEST_SUITE_P(Both, Profiles, ::testing::Values(ProfileKind::quintic, ProfileKind::double_s));

TEST_P(Profiles, RestToRestAndConsistentDerivatives) {
  TrajectoryConfig c;
  c.profile = GetParam();
  EXPECT_NEAR(motion_profile(c, 0)[0], 0, 1e-15);
  EXPECT_NEAR(motion_profile(c, 1)[0], 1, 1e-12);
  for (double tau : {0.0, 1.0}) {
    EXPECT_NEAR(motion_profile(c, tau)[1], 0, 1e-12);
    EXPECT_NEAR(motion_profile(c, tau)[2], 0, 1e-9);
  }
  for (double tau = 0.01; tau < 1; tau += 0.0731) {
    const double h = 1e-6;
    EXPECT_NEAR(motion_profile(c, tau)[1], (motion_profile(c, tau + h)[0] - motion_profile(c, tau - h)[0]) / (2 * h),
                1e-6);
    EXPECT_NEAR(motion_profile(c, tau)[2], (motion_profile(c, tau + h)[1] - motion_profile(c, tau - h)[1]) / (2 * h),
                1e-4);
  }
}

TEST(InverseDynamics, TorquesSatisfyTheForwardEquationsForEveryVariant) {
  for (Variant v : {Variant::seed, Variant::lumped, Variant::rod}) {
    const CaseConfig c =
        load_case(source_path("cases/report-quintic.toml"), {std::string("model.variant=") + to_string(v)});
    const Model m = build_model(c.robot, c.model);
    const Vec6 q0 = *pose_from_angles(m, Vec3(0.5, 0.5, 0.5));
    const Trajectory path(m, c.trajectory, q0.head<3>());
    for (double t = 0; t <= 0.4; t += 0.0123) {
      const auto id = inverse_dynamics(m, path.at(t));
      ASSERT_TRUE(id);
      const Mat36 G = constraint_jacobian(m, id->q);
      Vec6 tau = Vec6::Zero();
      tau.tail<3>() = id->tau;
      const Vec6 r = mass_matrix(m, id->q) * id->a - passive_force(m, id->q, id->v) - tau - G.transpose() * id->lambda;
      EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-10) << to_string(v) << " t = " << t;
      EXPECT_LT(constraint(m, id->q).cwiseAbs().maxCoeff(), 1e-14);
      EXPECT_LT((G * id->v).cwiseAbs().maxCoeff(), 1e-13);
      EXPECT_LT((G * id->a + constraint_bias(m, id->q, id->v)).cwiseAbs().maxCoeff(), 1e-11);
    }
    // At rest at the start the torques are the static holding torques.
    const auto start = inverse_dynamics(m, path.at(0.0));
    EXPECT_LT((start->tau - static_equilibrium(m, q0).torque).cwiseAbs().maxCoeff(), 1e-12) << to_string(v);
  }
}

TEST(InverseDynamics, FeedingTheTorquesBackReproducesTheTrajectory) {
  // Inverse dynamics on a 0.1 ms grid, played back by linear interpolation in torque mode.
  const CaseConfig id_case = load_case(source_path("cases/report-quintic.toml"), {"output.interval=1e-4"});
  Recorder planned;
  run_inverse(id_case, &planned);
  const std::string table = testing::TempDir() + "/id_torques.csv";
  {
    std::ofstream out(table);
    out << "time,tau1,tau2,tau3\n";
    for (const Sample& s : planned.samples)
      out << fmt::format("{:.17g},{:.17g},{:.17g},{:.17g}\n", s.t, s.tau[0], s.tau[1], s.tau[2]);
  }
  Recorder forward;
  const RunSummary r = simulate(
      load_case(source_path("cases/report-quintic.toml"), {"input.kind=table", "input.file=\"" + table + "\"",
                                                           "solver.rtol=1e-10", "solver.formulation=baumgarte"}),
      &forward);
  ASSERT_TRUE(r.complete) << r.failure;
  double worst_phi = 0, worst_p = 0;
  for (const Sample& s : forward.samples) {
    const Sample& ref = planned.samples[static_cast<std::size_t>(std::lround(s.t / 1e-4))];
    ASSERT_NEAR(ref.t, s.t, 1e-12);
    worst_phi = std::max(worst_phi, (s.q - ref.q).tail<3>().cwiseAbs().maxCoeff());
    worst_p = std::max(worst_p, (s.q - ref.q).head<3>().cwiseAbs().maxCoeff());
  }
  // The bound stated in docs/trajectories.md: 1e-6 rad and 1e-6 m over the 0.4 s move.
  EXPECT_LT(worst_phi, 1e-6);
  EXPECT_LT(worst_p, 1e-6);
}

std::string case_error(const std::vector<std::string>& overrides) {
  try {
    load_case(source_path("cases/report-quintic.toml"), overrides);
  } catch (const CaseError& e) {
    return e.what();
  }
  return "";
}

TEST(Trajectory, UnreachableWaypointsAreRejectedByName) {
  const std::string e =
      case_error({"trajectory.waypoints=[[0.05, 0, 0], [0, 0, -0.6]]", "trajectory.durations=[0.2, 0.2]"});
  EXPECT_NE(e.find("trajectory.waypoints: trajectory: waypoint 2 at"), std::string::npos) << e;
  EXPECT_NE(e.find("outside the workspace"), std::string::npos) << e;
}

TEST(Trajectory, PathsThroughASingularityAreRejectedWithTheSegment) {
  const std::string e = case_error({"trajectory.waypoints=[[0.6, 0, 0]]"});
  EXPECT_NE(e.find("the path from waypoint 0 to waypoint 1 crosses a parallel singularity"), std::string::npos) << e;
}

TEST(Trajectory, MalformedTrajectoriesNameTheKey) {
  EXPECT_NE(
      case_error({"trajectory.durations=[0.2, 0.2]"}).find("trajectory.durations: needs one duration per waypoint"),
      std::string::npos);
  EXPECT_NE(case_error({"trajectory.profile=cubic"}).find("valid: quintic, double_s"), std::string::npos);
  EXPECT_NE(case_error({"trajectory.waypoints_phi=[[0.6, 0.6, 0.6]]"}).find("not both"), std::string::npos);
}

TEST(Trajectory, PickAndPlaceCycleVisitsItsCorners) {
  const CaseConfig c =
      load_case(source_path("cases/report-quintic.toml"),
                {"trajectory.kind=pick_and_place", "trajectory.cycle_time=0.6", "simulation.duration=0.6"});
  const Model m = build_model(c.robot, c.model);
  const Vec3 p0 = pose_from_angles(m, Vec3(0.5, 0.5, 0.5))->head<3>();
  const Trajectory path(m, c.trajectory, p0);
  ASSERT_EQ(path.waypoints().size(), 7u);
  EXPECT_NEAR(path.end_time(), 0.6, 1e-15);
  const double v = 0.25 * 0.3, h = 0.3 - 2 * v;  // vertical and horizontal move times
  EXPECT_LT((path.at(v).p - (p0 + Vec3(0, 0, 0.025))).norm(), 1e-15);
  EXPECT_LT((path.at(v + h).p - (p0 + Vec3(0.305, 0, 0.025))).norm(), 1e-15);
  EXPECT_LT((path.at(0.3).p - (p0 + Vec3(0.305, 0, 0))).norm(), 1e-15);
  EXPECT_LT((path.at(0.6).p - p0).norm(), 1e-15);
  EXPECT_LT(path.at(0.3).v.norm(), 1e-15);  // rest at the place position
}

}  // namespace
}  // namespace deltasim

namespace deltasim {
namespace {

double tracking_error(const std::vector<std::string>& overrides) {
  const CaseConfig c = load_case(test::source_path("cases/pick-and-place-torque.toml"), overrides);
  Recorder run, plan;
  const RunSummary r = simulate(c, &run);
  EXPECT_TRUE(r.complete) << r.failure;
  run_inverse(c, &plan);
  double e = 0;
  for (std::size_t k = 0; k < std::min(run.samples.size(), plan.samples.size()); ++k)
    e = std::max(e, (run.samples[k].q - plan.samples[k].q).tail<3>().cwiseAbs().maxCoeff());
  return e;
}

TEST(Tracking, InverseDynamicsFeedForwardTracksThePickAndPlaceCycle) {
  const double with_ff = tracking_error({});
  const double pd_only = tracking_error({"input.feedforward=false"});
  EXPECT_LT(with_ff, 1e-5);           // computed torque: only integration error remains
  EXPECT_GT(pd_only, 100 * with_ff);  // the PD loop alone lags the fast cycle
}

}  // namespace
}  // namespace deltasim
