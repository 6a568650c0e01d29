// A Delta whose chains each have their own geometry: kinematics against independently written
// formulas, the case keys that give one number or three (and `KEY[i]` for one element), their
// errors, runs that conserve energy, sweeps over one chain's key, and the symmetric robot given
// per chain equal to the robot given once, to the bit.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "deltasim/analysis/workspace_map.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/output/study_table.hpp"
#include "deltasim/simulation/run_result.hpp"
#include "deltasim/simulation/simulate.hpp"
#include "deltasim/study/design.hpp"
#include "deltasim/study/study_file.hpp"
#include "deltasim/study/sweep.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

using test::asymmetric_model;
using test::asymmetric_robot;

/// Elbow B_i written from the chain's numbers, not through the model's chain points.
Vec3 reference_elbow(const RobotConfig& r, int i, double phi) {
  const double radial = r.base_radius[i] - r.platform_radius[i] + r.upper_arm_length[i] * std::cos(phi);
  return {radial * std::cos(r.chain_angles[i]), radial * std::sin(r.chain_angles[i]),
          -r.upper_arm_length[i] * std::sin(phi)};
}

TEST(PerChainKinematics, ForwardKinematicsClosesEveryChainWithItsOwnForearm) {
  const RobotConfig r = asymmetric_robot();
  const Model m = asymmetric_model(Variant::lumped);
  ASSERT_FALSE(m.symmetric);
  std::mt19937 rng(21);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec3 phi = test::random_angles(rng);
    const auto p = forward_kinematics(m, phi);
    ASSERT_TRUE(p) << "trial " << trial;
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR((*p - reference_elbow(r, i, phi[i])).norm(), r.forearm_length[i], 1e-12) << "chain " << i + 1;
    EXPECT_LT(p->z(), 0.0);
    // Inverse kinematics returns the angles (elbow-out branch), and g vanishes.
    const auto back = inverse_kinematics(m, *p);
    ASSERT_TRUE(back);
    EXPECT_LT((*back - phi).cwiseAbs().maxCoeff(), 1e-10) << "trial " << trial;
    Vec6 q;
    q << *p, phi;
    EXPECT_LT(constraint(m, q).cwiseAbs().maxCoeff(), 1e-13);
  }
}

TEST(PerChainKinematics, ConstraintAndItsDerivativesMatchTheChainsOwnFormula) {
  const RobotConfig r = asymmetric_robot();
  const Model m = asymmetric_model(Variant::rod);
  std::mt19937 rng(22);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec6 q = test::random_pose(m, rng) + test::random_vector6(rng, 0.02);
    const Vec6 v = test::random_vector6(rng, 1.0);
    auto g = [&](const Vec6& x) {
      Vec3 out;
      for (int i = 0; i < 3; ++i)
        out[i] =
            (x.head<3>() - reference_elbow(r, i, x[3 + i])).squaredNorm() - r.forearm_length[i] * r.forearm_length[i];
      return out;
    };
    EXPECT_LT((constraint(m, q) - g(q)).cwiseAbs().maxCoeff(), 1e-14);
    const double h = 1e-6;
    Mat36 G;
    for (int j = 0; j < 6; ++j) {
      Vec6 e = Vec6::Zero();
      e[j] = h;
      G.col(j) = (g(q + e) - g(q - e)) / (2 * h);
    }
    EXPECT_LT((constraint_jacobian(m, q) - G).cwiseAbs().maxCoeff(), 1e-8);
    // (dG/dt) v = d/ds [G(q + s v) v] at s = 0.
    const Vec3 bias = (constraint_jacobian(m, q + h * v) * v - constraint_jacobian(m, q - h * v) * v) / (2 * h);
    EXPECT_LT((constraint_bias(m, q, v) - bias).cwiseAbs().maxCoeff(), 1e-7);
  }
}

