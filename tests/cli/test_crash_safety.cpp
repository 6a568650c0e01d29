// Nothing lost: a run never destroys the file it replaces before the new one exists, a second
// writer is refused, a kill -9 leaves the samples up to the last checkpoint readable, a full disk
// stops the run with the documented message and a readable file, SIGHUP is a SIGTERM, outputs
// that are inputs are refused, and a run that fails at the start records its real message.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

#include "command_support.hpp"
#include "deltasim/app/commands.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/output/output_error.hpp"
#include "deltasim/output/recover.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;

using Result = deltasim::test::CommandResult;
using deltasim::test::run_command;
using deltasim::test::string_attribute;
Result run(const std::string& args) { return deltasim::test::run_deltasim(args); }
std::string case_path(const std::string& name) { return deltasim::test::source_path("cases/" + name); }

/// A fresh directory per test: leftovers of an earlier test run cannot make a test pass.
std::string fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(testing::TempDir()) / ("crash-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

/// A run of the 60 s coast stretched to hours: it is still running when the test acts on it.
pid_t start_long_run(const std::string& out) {
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string c = case_path("report-coast-long.toml");
    execl(DELTASIM_EXE, DELTASIM_EXE, "run", c.c_str(), "-o", out.c_str(), "--quiet", "--set",
          "simulation.duration=1e5", "--set", "output.interval=1e-3", static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

template <typename T>
T number_attribute(hid_t loc, const char* name) {
  T value{};
  const hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
  if (a < 0) return value;
  H5Aread(a, std::is_floating_point_v<T> ? H5T_NATIVE_DOUBLE : H5T_NATIVE_LLONG, &value);
  H5Aclose(a);
  return value;
}

/// What a reader finds in a result file.
struct FileView {
  bool opened = false;
  std::string status, failure;
  long long samples = 0;
  double t_end = 0;
  std::vector<double> time;
  hsize_t q_rows = 0;
  bool q_finite = true;
  std::vector<double> q;  ///< row-major, q_rows x 6
  bool q_finite_up_to(std::size_t rows) const {
    for (std::size_t k = 0; k < rows * 6 && k < q.size(); ++k)
      if (!std::isfinite(q[k])) return false;
    return q.size() >= rows * 6;
  }
};

FileView read_file(const std::string& path) {
  FileView v;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return v;
  v.opened = true;
  v.status = string_attribute(f, "status");
  v.failure = string_attribute(f, "failure");
  v.samples = number_attribute<long long>(f, "samples");
  v.t_end = number_attribute<double>(f, "t_end");
  const hid_t d = H5Dopen2(f, "/time", H5P_DEFAULT);
  if (d >= 0) {
    const hid_t s = H5Dget_space(d);
    hsize_t n = 0;
    H5Sget_simple_extent_dims(s, &n, nullptr);
    v.time.resize(n);
    if (n > 0 && H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.time.data()) < 0) v.time.clear();
    H5Sclose(s);
    H5Dclose(d);
  }
  const hid_t q = H5Dopen2(f, "/state/q", H5P_DEFAULT);
  if (q >= 0) {
    const hid_t s = H5Dget_space(q);
    std::array<hsize_t, 2> dims{};
    H5Sget_simple_extent_dims(s, dims.data(), nullptr);
    v.q_rows = dims[0];
    std::vector<double> data(dims[0] * dims[1]);
    if (!data.empty() && H5Dread(q, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
      v.q_finite = false;
    for (double x : data) v.q_finite = v.q_finite && std::isfinite(x);
    v.q = data;
    H5Sclose(s);
    H5Dclose(q);
  }
  H5Fclose(f);
  return v;
}

TEST(CrashSafety, KillNineKeepsTheOldFileAndTheSamplesUpToTheLastCheckpoint) {
  const std::string dir = fresh_dir("kill9"), out = dir + "/run.h5";
  ASSERT_EQ(run("run " + case_path("report-pd.toml") + " -q -o " + out).code, 0);
  const std::string before = bytes_of(out);
  const pid_t pid = start_long_run(out);
  ASSERT_GT(pid, 0);
  sleep(2);
  try {  // a file still being written is not "recovered" under its writer
    deltasim::recover_partial(out + ".partial");
    ADD_FAILURE() << "recover_partial took a file another process is writing";
  } catch (const deltasim::OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("being written by another deltasim"), std::string::npos) << e.what();
  }
  kill(pid, SIGKILL);
  EXPECT_EQ(wait_exit(pid), -SIGKILL);
  const Result missing = run("recover " + dir + "/no-such.h5.partial");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.output.find("no such file"), std::string::npos) << missing.output;
  // A path through a regular file is not "no such file": the file system's own reason is given.
  const Result through_file = run("recover " + out + "/inside.h5.partial");
  EXPECT_EQ(through_file.code, 2);
  EXPECT_NE(through_file.output.find("Not a directory"), std::string::npos) << through_file.output;
  EXPECT_EQ(bytes_of(out), before) << "the file being replaced was touched";
  // A kill inside a checkpoint's flush needs the journal played back (CrashPoints covers every
  // such point); elsewhere the file is whole already.
  const deltasim::RecoveredFile recovered = deltasim::recover_partial(out + ".partial");
  const FileView v = read_file(out + ".partial");
  ASSERT_TRUE(v.opened) << "the killed run's file cannot be opened";
  EXPECT_EQ(v.status, "incomplete");
  EXPECT_NE(v.failure.find("killed"), std::string::npos) << v.failure;
  ASSERT_GE(v.samples, 1024) << "no checkpoint in 2 s";
  EXPECT_EQ(recovered.samples, v.samples);
  // Every dataset as the last checkpoint left it: as many rows as `samples` promises.
  const auto n = static_cast<std::size_t>(v.samples);
  ASSERT_EQ(v.time.size(), n);
  ASSERT_EQ(v.q_rows, n);
  EXPECT_DOUBLE_EQ(v.time[n - 1], v.t_end);
  for (std::size_t i = 1; i < n; ++i) ASSERT_NEAR(v.time[i] - v.time[i - 1], 1e-3, 1e-9) << i;
  EXPECT_TRUE(v.q_finite_up_to(n));
}

TEST(CrashSafety, ASecondWriterIsRefusedAndSighupStopsTheFirstLikeSigterm) {
  const std::string dir = fresh_dir("second"), out = dir + "/run.h5";
  const pid_t pid = start_long_run(out);
  ASSERT_GT(pid, 0);
  usleep(500000);
  const Result second = run("run " + case_path("report-pd.toml") + " -q -o " + out);
  EXPECT_EQ(second.code, 2) << second.output;
  EXPECT_NE(second.output.find("another deltasim is writing '" + out + "'"), std::string::npos) << second.output;
  kill(pid, SIGHUP);
  EXPECT_EQ(wait_exit(pid), 1);
  const FileView v = read_file(out);
  ASSERT_TRUE(v.opened);
  EXPECT_EQ(v.status, "incomplete");
  EXPECT_NE(v.failure.find("interrupted at t = "), std::string::npos) << v.failure;
  EXPECT_GT(v.samples, 0);
  EXPECT_EQ(static_cast<long long>(v.time.size()), v.samples);
  EXPECT_FALSE(fs::exists(out + ".partial"));
}

TEST(CrashSafety, AReaderHoldingTheOldFileKeepsItAndTheNewRunLands) {
  const std::string dir = fresh_dir("reader"), out = dir + "/run.h5";
  ASSERT_EQ(run("run " + case_path("report-pd.toml") + " -q -o " + out + " --set simulation.duration=0.5").code, 0);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t held = H5Fopen(out.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(held, 0);
  const Result r = run("run " + case_path("report-pd.toml") + " -q -o " + out);
  EXPECT_EQ(r.code, 0) << r.output;
  const hid_t d = H5Dopen2(held, "/time", H5P_DEFAULT);
  const hid_t s = H5Dget_space(d);
  hsize_t n = 0;
  H5Sget_simple_extent_dims(s, &n, nullptr);
  EXPECT_EQ(n, 501u) << "the reader's file changed under it";
  H5Sclose(s);
  H5Dclose(d);
  H5Fclose(held);
  const FileView v = read_file(out);
  EXPECT_EQ(v.status, "complete");
  EXPECT_EQ(v.time.size(), 2001u);
}

TEST(CrashSafety, AFullDiskLeavesTheLastCheckpointReadableWithTheDocumentedMessage) {
  // ulimit -f stands in for a full disk (the program ignores SIGXFSZ, so the write fails): it
  // needs no privileges, unlike a small mount.
  const std::string dir = fresh_dir("full"), out = dir + "/run.h5";
  const Result r = run_command("sh -c 'ulimit -f 16384; exec " + std::string(DELTASIM_EXE) + " run " +
                               case_path("report-coast-long.toml") + " -q -o " + out +
                               " --set simulation.duration=2000 --set output.interval=1e-3'");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("writing '" + out + "' failed: the disk is full"), std::string::npos) << r.output;
  const FileView v = read_file(out);
  ASSERT_TRUE(v.opened) << "the file left by a full disk cannot be opened";
  EXPECT_EQ(v.status, "incomplete");
  EXPECT_NE(v.failure.find("the disk is full"), std::string::npos) << v.failure;
  ASSERT_GT(v.samples, 1024);
  EXPECT_EQ(static_cast<long long>(v.time.size()), v.samples);
  EXPECT_EQ(v.q_rows, v.time.size());
  EXPECT_TRUE(v.q_finite);
  EXPECT_DOUBLE_EQ(v.time.back(), v.t_end);
  EXPECT_LT(fs::file_size(out), 16384u * 1024u);
}

TEST(CrashSafety, ADiskFullBeforeTheFirstSampleLeavesTheOldFileAsItWas) {
  const std::string dir = fresh_dir("full-at-start"), out = dir + "/run.h5";
  ASSERT_EQ(run("run " + case_path("report-pd.toml") + " -q -o " + out + " --set simulation.duration=0.5").code, 0);
  const std::string before = bytes_of(out);
  const Result r = run_command("sh -c 'ulimit -f 4; exec " + std::string(DELTASIM_EXE) + " run " +
                               case_path("report-pd.toml") + " -q -o " + out + "'");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("the disk is full"), std::string::npos) << r.output;
  EXPECT_EQ(bytes_of(out), before);
  EXPECT_FALSE(fs::exists(out + ".partial"));
}

TEST(CrashSafety, AnOutputThatIsAnInputIsRefused) {
  const std::string dir = fresh_dir("inputs");
  const std::string case_copy = dir + "/case.toml";
  fs::copy_file(case_path("report-quintic.toml"), case_copy);  // has the trajectory `inverse` needs
  fs::create_symlink(case_copy, dir + "/link.h5");
  fs::create_directories(dir + "/sub");
  const std::string text = bytes_of(case_copy);
  for (const std::string& output : {case_copy, dir + "/sub/../case.toml", dir + "/link.h5"}) {
    for (const char* command : {"run", "inverse", "drift"}) {
      const Result r = run(std::string(command) + " " + case_copy + " -o " + output);
      EXPECT_EQ(r.code, 2) << command << " " << output << "\n" << r.output;
      EXPECT_NE(r.output.find("is the input"), std::string::npos) << r.output;
    }
  }
  EXPECT_EQ(bytes_of(case_copy), text);
  const std::string run_file = dir + "/pd.h5";
  ASSERT_EQ(run("run " + case_path("report-pd.toml") + " -q -o " + run_file + " --set simulation.duration=0.1").code,
            0);
  const std::string before = bytes_of(run_file);
  const Result c = run("compare " + run_file + " " + run_file + " --report " + run_file);
  EXPECT_EQ(c.code, 2) << c.output;
  EXPECT_EQ(bytes_of(run_file), before);
}

TEST(CrashSafety, ARunThatFailsAtTheStartRecordsItsRealMessage) {
  // The case parser rejects such rates; the library takes them from code, and fails at the start.
  const std::string dir = fresh_dir("start"), out = dir + "/run.h5";
  deltasim::CaseConfig config = deltasim::load_case(case_path("report-pd.toml"));
  config.initial.phi_rate = deltasim::Vec3Config{1e9, 0, 0};
  std::string message;
  try {
    deltasim::run_to_file(config, out);
  } catch (const deltasim::SimulationError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("inconsistent initial values"), std::string::npos) << message;
  const FileView v = read_file(out);
  ASSERT_TRUE(v.opened);
  EXPECT_EQ(v.status, "incomplete");
  EXPECT_EQ(v.failure, message);
  EXPECT_EQ(v.samples, 0);
}

}  // namespace
