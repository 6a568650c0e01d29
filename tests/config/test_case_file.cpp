// Case files: the bundled cases parse to what they say, --set overrides work, and every kind of
// mistake gives a message naming the file (or --set argument), line and key.
#include <gtest/gtest.h>

#include <fstream>

#include "deltasim/config/case_file.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

using test::source_path;

const char* kMinimal = R"(name = "t"
[robot.links]
upper_arm_mass = 0.103
forearm_mass = 0.124
[initial]
phi = [0.5, 0.5, 0.5]
)";

std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    parse_case(text, "case.toml", overrides);
  } catch (const CaseError& e) {
    return e.what();
  }
  return "";
}

TEST(CaseFile, BundledReportPdIsTheReportScenario) {
  const CaseConfig c = load_case(source_path("cases/report-pd.toml"));
  EXPECT_EQ(c.name, "report-pd");
  EXPECT_EQ(c.model.variant, Variant::lumped);
  EXPECT_EQ(c.model.alpha, 0.5);
  EXPECT_EQ(*c.robot.links.upper_arm_mass, 0.103);
  EXPECT_EQ(*c.robot.links.forearm_mass, 0.124);
  EXPECT_EQ(c.solver.rtol, 1e-8);
  EXPECT_EQ(c.simulation.duration, 2.0);
  EXPECT_EQ(c.output.interval, 1e-3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(c.input.motors[i].kind, InputKind::pd);
    EXPECT_EQ(c.input.motors[i].kp, 200.0);
    EXPECT_EQ(c.input.motors[i].kd, 5.0);
    EXPECT_NEAR(c.input.motors[i].phase, 2 * M_PI * i / 3, 1e-15);
  }
  EXPECT_EQ(load_case(source_path("cases/report-pd-seed.toml")).model.variant, Variant::seed);
  EXPECT_TRUE(load_case(source_path("cases/report-coast.toml")).initial.platform_velocity);
}

TEST(CaseFile, DefaultsApplyToOmittedKeys) {
  const CaseConfig c = parse_case(kMinimal, "case.toml");
  EXPECT_EQ(c.robot.upper_arm_length, 0.5);
  EXPECT_EQ(c.solver.linear_solver, LinearSolverKind::klu);
  EXPECT_EQ(c.solver.atol_angle, c.solver.rtol);
  EXPECT_FALSE(c.solver.multipliers_in_error_test);
  EXPECT_EQ(c.input.motors[0].kind, InputKind::hold);
}

TEST(CaseFile, SetOverridesPublicKeys) {
  const CaseConfig c = parse_case(kMinimal, "case.toml",
                                  {"model.variant=seed", "model.alpha=0.3", "solver.formulation=index1",
                                   "solver.linear_solver=dense", "solver.rtol=1e-10", "simulation.duration=0.5",
                                   "output.interval=0.01", "robot.links.forearm_mass=0.2"});
  EXPECT_EQ(c.model.variant, Variant::seed);
  EXPECT_EQ(c.model.alpha, 0.3);
  EXPECT_EQ(c.solver.linear_solver, LinearSolverKind::dense);
  EXPECT_EQ(c.solver.rtol, 1e-10);
  EXPECT_EQ(c.simulation.duration, 0.5);
  EXPECT_EQ(c.output.interval, 0.01);
  EXPECT_EQ(*c.robot.links.forearm_mass, 0.2);
  EXPECT_EQ(c.overrides.size(), 8u);
}