TEST(PerChainKinematics, SingularityMeasuresUseEachChainsLengths) {
  const Model m = asymmetric_model(Variant::lumped);
  const Vec6 q = *pose_from_angles(m, Vec3(0.4, 0.5, 0.6));
  const SingularityMeasures s = singularity_measures(m, q);
  Mat3 D;
  for (int i = 0; i < 3; ++i) {
    const ChainPoint cp = chain_point(m, q, i);
    EXPECT_DOUBLE_EQ(s.serial[i], std::abs(cp.d.dot(cp.e)) / (m.chains[i].L1 * m.chains[i].L2));
    D.col(i) = cp.d / m.chains[i].L2;  // unit forearm directions
  }
  EXPECT_NEAR(s.parallel, std::abs(D.determinant()), 1e-15);
}

TEST(PerChainKinematics, TheWorkspaceBoxHoldsEveryReachablePoint) {
  const Model m = asymmetric_model(Variant::lumped);
  const WorkspaceBox box = workspace_box(m);
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-1.2, 1.6);
  for (int trial = 0; trial < 2000; ++trial) {
    const auto p = forward_kinematics(m, Vec3(u(rng), u(rng), u(rng)));
    if (!p) continue;
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE((*p)[k], box.lower[k] - 1e-12);
      EXPECT_LE((*p)[k], box.upper[k] + 1e-12);
    }
  }
}

// --- the case keys ---

const char* kAsymmetric = R"(
[robot]
upper_arm_length = [0.5, 0.515, 0.49]
forearm_length = [0.6, 0.62, 0.585]
base_radius = [0.1, 0.108, 0.095]
platform_radius = [0.05, 0.046, 0.054]
chain_angles = [0.03, 2.0443951023931953, 4.2287902047863905]
[robot.links]
upper_arm_mass = [0.103, 0.11, 0.098]
forearm_mass = [0.124, 0.13, 0.119]
upper_arm_inertia = [0.0086, 0.0095, 0.0079]
[initial]
phi = [0.5, 0.5, 0.5]
[simulation]
duration = 0.4
[output]
interval = 0.01
)";

std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    parse_case(text, "asym.toml", overrides);
  } catch (const CaseError& e) {
    return e.what();
  }
  return "";
}

TEST(PerChainCase, ArraysGiveEachChainItsNumbersAndTheModelFollows) {
  const CaseConfig c = parse_case(kAsymmetric, "asym.toml");
  const RobotConfig expected = asymmetric_robot();
  EXPECT_EQ(c.robot.forearm_length, expected.forearm_length);
  EXPECT_EQ(c.robot.chain_angles, expected.chain_angles);
  EXPECT_EQ(*c.robot.links.upper_arm_inertia, *expected.links.upper_arm_inertia);
  const Model m = build_model(c);
  const Model reference = asymmetric_model(Variant::lumped);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(m.chains[i].L2, reference.chains[i].L2);
    EXPECT_EQ(m.chains[i].m2, reference.chains[i].m2);
    EXPECT_EQ(m.chains[i].theta, reference.chains[i].theta);
  }
}

TEST(PerChainCase, OneElementIsSetByKeyIndex) {
  const std::string base = test::source_path("cases/report-pd.toml");
  // Over the file's single number, and over a default the file does not give.
  const CaseConfig a = load_case(base, {"robot.forearm_length[2]=0.62"});
  EXPECT_EQ(a.robot.forearm_length, PerChain(0.6, 0.6, 0.62));
  const CaseConfig b = load_case(base, {"robot.chain_angles[1]=2.1"});
  EXPECT_EQ(b.robot.chain_angles, PerChain(default_chain_angles()[0], 2.1, default_chain_angles()[2]));
  // Elements apply in order over the whole key; a later whole key replaces them.
  const CaseConfig c = load_case(
      base, {"robot.forearm_length[0]=0.61", "robot.forearm_length[0]=0.59", "robot.forearm_length[1]=0.605"});
  EXPECT_EQ(c.robot.forearm_length, PerChain(0.59, 0.605, 0.6));
  const CaseConfig d = load_case(base, {"robot.forearm_length[0]=0.61", "robot.forearm_length=0.62"});
  EXPECT_EQ(d.robot.forearm_length, PerChain(0.62));
  // Drive data take elements the same way.
  const CaseConfig e = load_case(test::source_path("cases/pick-and-place.toml"), {"drive.gearbox.ratio[1]=40"});
  EXPECT_EQ(e.drive.gearboxes[1].ratio, 40.0);
  EXPECT_EQ(e.drive.gearboxes[0].ratio,
            load_case(test::source_path("cases/pick-and-place.toml")).drive.gearboxes[0].ratio);
}

