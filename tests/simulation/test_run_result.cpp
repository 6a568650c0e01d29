// The in-memory result: its datasets are the HDF5 file's to the bit, runs on two threads at once
// give bit-identical results (nothing mutable is shared), and every deliberate error is one
// type carrying its exit code.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <thread>

#include <hdf5.h>

#include "deltasim/app/commands.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/error.hpp"
#include "deltasim/integrator/ida_integrator.hpp"
#include "deltasim/output/hdf5_writer.hpp"
#include "deltasim/simulation/run_result.hpp"
#include "deltasim/simulation/sample_layout.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

Eigen::MatrixXd read_dataset(hid_t file, const std::string& path) {
  const hid_t d = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  EXPECT_GE(d, 0) << path;
  const hid_t s = H5Dget_space(d);
  hsize_t dims[2] = {0, 1};
  H5Sget_simple_extent_dims(s, dims, nullptr);
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  RowMajor m(static_cast<Eigen::Index>(dims[0]), static_cast<Eigen::Index>(dims[1]));
  if (m.size() > 0) H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, m.data());
  H5Sclose(s);
  H5Dclose(d);
  return m;
}

TEST(RunResult, DatasetsAreTheHdf5FilesToTheBit) {
  for (const char* name : {"report-pd.toml", "pick-and-place.toml"}) {
    const CaseConfig c = load_case(test::source_path(std::string("cases/") + name), {"simulation.duration=0.3"});
    const RunResult memory = run_in_memory(c);
    const std::string path = testing::TempDir() + "/run-result.h5";
    {
      Hdf5Writer writer(path, c);
      writer.finish(simulate(c, &writer));
    }
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const auto paths = memory.dataset_paths();
    EXPECT_EQ(paths.size(), std::string(name) == "report-pd.toml" ? 11u : 16u) << name;
    for (const std::string& p : paths) {
      const Eigen::MatrixXd a = memory.dataset(p), b = read_dataset(f, "/" + p);
      ASSERT_EQ(a.rows(), b.rows()) << name << " " << p;
      ASSERT_EQ(a.cols(), b.cols()) << name << " " << p;
      EXPECT_TRUE((a.array() == b.array()).all()) << name << " " << p;
    }
    H5Fclose(f);
    EXPECT_EQ(memory.summary.samples, static_cast<long>(memory.samples.size()));
    EXPECT_THROW(memory.dataset("state/nothing"), std::out_of_range);
  }
}

TEST(RunResult, TwoThreadsRunningTheSameCaseGetBitIdenticalResults) {
  const CaseConfig c = load_case(test::source_path("cases/pick-and-place.toml"), {"simulation.duration=0.4"});
  RunResult a, b;
  std::thread ta([&] { a = run_in_memory(c); });
  std::thread tb([&] { b = run_in_memory(c); });
  ta.join();
  tb.join();
  const RunResult alone = run_in_memory(c);
  ASSERT_GT(a.samples.size(), 100u);
  for (const std::string& p : alone.dataset_paths()) {
    EXPECT_TRUE((a.dataset(p).array() == alone.dataset(p).array()).all()) << p;
    EXPECT_TRUE((b.dataset(p).array() == alone.dataset(p).array()).all()) << p;
  }
  EXPECT_EQ(a.summary.stats.steps, alone.summary.stats.steps);
}

void expect_same_run(const RunResult& a, const RunResult& b) {
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (const std::string& p : a.dataset_paths()) EXPECT_TRUE((a.dataset(p).array() == b.dataset(p).array()).all()) << p;
  EXPECT_EQ(a.summary.stats.steps, b.summary.stats.steps);
  EXPECT_EQ(a.summary.stats.residual_evals, b.summary.stats.residual_evals);
  EXPECT_EQ(a.summary.stats.jacobian_evals, b.summary.stats.jacobian_evals);
}

