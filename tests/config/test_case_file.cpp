// Case files: the bundled cases parse to what they say, --set overrides work, and every kind of
// mistake gives a message naming the file (or --set argument), line and key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "deltasim/analysis/drift_study.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/simulation/case_warnings.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

using test::source_path;

const std::string kMinimal = R"(name = "t"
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
  EXPECT_EQ(*c.robot.links.upper_arm_mass, PerChain(0.103));
  EXPECT_EQ(*c.robot.links.forearm_mass, PerChain(0.124));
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
  EXPECT_EQ(c.robot.upper_arm_length, PerChain(0.5));
  EXPECT_EQ(c.solver.linear_solver, LinearSolverKind::klu);
  EXPECT_EQ(c.solver.angle_atol(), c.solver.rtol);
  EXPECT_FALSE(c.solver.multipliers_in_error_test);
  EXPECT_EQ(c.input.motors[0].kind, InputKind::hold);
}

TEST(CaseFile, SetOverridesPublicKeys) {
  const CaseConfig c = parse_case(
      kMinimal, "case.toml",
      {"model.variant=seed", "model.alpha=0.3", "solver.formulation=index1", "solver.linear_solver=dense",
       "solver.rtol=1e-10", "simulation.duration=0.5", "output.interval=0.01", "robot.links.forearm_mass=0.2"});
  EXPECT_EQ(c.model.variant, Variant::seed);
  EXPECT_EQ(c.model.alpha, 0.3);
  EXPECT_EQ(c.solver.linear_solver, LinearSolverKind::dense);
  EXPECT_EQ(c.solver.rtol, 1e-10);
  EXPECT_EQ(c.simulation.duration, 0.5);
  EXPECT_EQ(c.output.interval, 0.01);
  EXPECT_EQ(*c.robot.links.forearm_mass, PerChain(0.2));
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

TEST(CaseFile, DidYouMeanAtEveryLevel) {
  // A misspelt table in the file is named as the table (its header is what to change).
  std::string e = error_of(std::string(kMinimal) + "[robt]\nforearm_length = 0.6\n");
  EXPECT_NE(e.find("case.toml:7: robt: unknown key; did you mean 'robot'?"), std::string::npos) << e;
  // Case does not count, in the file and in --set, at any depth.
  e = error_of(std::string(kMinimal) + "[robot]\nForearm_Length = 0.6\n");
  EXPECT_NE(e.find("robot.Forearm_Length: unknown key; did you mean 'robot.forearm_length'?"), std::string::npos) << e;
  e = error_of(kMinimal, {"Robot.Forearm_Length=0.6"});
  EXPECT_NE(
      e.find("--set Robot.Forearm_Length=0.6: Robot.Forearm_Length: unknown key; did you mean 'robot.forearm_length'?"),
      std::string::npos)
      << e;
  e = error_of(kMinimal, {"robot.links.FOREARM_MASS=0.1"});
  EXPECT_NE(e.find("did you mean 'robot.links.forearm_mass'?"), std::string::npos) << e;
  // A --set through a misspelt table: corrected as far down as its keys are near misses.
  e = error_of(kMinimal, {"drive.motr.resistance=1"});
  EXPECT_NE(e.find("drive.motr.resistance: unknown key; did you mean 'drive.motor.resistance'?"), std::string::npos)
      << e;
  e = error_of(kMinimal, {"drive.motr.Kt=1"});
  EXPECT_NE(e.find("drive.motr: unknown key; did you mean 'drive.motor'?"), std::string::npos) << e;
  // Nothing near: the table's keys instead of a guess.
  e = error_of(kMinimal, {"drive.mode=position", "drive.motor.Kt=0.2"});
  EXPECT_NE(
      e.find("drive.motor.Kt: unknown key (drive.motor has: back_emf_constant, catalog, housing_thermal_resistance, "
             "housing_time_constant, inductance, max_speed, max_winding_temperature, peak_torque, rated_current, "
             "rated_torque, resistance, resistance_temperature, rotor_inertia, torque_constant, "
             "winding_thermal_resistance, winding_time_constant)"),
      std::string::npos)
      << e;
  EXPECT_EQ(e.find("did you mean"), std::string::npos) << e;
}

TEST(CaseFile, ErrorsFromASetValueAreReportedAtTheSetArgument) {
  // The check that fails reads the value set, though the key it names sits in the file.
  const std::string pp = source_path("cases/pick-and-place.toml");
  const auto error_of_file = test::case_error_of_file;
  std::string e = error_of_file(pp, {"trajectory.across=1.0"});
  EXPECT_EQ(e.find("--set trajectory.across=1.0: trajectory.across: trajectory: waypoint 2 at"), 0u) << e;
  EXPECT_NE(e.find("outside the workspace"), std::string::npos) << e;
  e = error_of_file(pp, {"output.interval=1e-3", "trajectory.cycle_time=0.6", "trajectory.lift=2"});
  EXPECT_EQ(e.find("--set trajectory.lift=2: trajectory.lift: "), 0u) << e;  // the key that moved the path
  e = error_of_file(pp, {"simulation.duration=1e-4"});
  EXPECT_EQ(e.find("--set simulation.duration=1e-4: output.interval: must be in (0, simulation.duration]"), 0u) << e;
  e = error_of_file(pp, {"trajectory.kind=waypoints"});
  EXPECT_EQ(e.find("--set trajectory.kind=waypoints: trajectory.waypoints: missing required key"), 0u) << e;
  e = error_of_file(pp, {"solver.formulation=ggl", "solver.integrator=arkode"});
  EXPECT_EQ(e.find("--set solver.formulation=ggl: solver.formulation: solver.integrator = arkode integrates the "
                   "task-space ODE: it needs minimal, not ggl"),
            0u)
      << e;
  e = error_of_file(pp, {"solver.integrator=arkode", "solver.arkode_order=2"});
  EXPECT_EQ(e.find("--set solver.arkode_order=2: solver.arkode_order: must be 3 to 5 with drive.mode = position"), 0u)
      << e;
  EXPECT_EQ(error_of_file(pp, {"solver.integrator=arkode", "solver.arkode_order=5"}), "");
  e = error_of_file(pp, {"drive.position_loop.sample_rate=1000", "solver.arkode_order=2"});  // auto takes arkode
  EXPECT_NE(e.find("must be 3 to 5 with drive.mode = position"), std::string::npos) << e;
  EXPECT_EQ(error_of_file(pp, {"solver.arkode_order=2"}), "");  // continuous: auto takes IDA, which ignores it
  EXPECT_EQ(error_of_file(source_path("cases/report-pd.toml"), {"solver.integrator=arkode", "solver.arkode_order=2"}),
            "");  // without drive states the explicit methods of order 2 to 8 are there
  e = error_of_file(source_path("cases/report-pd.toml"), {"input.kind=hold"});
  EXPECT_EQ(e.find("--set input.kind=hold: input."), 0u) << e;
  EXPECT_NE(e.find("is not used by input kind hold"), std::string::npos) << e;
  e = error_of_file(source_path("cases/report-pd.toml"), {"robot.forearm_length=0.1"});
  EXPECT_EQ(e.find("--set robot.forearm_length=0.1: initial.phi: "), 0u) << e;
  // Without a --set, the file's line as before.
  e = error_of(std::string(kMinimal) + "[simulation]\nduration = 1e-4\n");
  EXPECT_NE(e.find("case.toml: output.interval: must be in (0, simulation.duration]"), std::string::npos) << e;
}

TEST(CaseWarnings, ATrajectoryNothingFollowsAndDurationsThatCutOrOutlastIt) {
  const CaseConfig quintic = load_case(source_path("cases/report-quintic.toml"));
  std::vector<std::string> w = case_warnings(quintic);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("input kind hold does not follow it"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("input.kind = \"tracking\""), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("drive.mode = \"position\""), std::string::npos) << w[0];
  EXPECT_TRUE(case_warnings(quintic, CaseUse::inverse).empty());  // inverse follows it
  w = case_warnings(load_case(source_path("cases/report-quintic.toml"), {"drive.mode=voltage"}));
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("drive mode voltage does not follow it"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("set drive.mode = \"position\" to follow it"), std::string::npos) << w[0];
  // The bundled cases that follow their trajectory do so over its length: no warning.
  for (const char* name : {"pick-and-place.toml", "pick-and-place-torque.toml", "report-pd.toml", "report-coast.toml"})
    EXPECT_TRUE(case_warnings(load_case(source_path(std::string("cases/") + name))).empty()) << name;
  const std::string pp = source_path("cases/pick-and-place.toml");
  w = case_warnings(load_case(pp, {"simulation.duration=0.5"}));
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("simulation.duration = 0.5 s is shorter than the trajectory (1.2 s): the motion is cut at 0.5 s"),
            std::string::npos)
      << w[0];
  w = case_warnings(load_case(pp, {"simulation.duration=3"}));
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("is 1.8 s longer than the trajectory (1.2 s)"), std::string::npos) << w[0];
  EXPECT_TRUE(case_warnings(load_case(pp, {"simulation.duration=1.5"})).empty());  // time to settle
  w = case_warnings(load_case(source_path("cases/report-quintic.toml"), {"simulation.duration=0.3"}), CaseUse::inverse);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("shorter than the trajectory (0.4 s)"), std::string::npos) << w[0];
}