TEST(PerChainCase, BadPerChainInputIsRefusedAtTheKey) {
  auto with = [](const std::string& from, const std::string& to) {
    std::string text = kAsymmetric;
    text.replace(text.find(from), from.size(), to);
    return text;
  };
  std::string e = error_of(with("forearm_length = [0.6, 0.62, 0.585]", "forearm_length = [0.6, 0.62]"));
  EXPECT_NE(e.find("asym.toml:4: robot.forearm_length: expected a number or an array of 3 numbers (one per chain), got "
                   "an array of 2"),
            std::string::npos)
      << e;
  e = error_of(with("forearm_length = [0.6, 0.62, 0.585]", "forearm_length = [0.6, -0.62, 0.585]"));
  EXPECT_NE(e.find("asym.toml:4: robot.forearm_length: chain 2: must be positive"), std::string::npos) << e;
  e = error_of(with("chain_angles = [0.03, 2.0443951023931953, 4.2287902047863905]", "chain_angles = [0, 120, 240]"));
  EXPECT_NE(e.find("robot.chain_angles: chain 2: must be in [-6.28319, 6.28319] rad, got 120"), std::string::npos) << e;
  e = error_of(with("upper_arm_mass = [0.103, 0.11, 0.098]", "upper_arm_mass = [0.103, \"a\", 0.098]"));
  EXPECT_NE(e.find("robot.links.upper_arm_mass: chain 2: expected a number"), std::string::npos) << e;
  // A chain that cannot close at the start.
  e = error_of(kAsymmetric, {"robot.forearm_length[1]=0.2"});
  EXPECT_EQ(e.find("--set robot.forearm_length[1]=0.2: initial.phi: "), 0u) << e;
  // Element syntax.
  e = error_of(kAsymmetric, {"robot.forearm_length[3]=0.6"});
  EXPECT_NE(e.find("--set robot.forearm_length[3]=0.6: 'robot.forearm_length[3]': one element of a key is KEY[0], "
                   "KEY[1] or KEY[2]"),
            std::string::npos)
      << e;
  e = error_of(kAsymmetric, {"robot.gravity[1]=9"});
  EXPECT_NE(e.find("--set robot.gravity[1]=9: robot.gravity: [1] sets one element of a key with one number per chain"),
            std::string::npos)
      << e;
  e = error_of(kAsymmetric, {"robot.forarm_length[1]=0.6"});
  EXPECT_NE(e.find("robot.forarm_length: unknown key; did you mean 'robot.forearm_length'?"), std::string::npos) << e;
  e = error_of(kAsymmetric, {"robot[1].forearm_length=0.6"});
  EXPECT_NE(e.find("brackets only at the end"), std::string::npos) << e;
  e = error_of(kAsymmetric, {"robot.forearm_length[1]=[0.6]"});
  EXPECT_NE(e.find("one element takes one value"), std::string::npos) << e;
  e = error_of(kAsymmetric, {"robot.forearm_length[1]=0.6e"});
  EXPECT_NE(e.find("robot.forearm_length: chain 2: expected a number"), std::string::npos) << e;
}

