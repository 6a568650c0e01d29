// A kill at every write a run makes: the run is killed at its k-th file write, for every k from
// the first to the last (a preloaded shim, tests/support/crash_after_writes.c; for odd k after
// half of that write, a write cut short), and each time `recover_partial` must give a file that
// opens, whose every dataset reads whole, and whose `samples` rows are the complete run's to the
// bit; and where the journal is empty the file must be all that before any recovery. This is what a kill -9 that lands
// inside a checkpoint's flush does (HDF5 has then rewritten some blocks and not others).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

#include "command_support.hpp"
#include "deltasim/output/output_error.hpp"
#include "deltasim/output/recover.hpp"
#include "output/hdf5_visit.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;

struct Series {
  std::vector<double> time, q;
};

/// Reads every dataset of the file whole (false if one cannot be read) and keeps time and q.
bool read_everything(const std::string& path, Series& s, long long& samples, double& t_end, std::string& status) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return false;
  bool ok = true;
  samples = -1;
  if (H5Aexists(f, "samples") > 0) {
    const hid_t a = H5Aopen(f, "samples", H5P_DEFAULT);
    ok = ok && H5Aread(a, H5T_NATIVE_LLONG, &samples) >= 0;
    H5Aclose(a);
    const hid_t b = H5Aopen(f, "t_end", H5P_DEFAULT);
    ok = ok && b >= 0 && H5Aread(b, H5T_NATIVE_DOUBLE, &t_end) >= 0;
    if (b >= 0) H5Aclose(b);
  }
  status = deltasim::test::string_attribute(f, "status");
  struct Visit {
    Series* s;
    bool ok = true;
  } visit{&s};
  auto callback = [](hid_t root, const char* name, const H5O_info_t* info, void* data) -> herr_t {
    auto& v = *static_cast<Visit*>(data);
    if (info->type != H5O_TYPE_DATASET) return 0;
    const hid_t d = H5Dopen2(root, name, H5P_DEFAULT);
    if (d < 0) {
      v.ok = false;
      return 0;
    }
    const hid_t space = H5Dget_space(d);
    const hssize_t n = H5Sget_simple_extent_npoints(space);
    H5Sclose(space);
    const hid_t type = H5Dget_type(d);
    const bool numeric = H5Tget_class(type) == H5T_FLOAT || H5Tget_class(type) == H5T_INTEGER;
    H5Tclose(type);
    if (numeric && n > 0) {
      std::vector<double> values(static_cast<std::size_t>(n));
      if (H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0) v.ok = false;
      const std::string dataset = name;
      if (dataset == "time") v.s->time = values;
      if (dataset == "state/q") v.s->q = values;
    }
    H5Dclose(d);
    return 0;
  };
  ok = ok && deltasim::visit_objects(f, callback, &visit) >= 0 && visit.ok;
  H5Fclose(f);
  return ok;
}

/// The run, killed at its k-th write (k = 0: not killed); COUNT_FILE gets the number of writes.
int run_killed_at(long k, const std::string& out, const std::string& count_file = "") {
  const pid_t pid = fork();
  if (pid == 0) {
    setenv("LD_PRELOAD", DELTASIM_CRASH_SHIM, 1);
    setenv("ASAN_OPTIONS", "verify_asan_link_order=0", 1);  // the shim is loaded before the sanitizer
    if (k > 0) setenv("CRASH_AFTER_WRITES", std::to_string(k).c_str(), 1);
    if (k % 2 == 1) setenv("CRASH_HALF_WRITE", "1", 1);
    if (!count_file.empty()) setenv("CRASH_COUNT_FILE", count_file.c_str(), 1);
    const std::string c = deltasim::test::source_path("cases/report-coast-long.toml");
    execl(DELTASIM_EXE, DELTASIM_EXE, "run", c.c_str(), "-o", out.c_str(), "--quiet", "--set",
          "simulation.duration=3.5", "--set", "output.interval=1e-3", static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(CrashPoints, AKillAtAnyWriteRecoversToTheLastCheckpoint) {
  const fs::path dir = fs::path(testing::TempDir()) / "crash-points";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string whole = (dir / "whole.h5").string(), count_file = (dir / "count").string();
  ASSERT_EQ(run_killed_at(0, whole, count_file), 0);
  long writes = 0;
  std::ifstream(count_file) >> writes;
  ASSERT_GT(writes, 50) << "the shim counted no writes: is it preloaded?";
  Series reference;
  long long samples = 0;
  double t_end = 0;
  std::string status;
  ASSERT_TRUE(read_everything(whole, reference, samples, t_end, status));
  ASSERT_EQ(samples, 3501);

  const std::string out = (dir / "run.h5").string(), partial = out + ".partial";
  long unrecoverable = 0, last_unrecoverable = 0, restored = 0, whole_as_is = 0;
  std::set<long long> checkpoints;
  for (long k = 1; k <= writes; ++k) {
    SCOPED_TRACE("killed at write " + std::to_string(k) + " of " + std::to_string(writes));
    fs::remove(out);
    ASSERT_EQ(run_killed_at(k, out), 137);
    ASSERT_FALSE(fs::exists(out)) << "a killed run renamed its file into place";
    const std::string journal = deltasim::journal_file(partial);
    if (!fs::exists(journal) || fs::file_size(journal) == 0) {
      // Whole as it is: the last checkpoint (or a kill before the first one).
      Series as_is;
      std::string as_is_status;
      if (read_everything(partial, as_is, samples, t_end, as_is_status) && samples >= 0) {
        const auto n = static_cast<std::size_t>(samples);
        ASSERT_EQ(as_is.time.size(), n) << "an empty journal, yet the file is not its last checkpoint";
        for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(as_is.time[i], reference.time[i]) << i;
        ++whole_as_is;
      }
    }
    deltasim::RecoveredFile r;
    try {
      r = deltasim::recover_partial(partial);
    } catch (const deltasim::OutputError&) {
      ++unrecoverable;
      last_unrecoverable = k;
      continue;
    }
    restored += r.restored_blocks > 0;
    EXPECT_FALSE(fs::exists(deltasim::journal_file(partial)));
    Series s;
    ASSERT_TRUE(read_everything(partial, s, samples, t_end, status))
        << "a dataset of the recovered file cannot be read";
    EXPECT_EQ(status, "incomplete");
    if (samples < 0) continue;  // killed before the first sample's checkpoint: nothing promised
    checkpoints.insert(samples);
    const auto n = static_cast<std::size_t>(samples);
    ASSERT_EQ(s.time.size(), n) << "the datasets are not as the checkpoint left them";
    ASSERT_EQ(s.q.size(), 6 * n);
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(s.time[i], reference.time[i]) << i;
    for (std::size_t i = 0; i < 6 * n; ++i) ASSERT_EQ(s.q[i], reference.q[i]) << i;
    if (n > 0) {
      EXPECT_EQ(t_end, s.time[n - 1]);
    }
  }
  // Only a kill before the file's first checkpoint leaves nothing, and a handful of writes make it.
  EXPECT_LE(last_unrecoverable, 5);
  EXPECT_EQ(unrecoverable, last_unrecoverable);
  EXPECT_GE(checkpoints.size(), 4u) << "the kills did not span the checkpoints (0, 1024, 2048, 3072 samples)";
  EXPECT_GT(restored, 10) << "no kill landed inside a checkpoint: the journal went untested";
  EXPECT_GT(whole_as_is, 10) << "no kill landed between checkpoints";
}

}  // namespace