TEST(CaseFile, WrongTypeSaysWhatWasExpected) {
  const std::string e = error_of(std::string(kMinimal) + "[solver]\nrtol = \"tight\"\n");
  EXPECT_NE(e.find("case.toml:8: solver.rtol: expected a number, got the string \"tight\""), std::string::npos) << e;
}

TEST(CaseFile, OutOfRangeValuesAreRejected) {
  EXPECT_NE(error_of(std::string(kMinimal) + "[model]\nalpha = 1.5\n").find("model.alpha: must be in [0, 1]"),
            std::string::npos);
  EXPECT_NE(
      error_of(std::string(kMinimal) + "[solver]\nrtol = 0\n").find("solver.rtol: must be in [1e-14, 0.1], got 0"),
      std::string::npos);
  EXPECT_NE(error_of(std::string(kMinimal) + "[robot]\nforearm_length = -0.6\n")
                .find("robot.forearm_length: must be positive"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kMinimal) + "[simulation]\nduration = nan\n").find("must be finite"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kMinimal) + "[solver]\nmax_order = 7\n").find("solver.max_order: must be 1 to 5"),
            std::string::npos);
}

TEST(CaseFile, UnknownEnumValueListsTheChoices) {
  const std::string e = error_of(kMinimal, {"model.variant=lumpd"});
  EXPECT_NE(e.find("--set model.variant=lumpd"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean \"lumped\"?"), std::string::npos) << e;
}

