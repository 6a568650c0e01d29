// The trajectory check: the interval bounds that accept a path (segment_clear) never accept a
// segment a dense scan rejects, they accept the default case's path, and short excursions out of
// the workspace or through a singularity are still caught.
#include <gtest/gtest.h>

#include <random>

#include "deltasim/config/case_file.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/safety.hpp"
#include "deltasim/model/segment_clearance.hpp"
#include "deltasim/model/trajectory.hpp"
#include "deltasim/simulation/case.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

using test::report_model;

bool point_safe(const Model& m, const SafetyConfig& safety, const Vec3& p) {
  const auto phi = inverse_kinematics(m, p);
  return phi && !singularity_violation(m, safety, (Vec6() << p, *phi).finished());
}

/// The first of n + 1 evenly spaced points of the segment that fails, or -1.
int first_failing_point(const Model& m, const SafetyConfig& safety, const Vec3& a, const Vec3& b, int n) {
  for (int k = 0; k <= n; ++k)
    if (!point_safe(m, safety, a + (static_cast<double>(k) / n) * (b - a))) return k;
  return -1;
}

/// check_trajectory on a 2 s quintic move from a to b (the scan then samples every ~40 um).
std::optional<std::string> check_move(const Model& m, const Vec3& a, const Vec3& b) {
  TrajectoryConfig config;
  config.kind = TrajectoryKind::waypoints;
  config.relative = false;
  config.waypoints = {{b.x(), b.y(), b.z()}};
  config.durations = {2.0};
  return check_trajectory(m, SafetyConfig{}, Trajectory(m, config, a));
}

TEST(TrajectoryCheck, BoundsNeverAcceptASegmentADenseScanRejects) {
  const Model m = report_model(Variant::lumped);
  const SafetyConfig safety;
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> u(-1, 1);
  int safe = 0, accepted = 0, failing = 0;
  while (safe + failing < 300) {
    const Vec3 a(0.6 * u(rng), 0.6 * u(rng), -0.55 + 0.5 * u(rng));
    // Long segments and short ones (a few cm), both ends safe.
    const Vec3 b = (safe + failing) % 2 ? Vec3(a + 0.05 * Vec3(u(rng), u(rng), u(rng)))
                                        : Vec3(0.6 * u(rng), 0.6 * u(rng), -0.55 + 0.5 * u(rng));
    if (!point_safe(m, safety, a) || !point_safe(m, safety, b)) continue;
    const bool scan_safe = first_failing_point(m, safety, a, b, 4000) < 0;
    const bool shown = segment_clear(m, safety, a, b);
    if (shown) {
      EXPECT_TRUE(scan_safe) << a.transpose() << " -> " << b.transpose();
    }
    (scan_safe ? safe : failing) += 1;
    accepted += shown;
  }
  EXPECT_GT(failing, 10);  // the sample has segments to reject
  // The bounds are only worth it if they accept nearly every safe segment themselves.
  EXPECT_GE(accepted, 0.95 * safe) << accepted << " of " << safe;
}

TEST(TrajectoryCheck, AtAPointTheBoundsAreTheSingularityMeasures) {
  // The closed form the bounds use (no angles) against singularity_measures: margins just under
  // the measures pass, either margin just over them fails.
  const Model m = report_model(Variant::lumped);
  std::mt19937 rng(3);
  for (int n = 0; n < 50; ++n) {
    const Vec3 p = test::random_pose(m, rng).head<3>();
    // The measures where check_trajectory takes them: at the elbow-out angles.
    const SingularityMeasures s = singularity_measures(m, (Vec6() << p, *inverse_kinematics(m, p)).finished());
    const double serial = s.serial.minCoeff();
    EXPECT_TRUE(segment_clear(m, SafetyConfig{serial * (1 - 1e-6), s.parallel * (1 - 1e-6)}, p, p)) << p.transpose();
    EXPECT_FALSE(segment_clear(m, SafetyConfig{serial * (1 + 1e-6), s.parallel * (1 - 1e-6)}, p, p)) << p.transpose();
    EXPECT_FALSE(segment_clear(m, SafetyConfig{serial * (1 - 1e-6), s.parallel * (1 + 1e-6)}, p, p)) << p.transpose();
  }
}

TEST(TrajectoryCheck, TheDefaultCasePathIsShownClearByTheBounds) {
  const CaseConfig config = load_case(test::source_path("cases/pick-and-place.toml"));
  const Model m = build_model(config);
  const Trajectory path(m, config.trajectory, to_vec3(*config.initial.position));
  ASSERT_TRUE(path.stays_on_segments());
  const auto& w = path.waypoints();
  for (std::size_t k = 1; k < w.size(); ++k) EXPECT_TRUE(segment_clear(m, config.safety, w[k - 1], w[k])) << k;
}

TEST(TrajectoryCheck, AHalfMillimetreExcursionOutOfTheWorkspaceIsCaught) {
  // Both ends reachable; the straight line between them grazes the top of the workspace and
  // leaves it for about 0.5 mm, inside a band nearer the serial singularity than the margin.
  const Model m = report_model(Variant::lumped);
  const Vec3 a(0.291286, 0.118056, -0.090315), b(-0.109357, 0.231604, -0.057083);
  ASSERT_TRUE(inverse_kinematics(m, a) && inverse_kinematics(m, b));
  int unreachable = 0;
  for (int k = 0; k <= 20000; ++k) unreachable += !inverse_kinematics(m, a + (k / 20000.0) * (b - a));
  ASSERT_GT(unreachable, 0);
  ASSERT_LT(unreachable, 40);  // under 1 mm of the 0.42 m
  EXPECT_FALSE(segment_clear(m, SafetyConfig{}, a, b));
  const auto problem = check_move(m, a, b);
  ASSERT_TRUE(problem);
  EXPECT_NE(problem->find("the path from waypoint 0 to waypoint 1"), std::string::npos) << *problem;
}

TEST(TrajectoryCheck, AThinCrossingOfAParallelSingularityIsCaught) {
  // The parallel measure dips below its margin for about 0.15 mm of a 0.96 m move.
  const Model m = report_model(Variant::lumped);
  const Vec3 a(-0.459094, 0.299720, -0.248685), b(0.226821, -0.367086, -0.357374);
  ASSERT_TRUE(point_safe(m, SafetyConfig{}, a) && point_safe(m, SafetyConfig{}, b));
  EXPECT_GE(first_failing_point(m, SafetyConfig{}, a, b, 20000), 0);
  EXPECT_FALSE(segment_clear(m, SafetyConfig{}, a, b));
  const auto problem = check_move(m, a, b);
  ASSERT_TRUE(problem);
  EXPECT_NE(problem->find("the path from waypoint 0 to waypoint 1 crosses a parallel singularity"), std::string::npos)
      << *problem;
}

TEST(TrajectoryCheck, ASegmentAcrossTheBasePlaneIsLeftToTheScan) {
  // The elbow-out branch changes sides at z = 0: the bounds do not try to show such a piece clear.
  const Model m = report_model(Variant::lumped);
  EXPECT_FALSE(segment_clear(m, SafetyConfig{}, Vec3(0, 0, -0.05), Vec3(0, 0, 0.05)));
}

}  // namespace
}  // namespace deltasim