TEST(PerChainCase, ElementsAreGivenKeysForEveryCheckAndErrorsNameWhereTheValueCameFrom) {
  const std::string pd = test::source_path("cases/report-pd.toml"),
                    pick = test::source_path("cases/pick-and-place.toml");
  const auto error_of_file = test::case_error_of_file;
  // A key its input kind does not read, given as one element, is refused as the whole key is.
  std::string e = error_of_file(pd, {"input.torque[0]=1"});
  EXPECT_NE(e.find("input.torque: is not used by input kind pd"), std::string::npos) << e;
  // An element beside a catalogue entry that sets the key.
  e = error_of_file(pick, {"drive.motor.catalog=LV200", "drive.motor.resistance[0]=0.5"});
  EXPECT_NE(e.find("--set drive.motor.resistance[0]=0.5: drive.motor.resistance: given with drive.motor.catalog"),
            std::string::npos)
      << e;
  // A bad value of chain 3 in the file stays the file's when --set changes chain 1 ...
  std::string text = kAsymmetric;
  text.replace(text.find("forearm_length = [0.6, 0.62, 0.585]"), 35, "forearm_length = [0.6, 0.62, 20.0]");
  e = error_of(text, {"robot.forearm_length[0]=0.61"});
  EXPECT_NE(e.find("asym.toml:4: robot.forearm_length: chain 3: must be in [0.001, 10] m"), std::string::npos) << e;
  // ... and a bad element is its argument's.
  e = error_of(kAsymmetric, {"robot.forearm_length[1]=20"});
  EXPECT_NE(e.find("--set robot.forearm_length[1]=20: robot.forearm_length: chain 2: must be in [0.001, 10] m"),
            std::string::npos)
      << e;
  // A key with three values that are not one per chain (a vector) takes no element.
  e = error_of(kAsymmetric, {"initial.phi[0]=0.4"});
  EXPECT_NE(e.find("initial.phi: [0] sets one element of a key with one number per chain or arm"), std::string::npos)
      << e;
  // The upper arm's inertia has a default to change one chain of: m1 L1^2 / 3.
  const CaseConfig c = load_case(pd, {"robot.links.upper_arm_inertia[1]=0.01"});
  const double bar = 0.103 * 0.5 * 0.5 / 3.0;
  EXPECT_EQ(*c.robot.links.upper_arm_inertia, PerChain(bar, 0.01, bar));
}

TEST(PerChainKinematics, LinkMassesAloneKeepTheSymmetricWorkspaceBound) {
  RobotConfig heavier = test::report_robot();
  heavier.links.forearm_mass = PerChain(0.124, 0.13, 0.124);
  const WorkspaceBox a = workspace_box(build_model(heavier, ModelConfig{})),
                     b = workspace_box(test::report_model(Variant::lumped));
  EXPECT_EQ(a.lower, b.lower);
  EXPECT_EQ(a.upper, b.upper);
}

// --- runs ---

TEST(PerChainRun, TheSymmetricRobotGivenPerChainIsTheSameRunToTheBit) {
  const std::string base = test::source_path("cases/report-pd.toml");
  const RunResult once = run_in_memory(load_case(base));
  for (const std::vector<std::string>& per_chain :
       {std::vector<std::string>{"robot.forearm_length=[0.6, 0.6, 0.6]", "robot.upper_arm_length=[0.5, 0.5, 0.5]"},
        std::vector<std::string>{"robot.forearm_length[1]=0.6", "robot.base_radius[2]=0.1"}}) {
    const RunResult three = run_in_memory(load_case(base, per_chain));
    ASSERT_TRUE(three.summary.complete);
    for (const char* path : {"state/q", "state/v", "state/lambda", "input/tau"})
      EXPECT_EQ(three.dataset(path), once.dataset(path)) << path;
    EXPECT_EQ(three.summary.stats.steps, once.summary.stats.steps);
  }
}