TEST(CaseFile, OutputCompressionIsNoneUnlessDeflateIsAsked) {
  EXPECT_EQ(parse_case(kMinimal, "case.toml").output.compression, OutputCompression::none);
  EXPECT_EQ(parse_case(kMinimal, "case.toml", {"output.compression=deflate"}).output.compression,
            OutputCompression::deflate);
  const std::string e = error_of(std::string(kMinimal) + "[output]\ncompression = \"gzip\"\n");
  EXPECT_NE(e.find("output.compression"), std::string::npos) << e;
  EXPECT_NE(e.find("deflate"), std::string::npos) << e;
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

TEST(CaseFile, AnUnreachableStartNamesTheArmAndTheReachableHeights) {
  const std::string e = error_of(R"([robot.links]
upper_arm_mass = 0.103
forearm_mass = 0.124
[initial]
position = [0.3, 0.2, -1.0]
)");
  EXPECT_NE(e.find("arm 2 cannot reach it"), std::string::npos) << e;
  EXPECT_NE(e.find("the platform reaches z from"), std::string::npos) << e;
}

TEST(CaseFile, MillimetresAndGramsWhereMetresAndKilogramsBelongAreNamed) {
  const std::string length = error_of(kMinimal, {"robot.forearm_length=350"});
  EXPECT_NE(
      length.find(
          "robot.forearm_length: must be in [0.001, 10] m, got 350 m: a length in millimetres? lengths are in metres"),
      std::string::npos)
      << length;
  const std::string mass = error_of(kMinimal, {"robot.platform_mass=500000"});
  EXPECT_NE(mass.find("got 500000 kg: a mass in grams? masses are in kilograms"), std::string::npos) << mass;
  const std::string width = error_of(kMinimal, {"robot.links.width=5.3"});
  EXPECT_NE(width.find("robot.links.width: must be in [0.0001, 1] m, got 5.3 m: a length in millimetres?"),
            std::string::npos)
      << width;
  // Out of range in either unit: no guess.
  const std::string huge = error_of(kMinimal, {"robot.forearm_length=50000"});
  EXPECT_NE(huge.find("got 50000"), std::string::npos) << huge;
  EXPECT_EQ(huge.find("millimetres"), std::string::npos) << huge;
}

TEST(CaseFile, ForearmsTooShortToAssembleAreRejected) {
  const std::string e = error_of(kMinimal, {"robot.forearm_length=0.1"});
  EXPECT_NE(e.find("initial.phi"), std::string::npos) << e;
  EXPECT_NE(e.find("cannot be assembled"), std::string::npos) << e;
}

TEST(CaseFile, SetOnAMissingKeyIsAnUnknownKey) {
  const std::string e = error_of(kMinimal, {"solver.rtoll=1e-6"});
  EXPECT_NE(e.find("--set solver.rtoll=1e-6: solver.rtoll: unknown key; did you mean 'solver.rtol'?"),
            std::string::npos)
      << e;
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

// ---- Per-arm motor and gearbox data ---------------------------------------------------------

const std::string kPerArm = kMinimal + R"([drive]
mode = "position"
[drive.motor]
resistance = [0.35, 0.7, 0.35]
inductance = 0.5e-3
[drive.gearbox]
ratio = [50, 60, 70]
)";

TEST(CasePerArm, MotorAndGearboxKeysTakeANumberOrOnePerArm) {
  const CaseConfig c = parse_case(kPerArm, "case.toml");
  const DriveConfig& d = c.drive;
  EXPECT_EQ(d.motors[0].resistance, 0.35);
  EXPECT_EQ(d.motors[1].resistance, 0.7);
  EXPECT_EQ(d.motors[2].resistance, 0.35);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(d.motors[i].inductance, 0.5e-3);  // a number: every arm
    EXPECT_EQ(d.gearboxes[i].ratio, 50.0 + 10 * i);
    EXPECT_EQ(d.gearboxes[i].efficiency, GearboxConfig{}.efficiency);  // not given: the default
  }
  EXPECT_FALSE(d.alike_on_every_arm());
  // --set takes the array form too, and the gains not given follow each arm's motor.
  const CaseConfig set =
      parse_case(kMinimal, "case.toml", {"drive.mode=position", "drive.motor.inductance=[1e-3, 2e-3, 1e-3]"});
  EXPECT_EQ(set.drive.motors[1].inductance, 2e-3);
  const CurrentLoopConfig& loop = set.drive.current_loop;
  EXPECT_EQ(loop.proportional_gain(set.drive.motors[1]), 2 * loop.proportional_gain(set.drive.motors[0]));
  // Three equal numbers are one motor on every arm.
  EXPECT_TRUE(parse_case(kMinimal, "case.toml", {"drive.mode=position", "drive.gearbox.ratio=[40, 40, 40]"})
                  .drive.alike_on_every_arm());
}

