// The workspace map: its grid is what was asked, every point it marks reachable closes the loop
// through inverse and forward kinematics, nothing beyond the arms' reach is marked, the fields
// are the physics on the grid (statics against the potential energy), and `deltasim workspace`
// exits 0 or 2 as it should.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <hdf5.h>

#include "command_support.hpp"
#include "deltasim/analysis/workspace_map.hpp"
#include "deltasim/app/commands.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/error.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/model_terms.hpp"
#include "deltasim/model/reach.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

using test::report_model;
using test::source_path;

constexpr int kSmallGrid = 13;

const WorkspaceMap& report_map() {
  static const WorkspaceMap map =
      workspace_map(report_model(Variant::lumped), SafetyConfig{}, WorkspaceGrid{kSmallGrid});
  return map;
}

Vec3 shoulder(const Model& m, int i) {
  return {m.chains[0].r * m.chains[i].cos_theta, m.chains[0].r * m.chains[i].sin_theta, 0.0};
}

TEST(WorkspaceMap, TheGridAxesAreWhatWasAsked) {
  const Model m = report_model(Variant::lumped);
  const WorkspaceMap& map = report_map();
  const WorkspaceBox box = workspace_box(m);
  const Eigen::ArrayXd* axes[3] = {&map.x, &map.y, &map.z};
  for (int a = 0; a < 3; ++a) {
    const Eigen::ArrayXd& axis = *axes[a];
    ASSERT_EQ(axis.size(), kSmallGrid);
    EXPECT_DOUBLE_EQ(axis[0], box.lower[a]);
    EXPECT_DOUBLE_EQ(axis[kSmallGrid - 1], box.upper[a]);
    const double spacing = (box.upper[a] - box.lower[a]) / (kSmallGrid - 1);
    for (int k = 1; k < kSmallGrid; ++k) EXPECT_NEAR(axis[k] - axis[k - 1], spacing, 1e-15);
  }
  EXPECT_DOUBLE_EQ(box.lower.z(),
                   -(m.chains[0].L1 + m.chains[0].L2));  // from the arms stretched down to the base plane
  EXPECT_DOUBLE_EQ(box.upper.z(), 0.0);
  EXPECT_EQ(map.points(), kSmallGrid * kSmallGrid * kSmallGrid);
  EXPECT_EQ(map.holding_torque.rows(), map.points());
}

TEST(WorkspaceMap, EveryReachablePointClosesTheLoopThroughInverseAndForwardKinematics) {
  const Model m = report_model(Variant::lumped);
  const WorkspaceMap& map = report_map();
  long reachable = 0;
  for (Eigen::Index ix = 0; ix < map.x.size(); ++ix)
    for (Eigen::Index iy = 0; iy < map.y.size(); ++iy)
      for (Eigen::Index iz = 0; iz < map.z.size(); ++iz) {
        if (!map.reachable[map.index(ix, iy, iz)]) continue;
        ++reachable;
        const Vec3 p(map.x[ix], map.y[iy], map.z[iz]);
        const auto phi = inverse_kinematics(m, p);
        ASSERT_TRUE(phi) << p.transpose();
        const auto back = forward_kinematics(m, *phi);
        ASSERT_TRUE(back) << p.transpose();
        EXPECT_LT((*back - p).norm(), 1e-9) << p.transpose();
        EXPECT_LT(constraint(m, (Vec6() << p, *phi).finished()).cwiseAbs().maxCoeff(), 1e-12);
      }
  EXPECT_EQ(reachable, map.reachable_points());
  EXPECT_GT(map.reachable_fraction(), 0.0);
  EXPECT_LT(map.reachable_fraction(), 1.0);
}

TEST(WorkspaceMap, NothingBeyondTheArmsReachIsMarked) {
  const Model m = report_model(Variant::lumped);
  const WorkspaceMap& map = report_map();
  long beyond = 0;
  for (Eigen::Index ix = 0; ix < map.x.size(); ++ix)
    for (Eigen::Index iy = 0; iy < map.y.size(); ++iy)
      for (Eigen::Index iz = 0; iz < map.z.size(); ++iz) {
        const Vec3 p(map.x[ix], map.y[iy], map.z[iz]);
        bool out_of_reach = false;
        for (int i = 0; i < kNumChains; ++i)
          out_of_reach |= (p - shoulder(m, i)).norm() > m.chains[0].L1 + m.chains[0].L2;
        if (!out_of_reach) continue;
        ++beyond;
        EXPECT_EQ(map.reachable[map.index(ix, iy, iz)], 0) << p.transpose();
      }
  EXPECT_GT(beyond, 0);  // the box's corners lie beyond the reach: the check checked something
  EXPECT_FALSE(assembly_angles(m, Vec3(0.0, 0.0, -(m.chains[0].L1 + m.chains[0].L2))));
}