TEST(PerChainRun, AnAsymmetricCoastConservesEnergy) {
  // No drives, constant torques (the holding torques of the start, whose work is in the energy
  // balance): T + V - W is constant, and its error shrinks with the tolerance.
  std::string text = kAsymmetric;
  text += "[input]\nkind = \"hold\"\n";
  std::vector<double> errors;
  for (const char* rtol : {"1e-7", "1e-10"}) {
    const RunSummary r =
        simulate(parse_case(text, "asym.toml",
                            {std::string("solver.rtol=") + rtol, "initial.platform_velocity=[0.2, 0.1, 0.0]"}),
                 nullptr);
    ASSERT_TRUE(r.complete) << r.failure;
    errors.push_back(r.max_energy_error);
  }
  EXPECT_LT(errors[1], 1e-7);
  EXPECT_LT(errors[1], errors[0]);
}

TEST(PerChainRun, AsymmetricRobotRunsWithEveryFormulationAndTheyAgree) {
  std::string text = kAsymmetric;
  text += "[input]\nkind = \"pd\"\nkp = 200\nkd = 5\namplitude = 0.2\nfrequency = 1.0\noffset = 0.5\n";
  const RunResult reference = run_in_memory(parse_case(text, "asym.toml", {"solver.rtol=1e-9"}));
  ASSERT_TRUE(reference.summary.complete);
  for (const char* formulation : {"baumgarte", "ggl", "projection", "minimal"}) {
    const RunResult r = run_in_memory(
        parse_case(text, "asym.toml", {"solver.rtol=1e-9", std::string("solver.formulation=") + formulation}));
    ASSERT_TRUE(r.summary.complete) << formulation << ": " << r.summary.failure;
    const Eigen::MatrixXd dq = r.dataset("state/q") - reference.dataset("state/q");
    EXPECT_LT(dq.cwiseAbs().maxCoeff(), 1e-6) << formulation;
  }
}

TEST(PerChainStudy, ASweepOverOneChainsKeyVariesThatChainOnly) {
  const std::string base = test::source_path("cases/report-pd.toml");
  StudyDefinition s = study_from_arguments(base, {"robot.forearm_length[2]=0.59,0.61"});
  s.fixed.push_back("simulation.duration=0.1");
  const std::string out = testing::TempDir() + "/per-chain-sweep.h5";
  EXPECT_EQ(sweep_to_file(s, out, SweepOptions{}).done, 2);
  std::string text;
  bool found = false;
  for (const StudyColumn& c : read_study_columns(out, text))
    if (c.path == "runs/parameters/robot.forearm_length[2]") {
      found = true;
      EXPECT_EQ(c.values, (std::vector<double>{0.59, 0.61}));
    }
  EXPECT_TRUE(found);
  // Each run is the case with that chain's forearm, the others as the file gives them.
  const CaseConfig second = load_case(base, expand_study(s)[1].overrides);
  EXPECT_EQ(second.robot.forearm_length, PerChain(0.6, 0.6, 0.61));
}

TEST(PerChainStudy, MonteCarloOverOneChainsKeyIsAValidStudy) {
  const std::string study =
      test::temp_file("per-chain-mc.toml", "case = \"" + test::source_path("cases/report-pd.toml") +
                                               "\"\n[random]\nsamples = 4\nseed = 3\n"
                                               "[[random.parameter]]\nkey = \"robot.forearm_length[1]\"\n"
                                               "distribution = \"normal\"\nmean = 0.6\nstd = 0.001\n");
  const auto points = expand_study(load_study(study));
  ASSERT_EQ(points.size(), 4u);
  for (const StudyPoint& p : points) {
    const CaseConfig c = load_case(test::source_path("cases/report-pd.toml"), p.overrides);
    EXPECT_EQ(c.robot.forearm_length[0], 0.6);
    EXPECT_NE(c.robot.forearm_length[1], 0.6);
    EXPECT_NEAR(c.robot.forearm_length[1], 0.6, 0.01);
  }
}

}  // namespace
}  // namespace deltasim