TEST(CaseFile, SyntaxErrorNamesFileAndLine) {
  const std::string e = error_of("[robot]\nupper_arm_length = = 3\n");
  EXPECT_NE(e.find("case.toml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("syntax error"), std::string::npos) << e;
}

TEST(CaseFile, UnknownKeySuggestsTheNearestName) {
  const std::string e = error_of(std::string(kMinimal) + "[model]\nvarient = \"seed\"\n");
  EXPECT_NE(e.find("case.toml:8"), std::string::npos) << e;
  EXPECT_NE(e.find("model.varient: unknown key; did you mean 'model.variant'?"), std::string::npos) << e;
}

TEST(CaseFile, UnknownSectionIsRejected) {
  const std::string e = error_of(std::string(kMinimal) + "[solvr]\nrtol = 1e-6\n");
  EXPECT_NE(e.find("solvr: unknown key; did you mean 'solver'?"), std::string::npos) << e;
}

TEST(CaseFile, WrongTypeSaysWhatWasExpected) {
  const std::string e = error_of(std::string(kMinimal) + "[solver]\nrtol = \"tight\"\n");
  EXPECT_NE(e.find("case.toml:8: solver.rtol: expected a number, got the string \"tight\""), std::string::npos) << e;
}

TEST(CaseFile, OutOfRangeValuesAreRejected) {
  EXPECT_NE(error_of(std::string(kMinimal) + "[model]\nalpha = 1.5\n").find("model.alpha: must be in [0, 1]"), std::string::npos);
  EXPECT_NE(error_of(std::string(kMinimal) + "[solver]\nrtol = 0\n").find("solver.rtol: must be in (0, 1)"), std::string::npos);
  EXPECT_NE(error_of(std::string(kMinimal) + "[robot]\nforearm_length = -0.6\n").find("robot.forearm_length: must be positive"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kMinimal) + "[simulation]\nduration = nan\n").find("must be finite"), std::string::npos);
  EXPECT_NE(error_of(std::string(kMinimal) + "[solver]\nmax_order = 7\n").find("solver.max_order: must be 1 to 5"), std::string::npos);
}

TEST(CaseFile, UnknownEnumValueListsTheChoices) {
  const std::string e = error_of(kMinimal, {"model.variant=lumpd"});
  EXPECT_NE(e.find("--set model.variant=lumpd"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean \"lumped\"?"), std::string::npos) << e;
}

TEST(CaseFile, UnreachablePoseNamesTheKey) {
  const std::string e = error_of(R"([robot.links]
upper_arm_mass = 0.103
forearm_mass = 0.124
[initial]
position = [0.0, 0.0, -1.5]
)");
  EXPECT_NE(e.find("case.toml:5: initial.position"), std::string::npos) << e;
  EXPECT_NE(e.find("outside the workspace"), std::string::npos) << e;
}

TEST(CaseFile, ForearmsTooShortToAssembleAreRejected) {
  const std::string e = error_of(kMinimal, {"robot.forearm_length=0.1"});
  EXPECT_NE(e.find("initial.phi"), std::string::npos) << e;
  EXPECT_NE(e.find("cannot be assembled"), std::string::npos) << e;
}

TEST(CaseFile, SetOnAMissingKeyIsAnUnknownKey) {
  const std::string e = error_of(kMinimal, {"solver.rtoll=1e-6"});
  EXPECT_NE(e.find("--set solver.rtoll=1e-6: solver.rtoll: unknown key; did you mean 'solver.rtol'?"), std::string::npos) << e;
}

TEST(CaseFile, SetWithABadValueNamesTheArgument) {
  const std::string e = error_of(kMinimal, {"solver.rtol=abc"});
  EXPECT_NE(e.find("--set solver.rtol=abc: solver.rtol: expected a number"), std::string::npos) << e;
  EXPECT_NE(error_of(kMinimal, {"solver"}).find("expected KEY.PATH=VALUE"), std::string::npos);
}

TEST(CaseFile, ContradictoryMassSpecificationsAreRejected) {
  const std::string e = error_of(std::string(kMinimal), {"robot.links.density=7800"});
  EXPECT_NE(e.find("not both"), std::string::npos) << e;
}

TEST(CaseFile, InputKeysMustBelongToTheChosenKind) {
  const std::string e = error_of(std::string(kMinimal) + "[input]\nkind = \"hold\"\nkp = 3\n");
  EXPECT_NE(e.find("input.kp: is not used by input kind hold"), std::string::npos) << e;
}

TEST(CaseFile, TorqueTableIsReadRelativeToTheCase) {
  const std::string dir = testing::TempDir();
  std::ofstream(dir + "/tau.csv") << "time,tau1,tau2,tau3\n0,1,2,3\n0.5,1.5,2.5,3.5\n1,2,3,4\n";
  const CaseConfig c = parse_case(std::string(kMinimal) + "[input]\nkind = \"table\"\nfile = \"tau.csv\"\n", dir + "/case.toml");
  EXPECT_EQ(c.input.motors[2].table_torque, (std::vector<double>{3, 3.5, 4}));
  std::ofstream(dir + "/bad.csv") << "time,tau1,tau2,tau3\n0,1,2,3\n0,1,2\n";
  try {
    parse_case(std::string(kMinimal) + "[input]\nkind = \"table\"\nfile = \"bad.csv\"\n", dir + "/case.toml");
    FAIL() << "a malformed table was accepted";
  } catch (const CaseError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:3"), std::string::npos) << e.what();
  }
}

TEST(CaseFile, EditDistance) {
  EXPECT_EQ(edit_distance("rtol", "rtoll"), 1u);
  EXPECT_EQ(edit_distance("varient", "variant"), 1u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
}

}  // namespace
}  // namespace deltasim
