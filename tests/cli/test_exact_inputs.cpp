// Issue #22's "exact inputs" and "outputs that destroy inputs" found here: an integer no double
// holds exactly reaches a key's range check instead of garbage, a grid axis ends exactly on its
// stop, a study key is a key (no text that sets another value), a formulation listed twice is
// refused by name, and --summary-json never lands on the command's case, table or output.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "command_support.hpp"
#include "deltasim/analysis/drift_study.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/error.hpp"
#include "deltasim/output/recover.hpp"
#include "deltasim/study/study_file.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

namespace fs = std::filesystem;
using test::source_path;

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string case_error(const std::vector<std::string>& overrides) {
  try {
    load_case(source_path("cases/pick-and-place.toml"), overrides);
  } catch (const CaseError& e) {
    return e.what();
  }
  return "";
}

TEST(ExactInputs, AnIntegerNoDoubleHoldsIsJudgedByTheKeysRangeNotReadAsGarbage) {
  // 2^53 + 1 and INT64_MAX: toml++ gives no double for them; today's reader took that for 0 or 1e-310.
  const std::string alpha = case_error({"model.alpha=9007199254740993"});
  EXPECT_NE(alpha.find("model.alpha"), std::string::npos) << alpha;
  EXPECT_NE(alpha.find("must be in [0, 1], got 9007199254740992"), std::string::npos) << alpha;
  const std::string gain = case_error({"drive.position_loop.kp=9223372036854775807"});
  EXPECT_NE(gain.find("drive.position_loop.kp"), std::string::npos) << gain;
  EXPECT_NE(gain.find("got 9.223372036854776e+18"), std::string::npos) << gain;
  // An angle in degrees: out of a half turn, with the hint.
  const std::string degrees = case_error({"initial.phi=[30, 30, 30]"});
  EXPECT_NE(degrees.find("initial.phi: must be in"), std::string::npos) << degrees;
  EXPECT_NE(degrees.find("an angle in degrees?"), std::string::npos) << degrees;
  // An exactly representable integer is read as its value.
  EXPECT_EQ(load_case(source_path("cases/pick-and-place.toml"), {"drive.position_loop.kp=900"}).drive.position_loop.kp,
            900.0);
}

std::string study_text(const std::string& body) {
  return "case = \"" + source_path("cases/report-pd.toml") + "\"\n" + body;
}

TEST(ExactInputs, AGridAxisEndsExactlyOnItsStop) {
  const StudyDefinition s =
      parse_study(study_text("[[grid]]\nkey = \"model.alpha\"\nstart = 0.2\nstop = 1.0\nnum = 4\n"),
                  source_path("cases/studies/x.toml"));
  ASSERT_EQ(s.grid.size(), 1u);
  ASSERT_EQ(s.grid[0].values.size(), 4u);
  EXPECT_EQ(s.grid[0].values.front(), "0.2");
  EXPECT_EQ(s.grid[0].values.back(), "1");  // was 1.0000000000000002, then out of alpha's range
  // Over the whole double range the points are finite (stop - start overflowed to NaN points).
  const StudyDefinition wide =
      parse_study(study_text("[[grid]]\nkey = \"robot.gravity\"\nstart = -1.7e308\nstop = 1.7e308\nnum = 3\n"),
                  source_path("cases/x.toml"));
  EXPECT_EQ(wide.grid[0].values[1], "0");
  EXPECT_EQ(wide.grid[0].values[2], "1.7e+308");
}