TEST(CasePerArm, ABadArrayNamesTheFileLineKeyAndArm) {
  auto with = [](const std::string& line) {
    return error_of(kMinimal + "[drive]\nmode = \"position\"\n[drive.gearbox]\nviscous = 0.1\n" + line + "\n");
  };
  // kMinimal has 6 lines; the key under test sits on line 11.
  EXPECT_EQ(
      with("ratio = [50, 60]"),
      "case.toml:11: drive.gearbox.ratio: expected a number or an array of 3 numbers (one per arm), got an array of 2");
  EXPECT_EQ(
      with("ratio = [50, 60, 70, 80]"),
      "case.toml:11: drive.gearbox.ratio: expected a number or an array of 3 numbers (one per arm), got an array of 4");
  EXPECT_EQ(with("coulomb = [0.5, \"x\", 0.5]"),
            "case.toml:11: drive.gearbox.coulomb: arm 2: expected a number, got the string \"x\"");
  EXPECT_EQ(with("ratio = [50, [60], 70]"),
            "case.toml:11: drive.gearbox.ratio: arm 2: expected a number, got an array");
  EXPECT_EQ(with("ratio = [50, 60, -1]"), "case.toml:11: drive.gearbox.ratio: arm 3: must be positive, got -1");
  EXPECT_NE(
      with("efficiency = [0.9, 0.3, 0.9]").find("case.toml:11: drive.gearbox.efficiency: arm 2: must be in [0.5, 1]"),
      std::string::npos);
  EXPECT_EQ(with("ratio = -1"), "case.toml:11: drive.gearbox.ratio: must be positive, got -1");  // one number: no arm
  // At the --set argument that gave it.
  EXPECT_EQ(error_of(kMinimal, {"drive.mode=position", "drive.motor.resistance=[1, 2]"}),
            "--set drive.motor.resistance=[1, 2]: drive.motor.resistance: expected a number or an array of 3 numbers "
            "(one per "
            "arm), got an array of 2");
  EXPECT_NE(error_of(kMinimal, {"drive.mode=position", "drive.motor.resistance=[1, 2, 2e9]"})
                .find("drive.motor.resistance: arm 3: must be in [0.0001, 1000] ohm, got 2000000000"),
            std::string::npos);
}