TEST(WorkspaceMap, TheHomePosesOfBundledCasesAreReachable) {
  const CaseConfig c = load_case(source_path("cases/pick-and-place.toml"));
  const Model m = build_model(c);
  const Vec3 home = to_vec3(*c.initial.position);
  EXPECT_TRUE(assembly_angles(m, home));
  const WorkspaceMap map = workspace_map(m, c.safety, WorkspaceGrid{15});
  auto nearest = [](const Eigen::ArrayXd& axis, double v) {
    Eigen::Index k = 0;
    (axis - v).abs().minCoeff(&k);
    return k;
  };
  const Eigen::Index k = map.index(nearest(map.x, home.x()), nearest(map.y, home.y()), nearest(map.z, home.z()));
  EXPECT_EQ(map.reachable[k], 1);
  EXPECT_EQ(map.safe[k], 1);
  // report-pd starts from motor angles: its platform point maps back to them.
  const Model report = report_model(Variant::lumped);
  const auto p0 = forward_kinematics(report, Vec3(0.5, 0.5, 0.5));
  ASSERT_TRUE(p0);
  const auto phi = assembly_angles(report, *p0);
  ASSERT_TRUE(phi);
  EXPECT_LT((*phi - Vec3(0.5, 0.5, 0.5)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(WorkspaceMap, TheFieldsAreDefinedExactlyWhereThePointIsReachable) {
  const WorkspaceMap& map = report_map();
  for (Eigen::Index k = 0; k < map.points(); ++k) {
    if (map.reachable[k]) {
      EXPECT_GE(map.condition_number[k], 1.0 - 1e-12) << k;
      EXPECT_TRUE(std::isfinite(map.condition_number[k])) << k;
      EXPECT_GE(map.serial_distance[k], 0.0);
      EXPECT_LE(map.serial_distance[k], 1.0);
      EXPECT_GE(map.parallel_distance[k], 0.0);
      EXPECT_LE(map.parallel_distance[k], 1.0);
      EXPECT_TRUE(map.holding_torque.row(k).allFinite()) << k;
    } else {
      EXPECT_EQ(map.safe[k], 0);
      EXPECT_TRUE(std::isnan(map.condition_number[k]));
      EXPECT_TRUE(std::isnan(map.serial_distance[k]));
      EXPECT_TRUE(std::isnan(map.parallel_distance[k]));
      EXPECT_TRUE(map.holding_torque.row(k).isNaN().all());
    }
  }
}

/// Potential energy as a function of the motor angles alone (platform from forward kinematics).
double potential(const Model& m, const Vec3& phi) {
  const VariantConstants c = variant_constants(m);
  const Vec3 p = *forward_kinematics(m, phi);
  double v = c.platform_weight * m.gravity * p.z();
  for (int i = 0; i < kNumChains; ++i) v -= c.arm_weight[i] * m.gravity * m.chains[i].L1 * std::sin(phi[i]);
  return v;
}

TEST(WorkspaceMap, HoldingTorquesAreTheGradientOfThePotentialEnergy) {
  // At rest the motors balance gravity: tau = dV/dphi, V(phi) the potential energy through
  // forward kinematics; checked by central differences at a reachable, asymmetric grid point.
  for (const Variant variant : {Variant::lumped, Variant::rod}) {
    const Model m = report_model(variant);
    const WorkspaceMap map = workspace_map(m, SafetyConfig{}, WorkspaceGrid{kSmallGrid});
    const Eigen::Index ix = 7, iy = 5, iz = 4;  // (0.115, -0.1, -0.733) m
    const Eigen::Index k = map.index(ix, iy, iz);
    ASSERT_EQ(map.reachable[k], 1);
    const Vec3 phi = *assembly_angles(m, Vec3(map.x[ix], map.y[iy], map.z[iz]));
    const double h = 1e-6;
    for (int i = 0; i < kNumChains; ++i) {
      const Vec3 step = Vec3::Unit(i) * h;
      const double gradient = (potential(m, phi + step) - potential(m, phi - step)) / (2 * h);
      EXPECT_NEAR(map.holding_torque(k, i), gradient, 1e-7) << to_string(variant) << " motor " << i + 1;
    }
  }
}

TEST(WorkspaceMap, AResolutionOutsideTheLimitsIsAnInputError) {
  const Model m = report_model(Variant::lumped);
  for (const int n : {1, 0, -3, kMaxWorkspaceResolution + 1}) {
    try {
      workspace_map(m, SafetyConfig{}, WorkspaceGrid{n});
      ADD_FAILURE() << n;
    } catch (const InputError& e) {
      EXPECT_EQ(e.exit_code(), kExitBadInput);
      EXPECT_NE(std::string(e.what()).find("resolution must be between 2 and"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(workspace_map(m, SafetyConfig{}, WorkspaceGrid{2}).points(), 8);
}

TEST(WorkspaceMap, TheReachableHeightRangeIsTheEdgeOfTheMap) {
  const Model m = report_model(Variant::lumped);
  for (const Vec3& xy : {Vec3(0, 0, 0), Vec3(0.3, 0.2, 0), Vec3(-0.4, 0.1, 0)}) {
    const auto range = reachable_height_range(m, xy.x(), xy.y());
    ASSERT_TRUE(range) << xy.transpose();
    EXPECT_LT(range->lowest, range->highest);
    EXPECT_TRUE(assembly_angles(m, Vec3(xy.x(), xy.y(), range->lowest + 1e-6)));
    EXPECT_FALSE(assembly_angles(m, Vec3(xy.x(), xy.y(), range->lowest - 1e-6)));
    if (range->highest < 0) {
      EXPECT_FALSE(assembly_angles(m, Vec3(xy.x(), xy.y(), range->highest + 1e-6)));
    }
    EXPECT_TRUE(assembly_angles(m, Vec3(xy.x(), xy.y(), range->highest - 1e-6)));
  }
  // Straight below the base the lowest point has every arm stretched: r^2 + z^2 = (L1 + L2)^2.
  const auto centre = reachable_height_range(m, 0, 0);
  EXPECT_NEAR(centre->lowest, -std::sqrt(std::pow(m.chains[0].L1 + m.chains[0].L2, 2) - m.chains[0].r * m.chains[0].r),
              1e-12);
  EXPECT_FALSE(reachable_height_range(m, 0.0, 0.65));  // farther than L2 from arm 1's plane
}

TEST(WorkspaceMap, AnUnreachableStartSaysWhichArmAndWhereToGo) {
  const std::string reason = out_of_reach_reason(report_model(Variant::lumped), Vec3(0.3, 0.2, -1.0));
  EXPECT_NE(reason.find("arm 2 cannot reach it"), std::string::npos) << reason;
  EXPECT_NE(reason.find("at (x, y) = (0.3, 0.2) m the platform reaches z from -0.97"), std::string::npos) << reason;
  const std::string none = out_of_reach_reason(report_model(Variant::lumped), Vec3(0.0, 0.65, -0.5));
  EXPECT_NE(none.find("arm 1 cannot reach it"), std::string::npos) << none;  // 0.65 m from its plane y = 0
  EXPECT_NE(none.find("reaches no height"), std::string::npos) << none;
  const std::string deep = out_of_reach_reason(report_model(Variant::lumped), Vec3(0.0, 0.0, -1.5));
  EXPECT_NE(deep.find("arms 1, 2 and 3 cannot reach it"), std::string::npos) << deep;
}

std::string out_path(const std::string& name) { return testing::TempDir() + "/" + name; }

TEST(WorkspaceCli, WritesTheMapAndExitsTwoForABadResolution) {
  const std::string out = out_path("ws-cli.h5");
  const auto ok = test::run_deltasim("workspace " + source_path("cases/report-pd.toml") + " -o " + out +
                                     " --resolution 9 --set robot.forearm_length=0.65");
  ASSERT_EQ(ok.code, 0) << ok.output;
  EXPECT_NE(ok.output.find("report-pd: workspace on 9^3 points"), std::string::npos) << ok.output;
  const hid_t f = H5Fopen(out.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t set = H5Dopen2(f, "holding_torque", H5P_DEFAULT);
  const hid_t space = H5Dget_space(set);
  hsize_t dims[4] = {};
  EXPECT_EQ(H5Sget_simple_extent_dims(space, dims, nullptr), 4);
  EXPECT_EQ(dims[0], 9u);
  EXPECT_EQ(dims[3], 3u);
  H5Sclose(space);
  H5Dclose(set);
  EXPECT_EQ(test::string_attribute(f, "status"), "complete");
  EXPECT_EQ(test::string_attribute(f, "case_name"), "report-pd");
  EXPECT_NE(test::string_attribute(f, "case_text").find("[robot"), std::string::npos);
  H5Fclose(f);

  const std::string refused = out_path("ws-refused.h5");
  for (const char* resolution : {"1", "202", "abc"}) {
    const auto bad = test::run_deltasim("workspace " + source_path("cases/report-pd.toml") + " -o " + refused +
                                        " --resolution " + resolution);
    EXPECT_EQ(bad.code, 2) << resolution << ": " << bad.output;
    EXPECT_FALSE(std::filesystem::exists(refused)) << resolution;
  }
  const auto onto_case = test::run_deltasim("workspace " + source_path("cases/report-pd.toml") + " -o " +
                                            source_path("cases/report-pd.toml") + " --resolution 3");
  EXPECT_EQ(onto_case.code, 2) << onto_case.output;
}

}  // namespace
}  // namespace deltasim
