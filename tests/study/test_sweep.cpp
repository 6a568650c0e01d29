// Design studies: the study file's errors name file, line and key; points come in a fixed,
// documented order (grid, zip, seeded random and Latin-hypercube samples); a study's table does
// not depend on the number of threads; its figures are the runs' own; failing points are recorded
// and the study goes on; an interrupted study resumes without redoing finished runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include <sys/wait.h>
#include <unistd.h>
#include <csignal>

#include <fmt/format.h>

#include "command_support.hpp"
#include "deltasim/analysis/robot_report.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/output/study_table.hpp"
#include "deltasim/simulation/run_result.hpp"
#include "deltasim/study/design.hpp"
#include "deltasim/study/study_file.hpp"
#include "deltasim/study/sweep.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

namespace fs = std::filesystem;

std::string write_study(const std::string& name, const std::string& text) { return test::temp_file(name, text); }

std::string bytes_of(const std::string& path) { return test::file_bytes(path); }

std::string base_case() { return test::source_path("cases/report-pd.toml"); }

std::string study_header(double duration = 0.2) {
  return "case = \"" + base_case() + "\"\n[set]\nsimulation.duration = " + std::to_string(duration) + "\n";
}

const StudyColumn& column(const std::vector<StudyColumn>& t, const std::string& name) {
  for (const StudyColumn& c : t)
    if (c.path == "runs/" + name) return c;
  throw std::out_of_range(name);
}