TEST(CaseFile, TorqueTableIsReadRelativeToTheCase) {
  const std::string dir = testing::TempDir();
  std::ofstream(dir + "/tau.csv") << "time,tau1,tau2,tau3\n0,1,2,3\n0.5,1.5,2.5,3.5\n1,2,3,4\n";
  const CaseConfig c =
      parse_case(std::string(kMinimal) + "[input]\nkind = \"table\"\nfile = \"tau.csv\"\n", dir + "/case.toml");
  EXPECT_EQ(c.input.motors[2].table_torque, (std::vector<double>{3, 3.5, 4}));
  std::ofstream(dir + "/bad.csv") << "time,tau1,tau2,tau3\n0,1,2,3\n0,1,2\n";
  try {
    parse_case(std::string(kMinimal) + "[input]\nkind = \"table\"\nfile = \"bad.csv\"\n", dir + "/case.toml");
    FAIL() << "a malformed table was accepted";
  } catch (const CaseError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:3"), std::string::npos) << e.what();
  }
}

// --- Bounded input (issue 10) ---

std::string load_error(const std::string& file) {
  try {
    load_case(file);
  } catch (const CaseError& e) {
    return e.what();
  }
  return "";
}

std::string repeat(const std::string& s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

/// "a.a.a" with n parts.
std::string dotted(int n) {
  std::string s = "a";
  return s.append(repeat(".a", n - 1));
}

const std::string kTooDeep = "nested deeper than 32 levels";

TEST(CaseBounds, ADirectoryIsRefusedByName) {
  const std::string dir = testing::TempDir() + "/a-directory.toml";
  std::filesystem::create_directories(dir);
  const std::string e = load_error(dir);
  EXPECT_NE(e.find(dir + ": the case file is a directory; it must be a regular file"), std::string::npos) << e;
}

TEST(CaseBounds, AFileOverOneMebibyteIsRefused) {
  const std::string file = testing::TempDir() + "/large.toml";
  {
    std::ofstream out(file);
    out << kMinimal;
    out << "#" << std::string(std::size_t{1} << 20, 'x') << "\n";  // a valid comment: only the size is wrong
  }
  const std::string e = load_error(file);
  EXPECT_NE(e.find(file + ": the case file is larger than 1 MiB"), std::string::npos) << e;
  std::ofstream(file) << kMinimal << "#" << std::string(1000, 'x') << "\n";
  EXPECT_EQ(load_error(file), "");  // below the limit it loads
}

TEST(CaseBounds, DeepDottedKeysAreRejectedAtTheirLine) {
  // Under [initial]: at the limit it is an ordinary unknown key; one above, a nesting error.
  EXPECT_NE(error_of(kMinimal + dotted(31) + " = 1\n").find("unknown key"), std::string::npos);
  const std::string e = error_of(kMinimal + dotted(32) + " = 1\n");
  EXPECT_NE(e.find("case.toml:7: " + kTooDeep), std::string::npos) << e;
  // Blanks around the dots and quoted parts count too.
  const std::string spaced = error_of(kMinimal + "\n" + "a" + repeat(" . 'a'", 40) + " = 1\n");
  EXPECT_NE(spaced.find("case.toml:8: " + kTooDeep), std::string::npos) << spaced;
}

TEST(CaseBounds, DeepTableHeadersAreRejected) {
  std::string e = error_of(kMinimal + "[" + dotted(40) + "]\n");
  EXPECT_NE(e.find("case.toml:7: " + kTooDeep), std::string::npos) << e;
  e = error_of(kMinimal + "[[" + dotted(40) + "]]\n");
  EXPECT_NE(e.find("case.toml:7: " + kTooDeep), std::string::npos) << e;
  // The header's depth adds to the keys below it.
  e = error_of(kMinimal + "[" + dotted(20) + "]\nx = 1\n" + dotted(20) + " = 1\n");
  EXPECT_NE(e.find("case.toml:9: " + kTooDeep), std::string::npos) << e;
}

TEST(CaseBounds, DeepArraysAndInlineTablesAreRejected) {
  std::string e = error_of(kMinimal + "x = " + repeat("[", 40) + repeat("]", 40) + "\n");
  EXPECT_NE(e.find("case.toml:7: " + kTooDeep), std::string::npos) << e;
  e = error_of(kMinimal + "x = " + repeat("{a = ", 40) + "1" + repeat("}", 40) + "\n");
  EXPECT_NE(e.find("case.toml:7: " + kTooDeep), std::string::npos) << e;
  // Dotted keys inside inline tables inside arrays: every level counts.
  e = error_of(kMinimal + "x = [{" + dotted(35) + " = 1}]\n");
  EXPECT_NE(e.find("case.toml:7: " + kTooDeep), std::string::npos) << e;
}

TEST(CaseBounds, TheFiftyThousandLevelCasesOfTheIssueAreRejected) {
  for (const std::string& deep : {dotted(50000) + " = 1", std::string("[").append(dotted(50000)) + "]"}) {
    const std::string e = error_of(kMinimal + deep + "\n");
    EXPECT_NE(e.find("case.toml:7: " + kTooDeep), std::string::npos) << e.substr(0, 200);
  }
}

TEST(CaseBounds, BracketsInStringsAndCommentsDoNotCount) {
  const std::string b = repeat("[{", 40);
  const std::vector<std::string> names = {
      "\"" + b + "\"",                                      // basic string
      "\"\\\"" + b + "\"",                                  // an escaped quote does not end it
      "'" + b + "'",                                        // literal string
      "\"\"\"\n" + b + "\n\"\" \\\"\"\"\n" + b + "\"\"\"",  // multi-line basic with quotes inside
      "'''\n" + b + "\n'' '\n''''",                         // multi-line literal, an extra quote at the end
      "\"x\" # " + b,                                       // comment
  };
  const std::string rest = kMinimal.substr(kMinimal.find('\n') + 1);
  for (const std::string& name : names) {
    const std::string text = "name = " + name + "\n" + rest;
    EXPECT_EQ(error_of(text), "") << text;
  }
  // A quoted key with dots is one part.
  const std::string e = error_of(kMinimal + "\"" + dotted(40) + "\" = 1\n");
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}

TEST(CaseBounds, StringsEndWhereTomlEndsThem) {
  // Deep brackets right after a string that a careless scanner would think is still open.
  const std::string deep = repeat("[", 40) + repeat("]", 40);
  for (const std::string first : {"'C:\\'", "\"\\\\\"", "\"\"\"a\"\"\"\"", "'''a'''''"}) {
    const std::string e = error_of(kMinimal + "x = [" + first + ", " + deep + "]\n");
    EXPECT_NE(e.find("case.toml:7: " + kTooDeep), std::string::npos) << first << ": " << e;
  }
  // A multi-line string moves the line count on.
  const std::string e = error_of(kMinimal + "s = \"\"\"\n\n\"\"\"\nx = " + deep + "\n");
  EXPECT_NE(e.find("case.toml:10: " + kTooDeep), std::string::npos) << e;
}

TEST(CaseBounds, SetValuesAndKeyPathsAreBoundedToo) {
  std::string e = error_of(kMinimal, {"name=" + repeat("[", 40) + repeat("]", 40)});
  EXPECT_NE(e.find(kTooDeep), std::string::npos) << e;
  e = error_of(kMinimal, {"name={" + dotted(50000) + " = 1}"});
  EXPECT_NE(e.find(kTooDeep), std::string::npos) << e.substr(0, 200);
  EXPECT_LT(e.size(), 400u);  // the argument is shortened in the message
  e = error_of(kMinimal, {dotted(40) + "=1"});
  EXPECT_NE(e.find("the key path has more than 32 parts"), std::string::npos) << e.substr(0, 200);
  // The key path and the value nest together.
  e = error_of(kMinimal, {dotted(20) + "=" + repeat("[", 20) + repeat("]", 20)});
  EXPECT_NE(e.find(kTooDeep), std::string::npos) << e;
}

TEST(CaseSet, AControlCharacterIsRejected) {
  std::string e = error_of(kMinimal, {"solver.rtol=1e-6\nmax_order=1"});
  EXPECT_NE(e.find("--set solver.rtol=1e-6\\nmax_order=1: contains a newline: give one KEY.PATH=VALUE per --set"),
            std::string::npos)
      << e;
  e = error_of(kMinimal, {"name=a\tb"});
  EXPECT_NE(e.find("contains a tab"), std::string::npos) << e;
  e = error_of(kMinimal, {std::string("name=a\x01") + "b"});
  EXPECT_NE(e.find("--set name=a\\x01b: contains a control character"), std::string::npos) << e;
}

TEST(CaseSet, ATableValueIsRejectedWithTheOneKeyForm) {
  // A whole-table replacement would drop the case's other [solver] keys.
  const std::string text = kMinimal + "[solver]\nmax_order = 3\n";
  std::string e = error_of(text, {"solver={rtol=1e-6}"});
  EXPECT_NE(e.find("--set solver={rtol=1e-6}: --set takes one key: use --set solver.rtol=1e-6"), std::string::npos)
      << e;
  e = error_of(text, {"drive={motor = {resistance = 1.5}}"});
  EXPECT_NE(e.find("use --set drive.motor.resistance=1.5"), std::string::npos) << e;
  e = error_of(text, {"robot.links={}"});
  EXPECT_NE(e.find("use --set robot.links.KEY=VALUE"), std::string::npos) << e;
  // Arrays and scalars still work.
  EXPECT_EQ(error_of(text, {"solver.rtol=1e-6", "initial.phi=[0.4, 0.5, 0.5]"}), "");
}

TEST(CaseSet, EmptyKeyPartsAreRejected) {
  for (const std::string arg : {"solver.=1", ".x=1", "a..b=1", "solver.rtol.=1"}) {
    const std::string e = error_of(kMinimal, {arg});
    EXPECT_NE(e.find("--set " + arg + ": empty key in '" + arg.substr(0, arg.find('=')) + "'"), std::string::npos)
        << arg << ": " << e;
  }
}

TEST(CaseRanges, ExtremeValuesAreRejectedAtTheKeyWithTheRange) {
  // {overrides, the key and range the message must name}; the last override is the extreme one.
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"robot.gravity=1e308"}, "robot.gravity: must be in [0, 100] m/s^2, got 1e+308"},
      {{"input.kind=\"pd\"", "input.kp=1e308"}, "input.kp: must be in [0, 1e+07] N m/rad"},
      {{"input.kind=\"pd\"", "input.kd=[1, 1, 1e308]"}, "input.kd: must be in [0, 1e+06] N m s/rad"},
      {{"solver.rtol=1e-300"}, "solver.rtol: must be in [1e-14, 0.1], got 1e-300"},
      {{"solver.max_step=5e-324"}, "solver.max_step: must be 0 (no limit) or in [1e-09, 1e+09] s"},
      {{"solver.initial_step=1e-300"}, "solver.initial_step: must be 0 (IDA's choice) or in [1e-12, 1e+09] s"},
      {{"solver.atol_angle=1e-300"}, "solver.atol_angle: must be in [1e-20, 1000]"},
      {{"solver.baumgarte_alpha=1e308"}, "solver.baumgarte_alpha: must be in [0, 1e+06] 1/s"},
      {{"robot.platform_mass=1e308"}, "robot.platform_mass: must be in [0.0001, 10000] kg"},
      {{"robot.payload_mass=1e308"}, "robot.payload_mass: must be in [0, 10000] kg"},
      {{"robot.links.upper_arm_mass=1e308"}, "robot.links.upper_arm_mass: must be in [0.0001, 10000] kg"},
      {{"robot.links.forearm_mass=1e-300"}, "robot.links.forearm_mass: must be in [0.0001, 10000] kg"},
      {{"robot.links.upper_arm_inertia=1e308"}, "robot.links.upper_arm_inertia: must be in [1e-10, 100000] kg m^2"},
      {{"robot.upper_arm_length=1e308"}, "robot.upper_arm_length: must be in [0.001, 10] m"},
      {{"robot.forearm_length=1e308"}, "robot.forearm_length: must be in [0.001, 10] m"},
      {{"robot.base_radius=1e-300"}, "robot.base_radius: must be in [0.001, 10] m"},
      {{"robot.platform_radius=1e308"}, "robot.platform_radius: must be in [0, 10] m"},
      {{"robot.external_force=[0, 0, -1e308]"}, "robot.external_force: must be in [-1e+06, 1e+06] N"},
      {{"initial.phi_rate=[1e308, 0, 0]"}, "initial.phi_rate: must be in [-10000, 10000] rad/s"},
      {{"drive.mode=\"position\"", "drive.motor.resistance=1e308"},
       "drive.motor.resistance: must be in [0.0001, 1000] ohm"},
      {{"drive.mode=\"position\"", "drive.motor.inductance=1e-300"}, "drive.motor.inductance: must be in [1e-07, 1] H"},
      {{"drive.mode=\"position\"", "drive.motor.rotor_inertia=1e308"},
       "drive.motor.rotor_inertia: must be in [0, 1] kg m^2"},
      {{"drive.mode=\"position\"", "drive.gearbox.ratio=1e308"}, "drive.gearbox.ratio: must be in [0.01, 10000], got"},
      {{"drive.mode=\"position\"", "drive.gearbox.coulomb=1e308"}, "drive.gearbox.coulomb: must be in [0, 10000] N m"},
      {{"drive.mode=\"position\"", "drive.current_loop.voltage_limit=1e308"},
       "drive.current_loop.voltage_limit: must be in [0.01, 10000] V"},
      {{"drive.mode=\"position\"", "drive.position_loop.kp=1e308"},
       "drive.position_loop.kp: must be in [0, 1e+07] N m/rad"},
      {{"drive.mode=\"voltage\"", "drive.command.value=1e308"},
       "drive.command.value: must be in [-10000, 10000] (V or A)"},
  };
  for (const auto& [overrides, expected] : cases) {
    const std::string e = error_of(kMinimal, overrides);
    EXPECT_NE(e.find("--set " + overrides.back() + ": " + expected), std::string::npos) << e;
  }
  // In a case file the message names the file, line and key.
  const std::string e = error_of(kMinimal + "[robot]\nplatform_mass = 0.5\ngravity = 1e308\n");
  EXPECT_NE(e.find("case.toml:9: robot.gravity: must be in [0, 100] m/s^2, got 1e+308"), std::string::npos) << e;
}