TEST(ExactInputs, AStudyKeyIsAKey) {
  for (const std::string key : {"model.alpha=0.9 #", "", "model..alpha", "model.alpha ", "model.alpha\n"}) {
    std::ostringstream body;
    body << "[[grid]]\nkey = \"" << (key == "model.alpha\n" ? std::string("model.alpha\\n") : key)
         << "\"\nvalues = [0.5]\n";
    try {
      parse_study(study_text(body.str()), source_path("cases/x.toml"));
      ADD_FAILURE() << "accepted the key '" << key << "'";
    } catch (const StudyError& e) {
      EXPECT_NE(std::string(e.what()).find("is not a case key"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(study_from_arguments(source_path("cases/report-pd.toml"), {"model.alpha=0.9 #=0.5"}), StudyError);
  EXPECT_NO_THROW(study_from_arguments(source_path("cases/report-pd.toml"), {"model.alpha=0.3,0.5"}));
}

TEST(ExactInputs, AFormulationListedTwiceIsRefusedByName) {
  try {
    parse_formulation_list("index1,ggl,index1");
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("formulation 'index1' is listed twice"), std::string::npos) << e.what();
  }
  const test::CommandResult r =
      test::run_deltasim("drift " + source_path("cases/report-pd.toml") +
                         " --duration 0.01 --formulations index1,index1 -o " + testing::TempDir() + "/twice.h5");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("listed twice"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("HDF5"), std::string::npos) << r.output;
}

TEST(ExactInputs, TheSummaryJsonNeverLandsOnTheCommandsCaseOrOutput) {
  const std::string dir = testing::TempDir() + "/summary-guard";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string case_copy = dir + "/case.toml";
  fs::copy_file(source_path("cases/report-pd.toml"), case_copy, fs::copy_options::overwrite_existing);
  const std::string before = file_bytes(case_copy);
  const std::string out = dir + "/out.h5";
  // Onto the HDF5 output (which does not exist yet): refused before the run, nothing written.
  test::CommandResult r = test::run_deltasim("run " + case_copy + " -q --set simulation.duration=0.01 -o " + out +
                                             " --summary-json " + out);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("output file"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  // Onto the case file (by another spelling of its path): refused, the case intact.
  r = test::run_deltasim("run " + case_copy + " -q --set simulation.duration=0.01 -o " + out + " --summary-json " +
                         dir + "/./case.toml");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("case file"), std::string::npos) << r.output;
  EXPECT_EQ(file_bytes(case_copy), before);
  // Elsewhere: written.
  r = test::run_deltasim("run " + case_copy + " -q --set simulation.duration=0.01 -o " + out + " --summary-json " +
                         dir + "/s.json");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir + "/s.json"));
}

TEST(ExactInputs, AStudysCsvAndOutputNeverLandOnItsInputsOrEachOther) {
  const std::string dir = testing::TempDir() + "/sweep-guard";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // A base case that reads a torque table.
  {
    std::ofstream c(dir + "/case.toml");
    c << "name = \"table\"\n[robot.links]\nupper_arm_mass = 0.103\nforearm_mass = 0.124\n[initial]\n"
         "phi = [0.5, 0.5, 0.5]\n[input]\nkind = \"table\"\nfile = \"tau.csv\"\n";
    std::ofstream t(dir + "/tau.csv");
    t << "time,tau1,tau2,tau3\n0,1,1,1\n1,1,1,1\n";
  }
  const std::string table_copy = dir + "/tau.csv", before = file_bytes(table_copy);
  const std::string sweep = "sweep --case " + dir + "/case.toml --vary simulation.duration=0.01,0.02 -q ";
  // -o onto the torque table, --csv onto the case, --csv onto the output: refused, nothing touched.
  for (const std::string& args : {sweep + "-o " + table_copy, sweep + "-o " + dir + "/s.h5 --csv " + dir + "/case.toml",
                                  sweep + "-o " + dir + "/s.h5 --csv " + dir + "/./s.h5"}) {
    const test::CommandResult r = test::run_deltasim(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("is the input"), std::string::npos) << r.output;
  }
  EXPECT_EQ(file_bytes(table_copy), before);
  EXPECT_FALSE(fs::exists(dir + "/s.h5"));
  const test::CommandResult ok = test::run_deltasim(sweep + "-o " + dir + "/s.h5 --csv " + dir + "/s.csv");
  EXPECT_EQ(ok.code, 0) << ok.output;
  EXPECT_TRUE(fs::exists(dir + "/s.csv"));
  // --resume on the same inputs takes the finished runs; after the torque table changed it refuses.
  const test::CommandResult same = test::run_deltasim(sweep + "-o " + dir + "/s.h5 --resume");
  EXPECT_EQ(same.code, 0) << same.output;
  EXPECT_NE(same.output.find("(2 resumed)"), std::string::npos) << same.output;
  std::ofstream(table_copy) << "time,tau1,tau2,tau3\n0,2,2,2\n1,2,2,2\n";
  const test::CommandResult changed = test::run_deltasim(sweep + "-o " + dir + "/s.h5 --resume");
  EXPECT_EQ(changed.code, 2) << changed.output;
  EXPECT_NE(changed.output.find("a file the base case reads has changed since"), std::string::npos) << changed.output;
  EXPECT_NE(changed.output.find("tau.csv"), std::string::npos) << changed.output;
}

TEST(ExactInputs, MessagesNameTheCause) {
  const std::string dir = testing::TempDir() + "/causes";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string run = dir + "/run.h5";
  ASSERT_EQ(
      test::run_deltasim("run " + source_path("cases/report-pd.toml") + " -q --set simulation.duration=0.01 -o " + run)
          .code,
      0);
  // `sweep merge` given a run file: not "case: missing required key".
  test::CommandResult r = test::run_deltasim("sweep merge " + run + " -o " + dir + "/m.h5");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("is not a study file"), std::string::npos) << r.output;
  // `compare` on a partial file whose journal says a checkpoint was cut: recover it first.
  fs::copy_file(run, dir + "/x.h5.partial");
  std::ofstream(journal_file(dir + "/x.h5.partial")) << "j";
  r = test::run_deltasim("compare " + dir + "/x.h5.partial " + run);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("deltasim recover"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace deltasim