// A run on a workspace after others starts on their IDA memory (IDAReInit): it must give the
// numbers of a fresh IDA, whatever ran before (another size, a failed run, other options).
TEST(RunResult, ARunOnTheIdaOfEarlierRunsEqualsAFreshOne) {
  for (const char* linear_solver : {"klu", "dense"}) {
    SCOPED_TRACE(linear_solver);
    const std::string ls = std::string("solver.linear_solver=") + linear_solver;
    const CaseConfig c = load_case(test::source_path("cases/report-pd.toml"), {ls, "simulation.duration=0.5"});
    const RunResult fresh = run_in_memory(c);
    ASSERT_TRUE(fresh.summary.complete);
    SolverWorkspace workspace;
    // Another size and formulation, then the same case failing, then with other options.
    run_in_memory(load_case(test::source_path("cases/pick-and-place.toml"), {ls, "simulation.duration=0.05"}), {},
                  nullptr, &workspace);
    run_in_memory(load_case(test::source_path("cases/report-pd.toml"), {ls, "solver.max_steps=30"}), {}, nullptr,
                  &workspace);
    run_in_memory(
        load_case(test::source_path("cases/report-pd.toml"),
                  {ls, "simulation.duration=0.2", "solver.max_order=2", "solver.max_step=1e-3", "solver.rtol=1e-4"}),
        {}, nullptr, &workspace);
    const RunResult again = run_in_memory(c, {}, nullptr, &workspace);
    EXPECT_GE(workspace.reuses(), 2) << "the later runs did not reuse the IDA memory";
    expect_same_run(fresh, again);
    // A run without a workspace neither takes nor leaves memory there.
    const long reuses = workspace.reuses();
    expect_same_run(fresh, run_in_memory(c));
    EXPECT_EQ(workspace.reuses(), reuses);
    workspace.release();
    expect_same_run(fresh, run_in_memory(c, {}, nullptr, &workspace));
    EXPECT_EQ(workspace.reuses(), reuses) << "a released workspace starts fresh";
    // A workspace serves one run at a time: a run on one that another run holds is refused.
    workspace.claim();
    EXPECT_THROW(run_in_memory(c, {}, nullptr, &workspace), SimulationError);
    EXPECT_THROW(workspace.release(), std::logic_error);
    workspace.give_back();
    expect_same_run(fresh, run_in_memory(c, {}, nullptr, &workspace));
  }
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(RunResult, TwoThreadsWritingFilesAtOnceWriteTheFilesOfOneAtATime) {
  hbool_t threadsafe = false;
  H5is_library_threadsafe(&threadsafe);
  ASSERT_TRUE(threadsafe) << "this HDF5 is not thread-safe: HDF5 calls would need a lock of our own";
  const CaseConfig c = load_case(test::source_path("cases/pick-and-place.toml"), {"simulation.duration=0.3"});
  const std::string dir = testing::TempDir();
  std::thread ta([&] { run_to_file(c, dir + "/thread-a.h5"); });
  std::thread tb([&] { run_to_file(c, dir + "/thread-b.h5"); });
  ta.join();
  tb.join();
  run_to_file(c, dir + "/alone.h5");
  const std::string alone = file_bytes(dir + "/alone.h5");
  EXPECT_GT(alone.size(), 1000u);
  EXPECT_TRUE(file_bytes(dir + "/thread-a.h5") == alone);
  EXPECT_TRUE(file_bytes(dir + "/thread-b.h5") == alone);
}

TEST(Errors, EveryDeliberateErrorIsADeltasimErrorWithItsExitCode) {
  try {
    load_case(test::source_path("cases/report-pd.toml"), {"solver.rtol=abc"});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_code(), kExitBadInput);
  }
  try {
    CaseConfig c = load_case(test::source_path("cases/report-pd.toml"));
    c.initial.phi_rate = Vec3Config{1e9, 0, 0};
    run_in_memory(c);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_code(), kExitFailed);
    EXPECT_NE(std::string(e.what()).find("inconsistent initial values"), std::string::npos) << e.what();
  }
  try {
    const CaseConfig c = load_case(test::source_path("cases/report-pd.toml"));
    Hdf5Writer writer("/nonexistent-dir/x.h5", c);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_code(), kExitBadInput);
  }
}

}  // namespace
}  // namespace deltasim