TEST(CaseRanges, TheEdgesOfTheRangesAreAccepted) {
  // Any value inside is fine (the check is not off by one scale); the pose still has to assemble.
  for (const char* edge :
       {"robot.gravity=100", "robot.gravity=0", "solver.rtol=1e-14", "solver.rtol=0.1", "solver.max_step=1e-9",
        "solver.max_step=0", "robot.payload_mass=10000", "robot.links.forearm_mass=1e-4", "input.torque=-1e6"})
    EXPECT_EQ(
        error_of(kMinimal, {edge, std::string(edge).starts_with("input") ? "input.kind=\"constant\"" : "name=\"t\""}),
        "")
        << edge;
}

TEST(CaseRanges, MassesFromTheSectionAreInTheMassRange) {
  const std::string text =
      "[robot.links]\nwidth = 1\nthickness = 1\ndensity = 100000\n[initial]\nphi = [0.5, 0.5, 0.5]\n";
  const std::string e = error_of(text);
  EXPECT_NE(e.find("case.toml:4: robot.links.density: gives a link mass of 50000 kg"), std::string::npos) << e;
}

TEST(CaseRanges, ATinyRtolIsReportedAtRtolNotAtADerivedTolerance) {
  // 0.1 rtol underflowed to 0 and was reported at solver.atol_multiplier, a key nobody set.
  for (const char* rtol : {"5e-324", "1e-320"}) {
    const std::string e = error_of(kMinimal, {std::string("solver.rtol=") + rtol});
    EXPECT_NE(e.find(std::string("--set solver.rtol=") + rtol + ": solver.rtol: must be in [1e-14, 0.1]"),
              std::string::npos)
        << e;
    EXPECT_EQ(e.find("atol"), std::string::npos) << e;
  }
  // The derived tolerances still follow rtol, and a given one still wins.
  const CaseConfig c = parse_case(kMinimal, "case.toml", {"solver.rtol=1e-6", "solver.atol_position=1e-9"});
  EXPECT_EQ(c.solver.multiplier_atol(), 0.1 * 1e-6);
  EXPECT_EQ(c.solver.index2_multiplier_atol(), 1e4 * 1e-6);
  EXPECT_EQ(c.solver.projection_limit(), 10 * 1e-6);
  EXPECT_EQ(c.solver.position_atol(), 1e-9);
  EXPECT_EQ(c.solver.angle_atol(), 1e-6);
}