TEST(StudyFile, ErrorsNameTheFileLineAndKey) {
  const std::string unknown =
      write_study("bad1.toml", study_header() + "[[grid]]\nkey = \"model.alpha\"\nvaluez = [0.3]\n");
  try {
    load_study(unknown);
    FAIL();
  } catch (const StudyError& e) {
    EXPECT_NE(std::string(e.what()).find("bad1.toml:6: grid.valuez: unknown key"), std::string::npos) << e.what();
  }
  const std::string dist =
      write_study("bad2.toml",
                  study_header() +
                      "[random]\nsamples = 3\n[[random.parameter]]\nkey = \"model.alpha\"\ndistribution = \"gauss\"\n");
  EXPECT_THROW(load_study(dist), StudyError);
  const std::string nothing = write_study("bad3.toml", study_header());
  EXPECT_THROW(load_study(nothing), StudyError);
  const std::string twice = write_study(
      "bad4.toml",
      study_header() +
          "[[grid]]\nkey = \"model.alpha\"\nvalues = [0.3]\n[[grid]]\nkey = \"model.alpha\"\nvalues = [0.4]\n");
  EXPECT_THROW(load_study(twice), StudyError);
  // An axis that takes the grid over the limit is refused before its values are made.
  const std::string huge =
      write_study("bad5.toml", study_header() +
                                   "[[grid]]\nkey = \"model.alpha\"\nstart = 0.1\nstop = 0.9\nnum = 10000\n"
                                   "[[grid]]\nkey = \"robot.platform_mass\"\nstart = 0.4\nstop = 0.6\nnum = 10000\n");
  try {
    load_study(huge);
    ADD_FAILURE();
  } catch (const StudyError& e) {
    EXPECT_NE(std::string(e.what()).find("bad5.toml:13: grid.num: the grid would have 1e+08 points"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(study_from_arguments(base_case(), {"model.alpha"}), StudyError);
  EXPECT_THROW(study_from_arguments(base_case(), {"model.alpha=0.3,,0.4"}), StudyError);
}

TEST(StudyFile, PointsComeGridFirstAxisSlowestThenZipThenSamples) {
  const std::string path =
      write_study("order.toml", study_header() +
                                    "[[grid]]\nkey = \"a\"\nstart = 0.0\nstop = 1.0\nnum = 3\n"
                                    "[[grid]]\nkey = \"b\"\nvalues = [\"x\", \"y\"]\n"
                                    "[[zip]]\nkeys = [\"c\", \"d\"]\nvalues = [[1, 10], [2, 20]]\n");
  const StudyDefinition s = load_study(path);
  const auto points = expand_study(s);
  ASSERT_EQ(points.size(), 3u * 2u * 2u);
  EXPECT_EQ(points[0].values[0].second, "0");
  EXPECT_EQ(points[0].values[1].second, "'x'");  // a TOML literal string
  EXPECT_EQ(points[1].values[2].second, "2");    // the zip group varies fastest
  EXPECT_EQ(points[1].values[3].second, "20");
  EXPECT_EQ(points[2].values[1].second, "'y'");
  EXPECT_EQ(points[4].values[0].second, "0.5");
  EXPECT_EQ(points[11].values[0].second, "1");
  EXPECT_EQ(points[0].overrides.front(), "simulation.duration=0.2");
  EXPECT_EQ(points[0].overrides.back(), "d=10");
}

TEST(StudyFile, ANamedZipGroupLabelsEachRowAndRefusesLabelsThatDoNotFit) {
  const std::string zip =
      "[[zip]]\nname = \"motor\"\nlabels = [\"small\", \"400\"]\nkeys = [\"c\", \"d\"]\n"
      "values = [[1, 10], [2, 20]]\n";
  const auto points = expand_study(load_study(write_study("named.toml", study_header() + zip)));
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].labels, (std::vector<std::pair<std::string, std::string>>{{"motor", "small"}}));
  EXPECT_EQ(points[1].labels.front().second, "400");
  EXPECT_EQ(points[1].overrides.back(), "d=20");  // a label sets nothing
  auto error_of = [](const std::string& name, const std::string& text) {
    try {
      load_study(write_study(name, study_header() + text));
    } catch (const StudyError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string rows = "keys = [\"c\"]\nvalues = [[1], [2]]\n";
  EXPECT_NE(error_of("z1.toml", "[[zip]]\nname = \"m\"\nlabels = [\"a\"]\n" + rows)
                .find("zip.labels: needs one label per row (2), got 1"),
            std::string::npos);
  EXPECT_NE(error_of("z2.toml", "[[zip]]\nlabels = [\"a\", \"b\"]\n" + rows).find("zip.labels: labels need a name"),
            std::string::npos);
  EXPECT_NE(error_of("z3.toml", "[[zip]]\nname = \"m\"\n" + rows).find("zip.name: a named group needs labels"),
            std::string::npos);
  EXPECT_NE(error_of("z4.toml", "[[zip]]\nname = [\"m\", \"n\"]\nlabels = [\"a\", \"b\"]\n" + rows)
                .find("each row's label is an array of 2 strings"),
            std::string::npos);
  // Several names: a label of each per row.
  const auto two = expand_study(load_study(write_study(
      "named2.toml",
      study_header() + "[[zip]]\nname = [\"m\", \"n\"]\nlabels = [[\"a\", \"x\"], [\"a\", \"y\"]]\n" + rows)));
  EXPECT_EQ(two[1].labels, (std::vector<std::pair<std::string, std::string>>{{"m", "a"}, {"n", "y"}}));
  EXPECT_NE(error_of("z5.toml", "[[zip]]\nname = \"a/b\"\nlabels = [\"a\", \"b\"]\n" + rows).find("zip.name"),
            std::string::npos);
  EXPECT_NE(error_of("z6.toml", "[[zip]]\nname = \"c\"\nlabels = [\"a\", \"b\"]\n" + rows).find("c names two columns"),
            std::string::npos);
}

TEST(Sweep, ANamedZipGroupsLabelsAreATextColumnOfTheTable) {
  const std::string path = write_study("labelled.toml", study_header() +
                                                            "[[zip]]\nname = \"gain\"\nlabels = [\"soft\", \"7\"]\n"
                                                            "keys = [\"input.kp\"]\nvalues = [[20.0], [40.0]]\n");
  const std::string out = testing::TempDir() + "/labelled.h5";
  const SweepSummary r = sweep_to_file(load_study(path), out);
  EXPECT_EQ(r.failed, 0);
  std::string text;
  const auto t = read_study_columns(out, text);
  const StudyColumn labels = column(t, "parameters/gain");  // (a copy: GCC 14 sees a dangling reference)
  EXPECT_TRUE(labels.text);
  EXPECT_EQ(labels.strings, (std::vector<std::string>{"soft", "7"}));
  EXPECT_EQ(column(t, "parameters/input.kp").values, (std::vector<double>{20.0, 40.0}));
}

TEST(StudyFile, LatinHypercubeSamplesOnePointPerStratumAndSeedsRepeat) {
  const std::string text = study_header() +
                           "[random]\nmethod = \"latin_hypercube\"\nsamples = 50\nseed = 7\n"
                           "[[random.parameter]]\nkey = \"u\"\nlow = 2.0\nhigh = 4.0\n"
                           "[[random.parameter]]\nkey = \"n\"\ndistribution = \"normal\"\nmean = 1.0\nstd = 0.1\n";
  const auto points = expand_study(load_study(write_study("lhs.toml", text)));
  ASSERT_EQ(points.size(), 50u);
  std::set<int> strata;
  double mean = 0;
  for (const StudyPoint& p : points) {
    const double u = std::stod(p.values[0].second);
    strata.insert(static_cast<int>((u - 2.0) / 2.0 * 50));
    mean += std::stod(p.values[1].second) / 50;
  }
  EXPECT_EQ(strata.size(), 50u) << "some stratum of [2, 4] has two samples";
  EXPECT_NEAR(mean, 1.0, 0.01);  // stratified: the mean is close
  const auto again = expand_study(load_study(write_study("lhs2.toml", text)));
  EXPECT_EQ(again[17].overrides, points[17].overrides);
  const auto other_seed = expand_study(
      load_study(write_study("lhs3.toml", std::string(text).replace(text.find("seed = 7"), 8, "seed = 8"))));
  EXPECT_NE(other_seed[17].overrides, points[17].overrides);
}

TEST(Sweep, TheTableDoesNotDependOnThreadsAndHoldsTheRunsOwnFigures) {
  const StudyDefinition s =
      study_from_arguments(base_case(), {"robot.forearm_length=0.55,0.6,0.65", "model.alpha=0.3,0.5"});
  const std::string a = testing::TempDir() + "/sweep-j1.h5", b = testing::TempDir() + "/sweep-j2.h5";
  SweepOptions one, two;
  one.threads = 1;
  two.threads = 2;
  EXPECT_EQ(sweep_to_file(s, a, one).done, 6);
  EXPECT_EQ(sweep_to_file(s, b, two).done, 6);
  std::string text;
  const auto ta = read_study_columns(a, text), tb = read_study_columns(b, text);
  ASSERT_EQ(ta.size(), tb.size());
  for (std::size_t k = 0; k < ta.size(); ++k) {
    if (ta[k].path == "runs/wall_s") continue;  // the machine's time
    EXPECT_EQ(ta[k].values, tb[k].values) << ta[k].path;
    EXPECT_EQ(ta[k].strings, tb[k].strings) << ta[k].path;
  }
  // Run 3 is forearm 0.6 (second value of the slow axis), alpha 0.5.
  const RunResult direct = run_in_memory(load_case(base_case(), {"robot.forearm_length=0.6", "model.alpha=0.5"}));
  const Eigen::MatrixXd tau = direct.dataset("input/tau");
  const StudyColumn peak = column(ta, "max_abs_tau");
  for (int j = 0; j < 3; ++j) EXPECT_EQ(peak.values[3 * 3 + j], tau.col(j).cwiseAbs().maxCoeff());
  EXPECT_EQ(column(ta, "steps").values[3], static_cast<double>(direct.summary.stats.steps));
  EXPECT_EQ(column(ta, "parameters/robot.forearm_length").values[3], 0.6);
}

TEST(Sweep, WithoutWallTimeTheFileIsTheSameToTheByteWhateverThreadsCheckpointsOrShards) {
  const StudyDefinition s =
      study_from_arguments(base_case(), {"model.alpha=0.1,0.2,0.3,0.4,0.5", "solver.max_steps=30,100000"});
  const std::string dir = testing::TempDir();
  SweepOptions one, two;
  one.wall_time = two.wall_time = false;
  one.threads = 1;
  one.checkpoint_interval = 1e9;  // no checkpoint but the first
  two.threads = 2;
  two.checkpoint_interval = 0;  // one after every run
  sweep_to_file(s, dir + "/bytes-j1.h5", one);
  sweep_to_file(s, dir + "/bytes-j2.h5", two);
  const std::string a = bytes_of(dir + "/bytes-j1.h5");
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == bytes_of(dir + "/bytes-j2.h5")) << "threads or checkpoints changed the file";
  std::vector<std::string> shards;
  for (long i = 0; i < 2; ++i) {
    SweepOptions o = two;
    o.shard = parse_shard(fmt::format("{}/2", i));
    shards.push_back(dir + fmt::format("/bytes-shard-{}.h5", i));
    sweep_to_file(s, shards.back(), o);
  }
  merge_study_files(shards, dir + "/bytes-merged.h5");
  EXPECT_TRUE(a == bytes_of(dir + "/bytes-merged.h5")) << "the merged shards differ from the single-process file";
  std::string text;
  for (const StudyColumn& c : read_study_columns(dir + "/bytes-j1.h5", text)) EXPECT_NE(c.path, "runs/wall_s");
}

TEST(Sweep, AMisspeltVariedKeyStopsTheStudyBeforeAnyRun) {
  const StudyDefinition s = study_from_arguments(base_case(), {"model.alpah=0.3,0.5"});
  try {
    sweep_to_file(s, testing::TempDir() + "/misspelt.h5");
    FAIL() << "a study of an unknown key ran";
  } catch (const StudyError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(testing::TempDir() + "/misspelt.h5"));
}

TEST(Sweep, AKilledStudyKeepsItsFinishedRunsAndResumesFromThem) {
  // Ten runs of about 0.3 s each: the study is killed once its file shows a finished run.
  const std::string dir = testing::TempDir() + "/sweep-kill9";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string out = dir + "/study.h5", partial = out + ".partial";
  const std::string coast = test::source_path("cases/report-coast-long.toml");
  const std::string study =
      write_study("kill9.toml", "case = \"" + coast +
                                    "\"\n[set]\nsimulation.duration = 1200.0\n"
                                    "output.interval = 1.0\n[[grid]]\nkey = \"robot.platform_mass\"\n"
                                    "values = [0.5, 0.53, 0.56, 0.59, 0.62, 0.65, 0.68, 0.71, 0.74, 0.77]\n");
  const pid_t pid = fork();
  if (pid == 0) {
    execl(DELTASIM_EXE, DELTASIM_EXE, "sweep", study.c_str(), "-o", out.c_str(), "-j", "1", "--quiet",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  ASSERT_GT(pid, 0);
  std::vector<double> done;
  for (int i = 0; i < 1200; ++i) {  // at most 60 s (a sanitizer build is slow)
    usleep(50000);
    std::string text;
    try {
      if (fs::exists(partial)) done = column(read_study_columns(partial, text), "done").values;
    } catch (const std::exception&) {
      continue;  // caught between two writes of a checkpoint's metadata: read again
    }
    if (std::count(done.begin(), done.end(), 1.0) >= 1) break;
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  const long finished = std::count(done.begin(), done.end(), 1.0);
  ASSERT_GE(finished, 1) << "no checkpoint showed a finished run";
  if (finished == 10) GTEST_SKIP() << "the study finished before the kill";
  std::string text;
  const auto killed = read_study_columns(partial, text);  // what a reader finds after the kill
  const auto& steps = column(killed, "steps").values;
  const auto& wall = column(killed, "wall_s").values;
  for (std::size_t k = 0; k < 10; ++k) {
    if (done[k] != 1) continue;
    EXPECT_GT(steps[k], 0) << "run " << k << " is marked done without its figures";
  }
  SweepOptions again;
  again.resume = true;
  const SweepSummary r = sweep_to_file(load_study(study), out, again);
  EXPECT_TRUE(r.complete);
  EXPECT_GE(r.resumed, finished);
  const auto resumed = read_study_columns(out, text);
  for (std::size_t k = 0; k < 10; ++k) {
    EXPECT_EQ(column(resumed, "status").values[k], 0) << k;
    if (done[k] != 1) continue;
    EXPECT_EQ(column(resumed, "steps").values[k], steps[k]) << k;
    EXPECT_EQ(column(resumed, "wall_s").values[k], wall[k]) << "run " << k << " was run again";
  }
}

TEST(Sweep, FailingPointsAreRecordedAndTheStudyGoesOn) {
  const std::string path =
      write_study("failing.toml", study_header() +
                                      "[[grid]]\nkey = \"solver.max_steps\"\nvalues = [20, 100000]\n"
                                      "[[grid]]\nkey = \"robot.gravity\"\nvalues = [9.81, 1e308]\n");
  const SweepSummary r = sweep_to_file(load_study(path), testing::TempDir() + "/failing.h5");
  EXPECT_TRUE(r.complete);
  EXPECT_EQ(r.failed, 3);
  std::string text;
  const auto t = read_study_columns(testing::TempDir() + "/failing.h5", text);
  EXPECT_EQ(column(t, "status").values, (std::vector<double>{1, 2, 0, 2}));
  EXPECT_NE(column(t, "message").strings[0].find("max_steps"), std::string::npos);
  EXPECT_NE(column(t, "message").strings[1].find("robot.gravity"), std::string::npos);
  EXPECT_EQ(column(t, "message").strings[2], "");
  // A failed point has no figures: NaN, not zeros that read as a design's (integers stay 0).
  const StudyColumn tau = column(t, "rms_tau");
  for (int row : {0, 1, 3}) EXPECT_TRUE(std::isnan(tau.values[3 * row])) << row;
  EXPECT_GT(tau.values[3 * 2], 0);
  // The summary names each failed point with its values and why, in point order.
  ASSERT_EQ(r.failures.size(), 3u);
  EXPECT_EQ(r.failures[0].rfind("run 0 (solver.max_steps=20, robot.gravity=9.81): reached solver.max_steps", 0), 0u)
      << r.failures[0];
  EXPECT_EQ(r.failures[1].rfind("run 1 (", 0), 0u);
  EXPECT_EQ(r.failures[2].rfind("run 3 (", 0), 0u);
}

TEST(Sweep, RunsWithDrivesCarryTheVerdictAndTheSummaryCountsInfeasibleDesigns) {
  const StudyDefinition s =
      study_from_arguments(test::source_path("cases/pick-and-place.toml"), {"trajectory.cycle_time=0.15,0.6"});
  const std::string out = testing::TempDir() + "/verdicts.h5";
  const SweepSummary r = sweep_to_file(s, out);
  EXPECT_EQ(r.failed, 0);
  EXPECT_EQ(r.infeasible, 1);
  std::string text;
  const auto t = read_study_columns(out, text);
  EXPECT_EQ(column(t, "feasible").values, (std::vector<double>{0, 1}));
  const RunResult direct = run_in_memory(load_case(test::source_path("cases/pick-and-place.toml")));
  for (int m = 0; m < 3; ++m) {
    EXPECT_EQ(column(t, "shaft_speed_margin").values[3 + m], direct.summary.shaft_speed_margin[m]);
    EXPECT_EQ(column(t, "steady_state_winding_temperature").values[3 + m],
              direct.summary.steady_state_winding_temperature[m]);
  }
}

TEST(Sweep, AnInterruptedStudyResumesWithoutRedoingFinishedRuns) {
  const StudyDefinition s = study_from_arguments(base_case(), {"model.alpha=0.1,0.2,0.3,0.4,0.5,0.6"});
  const std::string path = testing::TempDir() + "/resume.h5";
  std::atomic<bool> stop{false};
  SweepOptions first;
  first.threads = 1;
  first.stop = &stop;
  first.progress = [&](long done, long, long) {
    if (done == 2) stop = true;  // as SIGINT would
  };
  const SweepSummary a = sweep_to_file(s, path, first);
  EXPECT_FALSE(a.complete);
  EXPECT_EQ(a.done, 2);
  std::string text;
  EXPECT_EQ(column(read_study_columns(path, text), "done").values, (std::vector<double>{1, 1, 0, 0, 0, 0}));
  SweepOptions again;
  again.resume = true;
  const SweepSummary b = sweep_to_file(s, path, again);
  EXPECT_TRUE(b.complete);
  EXPECT_EQ(b.resumed, 2);
  EXPECT_EQ(b.done, 6);
  const auto resumed = read_study_columns(path, text);
  const std::string fresh = testing::TempDir() + "/fresh.h5";
  sweep_to_file(s, fresh);
  const auto all = read_study_columns(fresh, text);
  for (const char* name : {"status", "steps", "max_abs_tau", "rms_tau", "max_constraint", "max_tracking_error"})
    EXPECT_EQ(column(resumed, name).values, column(all, name).values) << name;
  const StudyDefinition other = study_from_arguments(base_case(), {"model.alpha=0.1,0.2"});
  EXPECT_THROW(sweep_to_file(other, path, again), StudyError);
}

TEST(Sweep, ShardsMergeIntoTheFileOneProcessWrites) {
  const StudyDefinition s =
      study_from_arguments(base_case(), {"model.alpha=0.1,0.2,0.3,0.4,0.5", "simulation.duration=0.2"});
  const std::string dir = testing::TempDir();
  std::vector<std::string> shards;
  for (long i = 0; i < 3; ++i) {
    SweepOptions o;
    o.shard = parse_shard(fmt::format("{}/3", i));
    shards.push_back(dir + fmt::format("/shard-{}.h5", i));
    const SweepSummary r = sweep_to_file(s, shards.back(), o);
    EXPECT_TRUE(r.complete);
    EXPECT_EQ(r.done, i < 2 ? 2 : 1);
  }
  const SweepSummary m = merge_study_files({shards[2], shards[0], shards[1]}, dir + "/merged.h5");  // any order
  EXPECT_TRUE(m.complete);
  EXPECT_EQ(m.done, 5);
  sweep_to_file(s, dir + "/single.h5");
  std::string text;
  const auto merged = read_study_columns(dir + "/merged.h5", text),
             single = read_study_columns(dir + "/single.h5", text);
  ASSERT_EQ(merged.size(), single.size());
  for (std::size_t k = 0; k < merged.size(); ++k) {
    EXPECT_EQ(merged[k].path, single[k].path);
    if (merged[k].path == "runs/wall_s") continue;
    EXPECT_EQ(merged[k].values, single[k].values) << merged[k].path;
    EXPECT_EQ(merged[k].strings, single[k].strings) << merged[k].path;
  }
  EXPECT_FALSE(merge_study_files({shards[0]}, dir + "/part.h5").complete);
  const StudyDefinition other = study_from_arguments(base_case(), {"model.alpha=0.1,0.2"});
  sweep_to_file(other, dir + "/other.h5");
  EXPECT_THROW(merge_study_files({shards[0], dir + "/other.h5"}, dir + "/bad.h5"), StudyError);
  EXPECT_THROW(parse_shard("3/3"), StudyError);
  EXPECT_THROW(parse_shard("1of3"), StudyError);
}

TEST(Sweep, DriveStudiesKeepTheMarginsInfoPrints) {
  const std::string pp = test::source_path("cases/pick-and-place.toml");
  const StudyDefinition s = study_from_arguments(pp, {"drive.gearbox.ratio=40,50", "simulation.duration=0.3"});
  const std::string path = testing::TempDir() + "/margins.h5";
  EXPECT_EQ(sweep_to_file(s, path).failed, 0);
  std::string text;
  const auto t = read_study_columns(path, text);
  const DriveMargins fifty = drive_margins(load_case(pp, {"drive.gearbox.ratio=50", "simulation.duration=0.3"}));
  EXPECT_EQ(column(t, "torque_margin").values[1], fifty.torque_margin);
  EXPECT_EQ(column(t, "voltage_margin").values[1], fifty.voltage_margin);
  EXPECT_NEAR(fifty.torque_margin, 1.86, 0.005);  // what `deltasim info` prints for the default case
  // A lower ratio needs more current for the same torque: less current margin.
  EXPECT_LT(column(t, "current_margin").values[0], column(t, "current_margin").values[1]);
  EXPECT_GT(column(t, "max_abs_current").values[0], column(t, "max_abs_current").values[3]);
}

TEST(Sweep, TheCommandLineExitCodes) {
  const std::string out = testing::TempDir() + "/cli-sweep.h5", csv = testing::TempDir() + "/cli-sweep.csv";
  const auto ok =
      test::run_deltasim("sweep --case " + base_case() + " --vary model.alpha=0.3,0.5 --set-nothing -o " + out);
  EXPECT_EQ(ok.code, 2) << ok.output;  // an unknown option is a usage error
  const auto good =
      test::run_deltasim("sweep --case " + base_case() + " --vary model.alpha=0.3,0.5 -o " + out + " --csv " + csv);
  EXPECT_EQ(good.code, 0) << good.output;
  EXPECT_NE(good.output.find("2 of 2 runs done"), std::string::npos) << good.output;
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_NE(header.find("max_abs_tau_1"), std::string::npos) << header;
  const auto failing = test::run_deltasim("sweep --case " + base_case() + " --vary solver.max_steps=20 -o " + out);
  EXPECT_EQ(failing.code, 1) << failing.output;
  const auto bad = test::run_deltasim("sweep " + test::source_path("cases/report-pd.toml") + " -o " + out);
  EXPECT_EQ(bad.code, 2) << bad.output;
}

}  // namespace
}  // namespace deltasim
