// Andrews' squeezer through the CLI: `run` writes the run file's layout and ends exactly at the
// duration, `drift` tables the formulations, `compare` judges two runs, and the case's errors
// name the file, line and key (a misspelt system, a Delta key, a formulation it cannot take).
#include <gtest/gtest.h>

#include <hdf5.h>

#include <string>

#include "command_support.hpp"
#include "deltasim/compare/run_data.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/config/system_case.hpp"
#include "deltasim/output/study_table.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

using test::run_deltasim;

std::string andrews() { return test::source_path("cases/andrews.toml"); }

TEST(SystemCli, RunWritesTheRunLayoutAndEndsAtTheDuration) {
  const std::string out = testing::TempDir() + "/andrews-run.h5";
  const auto r = run_deltasim("run " + andrews() + " -o " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("andrews: complete at t = 0.03 s (andrews index1)"), std::string::npos) << r.output;
  const RunData run = read_run(out);
  EXPECT_EQ(run.status, "complete");
  EXPECT_EQ(run.time.back(), 0.03);
  EXPECT_EQ(run.time.size(), 301u);
  ASSERT_TRUE(run.series.count("state/q"));
  EXPECT_EQ(run.series.at("state/q").columns,
            (std::vector<std::string>{"beta", "Theta", "gamma", "Phi", "delta", "Omega", "epsilon"}));
  EXPECT_EQ(run.series.at("state/q").units.front(), "rad");
  ASSERT_TRUE(run.series.count("state/lambda"));
  EXPECT_EQ(run.series.at("state/lambda").cols, 6);
  for (const char* path :
       {"state/v", "state/a", "diagnostics/constraint", "diagnostics/constraint_velocity", "diagnostics/energy"})
    EXPECT_TRUE(run.series.count(path)) << path;
  const hid_t f = H5Fopen(out.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(test::string_attribute(f, "system"), "andrews");
  H5Fclose(f);
}

TEST(SystemCli, DriftTablesEveryFormulationItTakes) {
  const std::string out = testing::TempDir() + "/andrews-drift.h5";
  const auto r = run_deltasim("drift " + andrews() + " -o " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f : {"index1 ", "baumgarte ", "projection ", "ggl "})
    EXPECT_NE(r.output.find(f), std::string::npos) << f;
  EXPECT_EQ(r.output.find("minimal"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("[m/s]"), std::string::npos) << r.output;  // the loops' units, not the Delta's m^2
  const auto bad = run_deltasim("drift " + andrews() + " --formulations index1,minimal -o " + out);
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("minimal is the Delta's task-space ODE"), std::string::npos) << bad.output;
}

TEST(SystemCli, CompareJudgesTwoRunsOfTheSystem) {
  const std::string a = testing::TempDir() + "/andrews-a.h5", b = testing::TempDir() + "/andrews-b.h5";
  ASSERT_EQ(run_deltasim("run " + andrews() + " -o " + a).code, 0);
  ASSERT_EQ(run_deltasim("run " + andrews() + " --set solver.rtol=1e-9 -o " + b).code, 0);
  const auto same = run_deltasim("compare " + a + " " + a);
  EXPECT_EQ(same.code, 0) << same.output;
  const auto tight = run_deltasim("compare " + a + " " + b + " --relative 1e-3 --signals state/q");
  EXPECT_EQ(tight.code, 0) << tight.output;
}

TEST(SystemCli, SweepTablesTheSystemsOwnFigures) {
  const std::string out = testing::TempDir() + "/andrews-sweep.h5";
  const auto r = run_deltasim("sweep --case " + andrews() +
                              " --vary solver.formulation=index1,ggl --vary solver.rtol=1e-6,1e-8 -q -o " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  std::string text;
  bool steps = false, constraint = false;
  for (const StudyColumn& c : read_study_columns(out, text)) {
    EXPECT_NE(c.path, "runs/max_abs_tau");  // the Delta's arm torques: this system has none
    if (c.path == "runs/steps") {
      steps = true;
      ASSERT_EQ(c.values.size(), 4u);
      EXPECT_LT(c.values[0], c.values[1]);  // index1 at 1e-6 takes fewer steps than at 1e-8
    }
    if (c.path == "runs/max_constraint") {
      constraint = true;
      ASSERT_FALSE(c.units.empty());
      EXPECT_EQ(c.units.front(), "m");  // the loops' unit, not the Delta's m^2
    }
  }
  EXPECT_TRUE(steps);
  EXPECT_TRUE(constraint);
  const auto bad = run_deltasim("sweep --case " + andrews() + " --vary robot.forearm_length=0.5,0.6 -q -o " + out);
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("is a Delta robot key, not one of system andrews"), std::string::npos) << bad.output;
}

TEST(SystemCli, CaseErrorsNameTheFileLineAndKey) {
  auto error_of = [](const std::string& text, const std::vector<std::string>& overrides = {}) {
    try {
      parse_system_case(text, "sys.toml", overrides);
    } catch (const CaseError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string base = "system = \"andrews\"\n[simulation]\nduration = 0.03\n[output]\ninterval = 1e-3\n";
  EXPECT_NE(error_of(base + "[robot]\nforearm_length = 0.6\n")
                .find("sys.toml:6: robot: is a Delta robot key, not one of system andrews"),
            std::string::npos)
      << error_of(base + "[robot]\nforearm_length = 0.6\n");
  EXPECT_NE(error_of(base, {"solver.formulation=minimal"})
                .find("--set solver.formulation=minimal: solver.formulation: minimal is the Delta's task-space ODE"),
            std::string::npos)
      << error_of(base, {"solver.formulation=minimal"});
  EXPECT_NE(error_of(base + "[solver]\nrtoll = 1e-6\n").find("solver.rtoll: unknown key; did you mean 'solver.rtol'?"),
            std::string::npos);
  EXPECT_NE(error_of(base, {"solver.integrator=arkode"})
                .find("solver.integrator: arkode integrates the Delta's task-space ODE only"),
            std::string::npos)
      << error_of(base, {"solver.integrator=arkode"});
  // A drift study whose reference cannot finish says so (it would compare the runs over part of the interval).
  const auto drift = run_deltasim("drift " + andrews() + " --formulations index1 --set solver.max_steps=2300 -o " +
                                  testing::TempDir() + "/andrews-short.h5");
  EXPECT_EQ(drift.code, 1) << drift.output;
  EXPECT_NE(drift.output.find("the index1 reference run"), std::string::npos) << drift.output;
  // A misspelt system, from the CLI: the nearest suggested.
  const std::string misspelt = test::temp_file("misspelt-system.toml", "system = \"andrew\"\n");
  const auto r = run_deltasim("run " + misspelt + " -o " + testing::TempDir() + "/never.h5");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(
      r.output.find("misspelt-system.toml:1: system: unknown value \"andrew\" (valid: delta, andrews); did you mean "
                    "\"andrews\"?"),
      std::string::npos)
      << r.output;
  // A Delta-only command on the system's case says so.
  const auto info = run_deltasim("info " + andrews());
  EXPECT_EQ(info.code, 2) << info.output;
  EXPECT_NE(info.output.find("system: \"andrews\" is not the Delta robot"), std::string::npos) << info.output;
}

}  // namespace
}  // namespace deltasim