TEST(CaseInitial, AStartAboveTheBasePlaneIsRejected) {
  // The robot hangs below its base (z = 0): the bundled cases start at z = -0.75 m.
  const std::string text =
      "[robot.links]\nupper_arm_mass = 0.103\nforearm_mass = 0.124\n[initial]\nposition = [0, 0, %]\n";
  for (const std::string z : {"0.5", "0.0"}) {
    std::string t = text;
    t.replace(t.find('%'), 1, z);
    const std::string e = error_of(t);
    EXPECT_NE(e.find("case.toml:5: initial.position: z = " + (z == "0.5" ? z : std::string("0")) +
                     " m: the platform must be below the base plane (z < 0)"),
              std::string::npos)
        << e;
  }
  std::string t = text;
  t.replace(t.find('%'), 1, "-0.75");
  EXPECT_EQ(error_of(t), "");
  EXPECT_NE(error_of(kMinimal, {"initial.phi=[0, 0, 0]", "initial.position=[0, 0, 0.5]"}).find("not both"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(t), {"initial.position=[0, 0, 0.5]"})
                .find("--set initial.position=[0, 0, 0.5]: initial.position: z = 0.5 m"),
            std::string::npos);
}

TEST(CaseFile, EditDistance) {
  EXPECT_EQ(edit_distance("rtol", "rtoll"), 1u);
  EXPECT_EQ(edit_distance("varient", "variant"), 1u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
}

}  // namespace
}  // namespace deltasim
