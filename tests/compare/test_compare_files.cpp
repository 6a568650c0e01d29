// `deltasim compare` on damaged files (issue 10: compare must not pass by accident): a short run
// of a bundled case, copied and edited through the HDF5 API (fuzz/run_file_edits.hpp), must give
// exit 2 for a file that is not a well-formed run and exit 1 for a signal that cannot be
// compared, each with a message that says where; never a pass, never a crash.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "command_support.hpp"
#include "run_file_edits.hpp"
#include "test_support.hpp"

namespace {

using deltasim::fuzz::RunFileEditor;

using Result = deltasim::test::CommandResult;
Result compare(const std::string& args) { return deltasim::test::run_deltasim(args); }

/// Per test: CTest runs the tests in parallel processes.
std::string temp(const std::string& name) {
  return testing::TempDir() + "/compare-files-" + testing::UnitTest::GetInstance()->current_test_info()->name() + "-" +
         name;
}

/// report-pd over 0.1 s at 10 ms (11 samples), with `set` overrides, run once per name.
std::string short_run(const std::string& name, const std::string& set = "") {
  const std::string out = temp(name + ".h5");
  const Result r = compare("run " + deltasim::test::source_path("cases/report-pd.toml") + " -q -o " + out +
                           " --set simulation.duration=0.1 --set output.interval=0.01" + set);
  EXPECT_EQ(r.code, 0) << r.output;
  return out;
}

/// A copy of `from` to edit.
std::string copy(const std::string& from, const std::string& name) {
  const std::string to = temp(name + ".h5");
  std::filesystem::copy_file(from, to, std::filesystem::copy_options::overwrite_existing);
  return to;
}

bool has(const Result& r, const std::string& text) { return r.output.find(text) != std::string::npos; }

TEST(CompareFiles, BadTimeStampsAreAnErrorNamingTheFileAndTheSample) {
  const std::string base = short_run("base");
  const std::string nan_time = copy(base, "nan-time");
  RunFileEditor(nan_time).set_value("time", 3, NAN);
  Result r = compare("compare " + base + " " + nan_time);  // crashed: a NaN passed the ascending check
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r, nan_time + ": /time[3] = nan: time stamps must be finite")) << r.output;

  const std::string backwards = copy(base, "backwards");
  RunFileEditor(backwards).set_value("time", 5, 0.01);
  r = compare("compare " + backwards + " " + base);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r, backwards + ": /time[5] = 0.01 s is before /time[4] = 0.04 s")) << r.output;

  const std::string one = copy(base, "one-sample");
  RunFileEditor(one).resize("time", 1);
  r = compare("compare " + base + " " + one);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r, one + ": /time has 1 sample; a run needs at least 2")) << r.output;

  // Repeated stamps mark events: allowed.
  const std::string repeated = copy(base, "repeated");
  RunFileEditor(repeated).set_value("time", 5, 0.04);
  r = compare("compare " + repeated + " " + repeated);
  EXPECT_EQ(r.code, 0) << r.output;
}

TEST(CompareFiles, NonFiniteValuesFailAndSayWhere) {
  // A reference whose float data are all NaN passed any run (every band comparison is false).
  const std::string changed = short_run("alpha", " --set model.alpha=0.3");
  const std::string nan_ref = copy(short_run("base"), "all-nan");
  {
    RunFileEditor editor(nan_ref);
    for (const std::string& name : editor.datasets())
      if (name != "time") editor.fill(name, NAN);
  }
  Result r = compare("compare " + changed + " " + nan_ref);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_FALSE(has(r, "PASS")) << r.output;
  EXPECT_TRUE(has(r, "reference " + nan_ref + ": state/q:phi1 is nan at t = 0 s (sample 0)")) << r.output;

  // An infinity in the run is reported as such, not as a coverage gap.
  const std::string inf_run = copy(temp("base.h5"), "inf-run");
  RunFileEditor(inf_run).set_value("state/q", 5 * 6 + 4, INFINITY);  // sample 5, phi2
  r = compare("compare " + inf_run + " " + temp("base.h5"));
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(has(r, "run " + inf_run + ": state/q:phi2 is inf at t = 0.05 s (sample 5)")) << r.output;
  EXPECT_FALSE(has(r, "does not cover")) << r.output;
  EXPECT_TRUE(has(r, "FAIL: 31 signals, 1 failed")) << r.output;
}

TEST(CompareFiles, ASignalMissingFromEitherFileFails) {
  const std::string base = short_run("base");
  const std::string no_q = copy(base, "no-q");
  RunFileEditor(no_q).remove("state/q");
  Result r = compare("compare " + base + " " + no_q);  // passed: only the reference's datasets were compared
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(has(r, "FAIL  state/q:phi1")) << r.output;
  EXPECT_TRUE(has(r, "missing in the reference")) << r.output;
  EXPECT_TRUE(has(r, "FAIL: 31 signals, 6 failed")) << r.output;

  r = compare("compare " + no_q + " " + base + " --signals state/q:phi1");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(has(r, "missing in the run")) << r.output;

  r = compare("compare " + base + " " + base + " --signals state/q:phi1,state/nothing,state/q:phi9");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(has(r, "FAIL  state/nothing")) << r.output;
  EXPECT_TRUE(has(r, "FAIL  state/q:phi9")) << r.output;
  EXPECT_TRUE(has(r, "in neither the run nor the reference")) << r.output;
  EXPECT_TRUE(has(r, "FAIL: 3 signals, 2 failed")) << r.output;
}

TEST(CompareFiles, CommandLineTolerancesAreValidatedLikeTheToleranceFile) {
  const std::string base = short_run("base");
  const std::string changed = short_run("alpha", " --set model.alpha=0.3");
  for (const char* bad : {"--time inf", "--relative -1", "--relative nan", "--range -inf", "--absolute nan"}) {
    const Result r = compare("compare " + changed + " " + base + " " + bad);
    const std::string option = std::string(bad).substr(0, std::string(bad).find(' '));
    EXPECT_EQ(r.code, 2) << bad << "\n" << r.output;  // exit 0 before: anything passed
    EXPECT_TRUE(has(r, option + ": expected a non-negative finite number, got ")) << bad << "\n" << r.output;
  }
  EXPECT_EQ(compare("compare " + base + " " + base + " --relative 0 --time 1e-3").code, 0);
}

TEST(CompareFiles, DatasetsOfTheWrongTypeAreAnErrorThatSaysWhatIsWrong) {
  const std::string base = short_run("base");
  const std::string string_time = copy(base, "string-time");
  RunFileEditor(string_time).make_strings("time");
  Result r = compare("compare " + base + " " + string_time);  // exit 1 "missing" before
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r, string_time + ": /time: expected float64 N, got string 11")) << r.output;

  const std::string string_q = copy(base, "string-q");
  RunFileEditor(string_q).make_strings("state/q");
  r = compare("compare " + string_q + " " + base);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(
      has(r, string_q + ": /state/q: expected float64 11 or 11 x columns (it has /time's length), got string 11 x 6"))
      << r.output;
}

}  // namespace
