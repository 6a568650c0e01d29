// The executable: exit codes (0 ok, 1 simulation failed, 2 bad input or usage), messages and
// the summary line.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <array>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "command_support.hpp"
#include "test_support.hpp"

namespace {

using Result = deltasim::test::CommandResult;
using deltasim::test::run_command;
Result run(const std::string& args) { return deltasim::test::run_deltasim(args); }

std::string case_path(const std::string& name) { return deltasim::test::source_path("cases/" + name); }
std::string out_path(const std::string& name) { return testing::TempDir() + "/" + name; }

TEST(Cli, RunSucceedsAndPrintsASummary) {
  const Result r = run("run " + case_path("report-pd.toml") + " -o " + out_path("cli.h5"));
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("report-pd: complete at t = 2 s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("steps"), std::string::npos);
  EXPECT_NE(r.output.find("max |g|"), std::string::npos);
}

TEST(Cli, TheDefaultCaseReportsTrackingAndTheDrives) {
  const Result r = run("run " + case_path("pick-and-place.toml") + " -o " + out_path("pp.h5"));
  EXPECT_EQ(r.code, 0) << r.output;
  for (const char* what :
       {"tracking: max error at the motors", " mrad", "arms: peak torque", "motor shafts: peak torque",
        "verdict: feasible", "peak |i|", "peak |u|", "energy [J per cycle]", "0 limit events"})
    EXPECT_NE(r.output.find(what), std::string::npos) << what << "\n" << r.output;
  const Result info = run("info " + case_path("pick-and-place.toml"));
  EXPECT_EQ(info.code, 0) << info.output;
  EXPECT_NE(info.output.find("margins: torque 1.86, speed 1.47"), std::string::npos) << info.output;
  const Result inverse = run("inverse " + case_path("pick-and-place.toml") + " -o " + out_path("pp-id.h5"));
  EXPECT_EQ(inverse.code, 0) << inverse.output;
  EXPECT_NE(inverse.output.find("peak |i|"), std::string::npos) << inverse.output;
}

TEST(Cli, VersionAndHelp) {
  EXPECT_EQ(run("--version").code, 0);
  EXPECT_NE(run("--version").output.find("deltasim"), std::string::npos);
  for (const char* sub : {"", "run ", "info "}) {
    const Result r = run(std::string(sub) + "--help");
    EXPECT_EQ(r.code, 0) << sub;
    EXPECT_NE(r.output.find("Usage"), std::string::npos) << r.output;
  }
}

TEST(Cli, InfoPrintsTheResolvedRobot) {
  const Result r = run("info " + case_path("report-pd.toml"));
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("tau = (-2.22821, -2.22821, -2.22821) N m"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("-0.587683) m"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("condition number"), std::string::npos);
}

TEST(Cli, InfoRoundsNumbersForReading) {
  // 0.2 - 0.05 is 0.15000000000000002 in binary; the report is read, not parsed.
  const Result r = run("info " + case_path("report-pd.toml") + " --set robot.base_radius=0.2");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("rA = 0.2 m, rB = 0.05 m, r = rA - rB = 0.15 m"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("p = FK(phi) = (0, 0, "), std::string::npos) << r.output;  // round-off next to z shown as 0
  EXPECT_EQ(r.output.find("0000000"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("9999999"), std::string::npos) << r.output;
  // Round-off such as 1e-17 in p or J reads as 0 (|g| is a residual: it is printed in e-format).
  EXPECT_EQ(r.output.substr(0, r.output.find("|g|")).find("e-1"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.substr(r.output.find("task Jacobian")).find("e-1"), std::string::npos) << r.output;
}

/// Exit code, stdout and stderr apart (run_command merges them).
struct SplitResult {
  int code;
  std::string out, err;
};
SplitResult run_split(const std::string& args, const std::string& name) {
  const std::string err_file = out_path(name + ".stderr");
  const Result r = run_command("(" + std::string(DELTASIM_EXE) + " " + args + " 2>" + err_file + ")");
  SplitResult s{r.code, r.output, ""};
  if (std::FILE* f = std::fopen(err_file.c_str(), "r")) {
    std::array<char, 4096> buf{};
    while (std::fgets(buf.data(), buf.size(), f)) s.err += buf.data();
    std::fclose(f);
  }
  return s;
}

TEST(Cli, WarningsGoToStderrAndTheRunGoesOn) {
  SplitResult r = run_split("run " + case_path("report-quintic.toml") + " -o " + out_path("quintic.h5"), "quintic");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("report-quintic: complete at t = 0.4 s"), std::string::npos) << r.out;
  EXPECT_EQ(r.err.find("deltasim: warning: the case plans a [trajectory] but input kind hold does not follow it"), 0u)
      << r.err;
  EXPECT_NE(r.err.find("input.kind = \"tracking\" (torque mode) or drive.mode = \"position\""), std::string::npos)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;  // one line
  r = run_split("inverse " + case_path("report-quintic.toml") + " -o " + out_path("quintic-id.h5"), "quintic-id");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");  // inverse is what the trajectory is for
  r = run_split("run " + case_path("pick-and-place.toml") + " -q -o " + out_path("pp-short.h5") +
                    " --set simulation.duration=0.3",
                "pp-short");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("deltasim: warning: simulation.duration = 0.3 s is shorter than the trajectory (1.2 s)"),
            std::string::npos)
      << r.err;
  r = run_split("run " + case_path("report-pd.toml") + " -q -o " + out_path("pd-quiet.h5"), "pd-quiet");
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.err, "");  // nothing to warn about
  // A failing run keeps its exit code with a warning printed first.
  r = run_split("run " + case_path("pick-and-place.toml") + " -q -o " + out_path("pp-fail.h5") +
                    " --set simulation.duration=0.3 --set solver.max_steps=20",
                "pp-fail");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("deltasim: warning: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("deltasim: simulation failed"), std::string::npos) << r.err;
}

TEST(Cli, DriftKeepsMinimalForACaseWithDrives) {
  const SplitResult r = run_split("drift " + case_path("pick-and-place.toml") + " -o " + out_path("pp-drift.h5") +
                                      " --formulations minimal,index1 --duration 0.05",
                                  "pp-drift");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("left out"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("minimal"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("index1"), std::string::npos) << r.out;
}

TEST(Cli, TheRunSummaryGivesTheTrackingErrorAfterSettling) {
  // report-pd's reference starts 0.17 rad from the initial pose: the overall max is that step.
  const std::string out = out_path("pd-settled.h5");
  const Result r = run("run " + case_path("report-pd.toml") + " -q -o " + out);
  EXPECT_EQ(r.code, 0) << r.output;
  const std::string printed = "tracking: max error at the motors 174 mrad, after settling ";
  const auto at = r.output.find(printed);
  ASSERT_NE(at, std::string::npos) << r.output;
  const double settled = std::stod(r.output.substr(at + printed.size()));
  EXPECT_GT(settled, 0.0);
  EXPECT_LT(settled, 100.0);
  const hid_t f = H5Fopen(out.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t g = H5Gopen2(f, "diagnostics", H5P_DEFAULT);
  double overall = 0, after = 0;
  const hid_t a = H5Aopen(g, "max_tracking_error", H5P_DEFAULT),
              b = H5Aopen(g, "max_settled_tracking_error", H5P_DEFAULT);
  ASSERT_GE(b, 0);
  H5Aread(a, H5T_NATIVE_DOUBLE, &overall);
  H5Aread(b, H5T_NATIVE_DOUBLE, &after);
  H5Aclose(a);
  H5Aclose(b);
  H5Gclose(g);
  H5Fclose(f);
  EXPECT_NEAR(overall, 0.174, 0.001);
  EXPECT_NEAR(after * 1e3, settled, 0.01 * settled);  // the printed figure is the file's
}

TEST(Cli, AMisspeltSubcommandSuggestsTheNearest) {
  Result r = run("runn " + case_path("report-pd.toml"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("deltasim: unknown subcommand 'runn'; did you mean 'run'?"), std::string::npos) << r.output;
  r = run("Info " + case_path("report-pd.toml"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("did you mean 'info'?"), std::string::npos) << r.output;
  r = run("comapre a.h5 b.h5");
  EXPECT_NE(r.output.find("did you mean 'compare'?"), std::string::npos) << r.output;
  r = run("frobnicate");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.output.find("did you mean"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("(valid: run, info, drift, inverse, workspace, compare, sweep, size, recover)"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(run("run").code, 2);  // other usage errors as before
  EXPECT_NE(run("run").output.find("case is required"), std::string::npos) << run("run").output;
}

TEST(Cli, BadInputExitsWithTwo) {
  Result r = run("run " + case_path("report-pd.toml") + " -o " + out_path("bad.h5") + " --set model.alpah=0.4");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("did you mean 'model.alpha'?"), std::string::npos) << r.output;
  EXPECT_EQ(run("run /nonexistent.toml").code, 2);
  EXPECT_EQ(run("run").code, 2);
  EXPECT_EQ(run("frobnicate").code, 2);
  r = run("run " + case_path("report-pd.toml") + " -o /nonexistent-dir/x.h5");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("cannot create the output file"), std::string::npos) << r.output;
}

TEST(Cli, DriftPrintsTheTableForTheChosenFormulations) {
  const Result r = run("drift " + case_path("report-pd.toml") + " -o " + out_path("drift.h5") +
                       " --formulations index1,ggl --duration 0.2");
  EXPECT_EQ(r.code, 0) << r.output;
  for (const char* name : {"minimal", "index1", "ggl", "max|g|", "steps"})
    EXPECT_NE(r.output.find(name), std::string::npos) << name;
  EXPECT_EQ(r.output.find("baumgarte"), std::string::npos);
  const Result bad =
      run("drift " + case_path("report-pd.toml") + " -o " + out_path("drift.h5") + " --formulations index2");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.output.find("unknown formulation 'index2'"), std::string::npos) << bad.output;
}

std::string reference(const std::string& name) {
  return deltasim::test::source_path("tests/reference/" + name + ".h5");
}

TEST(Cli, CompareOfTwoRunsOfTheSameCasePasses) {
  ASSERT_EQ(run("run " + case_path("report-pd.toml") + " -q -o " + out_path("same.h5")).code, 0);
  // The case as shipped runs the default formulation, baumgarte.
  const Result r = run("compare " + out_path("same.h5") + " " + reference("report-pd-lumped-baumgarte"));
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("PASS: 31 signals, 0 failed"), std::string::npos) << r.output;
}

TEST(Cli, DeliberateModelChangesFailTheReferenceComparison) {
  // A parameter off by 1 % (alpha, the forearm mass) and a flipped sign (variant seed has the
  // report's arm-gravity sign) must all be caught.
  for (const char* change : {"model.alpha=0.505", "robot.links.forearm_mass=0.12524", "model.variant=seed"}) {
    ASSERT_EQ(run("run " + case_path("report-pd.toml") + " -q -o " + out_path("changed.h5") +
                  " --set output.interval=0.01 --set " + change)
                  .code,
              0);
    const Result r = run("compare " + out_path("changed.h5") + " " + reference("report-pd-lumped-index1"));
    EXPECT_EQ(r.code, 1) << change << "\n" << r.output;
    EXPECT_NE(r.output.find("FAIL  state/q:phi"), std::string::npos) << change << "\n" << r.output;
  }
}

TEST(Cli, CompareReportsAndErrors) {
  ASSERT_EQ(
      run("run " + case_path("report-pd.toml") + " -q -o " + out_path("short.h5") + " --set simulation.duration=1")
          .code,
      0);
  Result r = run("compare " + out_path("short.h5") + " " + reference("report-pd-lumped-index1") + " --report " +
                 out_path("report.csv"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("does not cover"), std::string::npos) << r.output;
  std::FILE* csv = std::fopen(out_path("report.csv").c_str(), "r");
  ASSERT_NE(csv, nullptr);
  std::array<char, 128> header{};
  ASSERT_NE(std::fgets(header.data(), header.size(), csv), nullptr);
  EXPECT_STREQ(header.data(), "signal,time,reference,actual,low,high,violation\n");
  std::fclose(csv);
  EXPECT_EQ(run("compare /nonexistent.h5 " + reference("report-pd-lumped-index1")).code, 2);
  EXPECT_EQ(run("compare " + case_path("report-pd.toml") + " " + reference("report-pd-lumped-index1")).code, 2);
}

TEST(Cli, SigintClosesTheFileWithWhatWasComputed) {
  const std::string out = out_path("interrupted.h5");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string c = case_path("report-coast-long.toml");
    execl(DELTASIM_EXE, DELTASIM_EXE, "run", c.c_str(), "-o", out.c_str(), "--quiet", "--set",
          "simulation.duration=1e6", "--set", "output.interval=0.1", static_cast<char*>(nullptr));
    _exit(127);
  }
  usleep(400000);
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const Result r = run("compare " + out + " " + out);  // readable, and says it is incomplete
  EXPECT_NE(r.output.find("is incomplete: interrupted at t = "), std::string::npos) << r.output;
}

TEST(Cli, AFullDiskStopsTheRunWithAMessageAndAnIncompleteFile) {
  // A 1 MB tmpfs fills up during a long run. Mounting needs privileges the test may not have
  // (tests/cli/test_crash_safety.cpp does the same with a file-size limit, everywhere).
  const std::string dir = out_path("small-disk");
  std::system(("mkdir -p " + dir).c_str());
  if (std::system(("mount -t tmpfs -o size=1m tmpfs " + dir + " 2>/dev/null").c_str()) != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here";
  const Result r = run("run " + case_path("report-coast-long.toml") + " -q -o " + dir +
                       "/out.h5 --set simulation.duration=200 --set output.interval=1e-3");
  const Result check = run("compare " + dir + "/out.h5 " + dir + "/out.h5");
  std::system(("umount " + dir).c_str());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("the disk is full"), std::string::npos) << r.output;
  EXPECT_NE(check.output.find("is incomplete"), std::string::npos) << check.output;
}

TEST(Cli, LongRunsShowProgressOnATerminalOnly) {
  // About 1.4 s of work (sampled control on IDA is expensive); `script` gives the run a terminal.
  const std::string args = "run " + case_path("report-pd.toml") + " -o " + out_path("progress.h5") +
                           " --set simulation.duration=30 --set input.sample_rate=1000 --set output.interval=0.1"
                           " --set solver.integrator=ida";
  const Result tty = run_command("script -qec \"" + std::string(DELTASIM_EXE) + " " + args + "\" /dev/null");
  EXPECT_NE(tty.output.find("steps"), std::string::npos) << tty.output;
  EXPECT_NE(tty.output.find("h = "), std::string::npos) << tty.output;
  EXPECT_NE(tty.output.find(" s of 30 s ("), std::string::npos) << tty.output;  // how far, in percent
  EXPECT_NE(tty.output.find(" %)   ETA "), std::string::npos) << tty.output;
  const Result piped = run(args);
  EXPECT_EQ(piped.output.find("h = "), std::string::npos) << piped.output;
  EXPECT_EQ(piped.output.find('\r'), std::string::npos);
}

// --- Bounded input (issue 10): nothing blocks, reads forever or overflows the stack ---

/// `timeout` turns a hang into exit 124, so a regression fails instead of stalling the suite.
Result run_bounded(const std::string& args) {
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer reserves terabytes of address space: a memory limit would stop it at once.
  // The timeout still catches a read that never ends.
  return run_command("timeout 20 " + std::string(DELTASIM_EXE) + " " + args);
#else
  return run_command("ulimit -v 4000000; timeout 20 " + std::string(DELTASIM_EXE) + " " + args);
#endif
}

TEST(Cli, AFifoOrADeviceIsRefusedAsTheCaseFile) {
  const std::string fifo = out_path("case-fifo.toml");
  std::remove(fifo.c_str());
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  Result r = run_bounded("info " + fifo);  // no writer: opening it blocking would wait forever
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(fifo + ": the case file is a FIFO; it must be a regular file"), std::string::npos)
      << r.output;
  std::remove(fifo.c_str());
  for (const char* device : {"/dev/zero", "/dev/urandom"}) {
    r = run_bounded(std::string("run ") + device + " -o " + out_path("device.h5"));
    EXPECT_EQ(r.code, 2) << device << ": " << r.output;
    EXPECT_NE(r.output.find(std::string(device) + ": the case file is a character device"), std::string::npos)
        << r.output;
  }
}

std::string write_deep_file(const std::string& name, const std::string& line) {
  const std::string path = out_path(name);
  std::FILE* f = std::fopen(path.c_str(), "w");
  std::fputs("# 50 000 levels: toml++ alone overflows the stack\n", f);
  std::fputs(line.c_str(), f);
  std::fclose(f);
  return path;
}

std::string dotted_key(const char* open, const char* close) {
  std::string s = open;
  s += "a";
  for (int i = 1; i < 50000; ++i) s += ".a";
  return s + close;
}

TEST(Cli, DeepNestingIsABadInputNotACrash) {
  for (const auto& [name, line] :
       {std::pair{"deep-key.toml", dotted_key("", " = 1\n")}, std::pair{"deep-header.toml", dotted_key("[", "]\n")}}) {
    const std::string path = write_deep_file(name, line);
    const Result r = run_bounded("info " + path);
    EXPECT_EQ(r.code, 2) << name << ": " << r.output.substr(0, 300);
    EXPECT_NE(r.output.find(path + ":2: nested deeper than 32 levels"), std::string::npos) << r.output.substr(0, 300);
  }
}

TEST(Cli, TheCompareToleranceFileIsBoundedToo) {
  const std::string ref = deltasim::test::source_path("tests/reference/report-pd-lumped-index1.h5");
  const std::string path = write_deep_file("deep-tolerances.toml", dotted_key("[", "]\n"));
  Result r = run_bounded("compare " + ref + " " + ref + " --tolerances " + path);
  EXPECT_EQ(r.code, 2) << r.output.substr(0, 300);
  EXPECT_NE(r.output.find(path + ":2: nested deeper than 32 levels"), std::string::npos) << r.output.substr(0, 300);
  r = run_bounded("compare " + ref + " " + ref + " --tolerances /dev/zero");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("/dev/zero: the tolerance file is a character device"), std::string::npos) << r.output;
}

TEST(Cli, SimulationFailureExitsWithOne) {
  const Result r =
      run("run " + case_path("report-pd.toml") + " -o " + out_path("fail.h5") + " --set solver.max_steps=50");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("simulation failed"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("INCOMPLETE"), std::string::npos) << r.output;
}

}  // namespace
