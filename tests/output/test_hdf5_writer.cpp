// HDF5 output: a round trip of the samples through the file, the contract's datasets and
// attributes, failed runs marked incomplete with what was computed, and identical bytes for
// identical runs.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include <fcntl.h>
#include <fmt/format.h>
#include <hdf5.h>
#include <sys/stat.h>
#include <unistd.h>

#include "command_support.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/output/hdf5_writer.hpp"
#include "deltasim/output/recover.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

struct Recorder : SampleSink {
  SampleSink* next;
  std::vector<Sample> samples;
  explicit Recorder(SampleSink* n) : next(n) {}
  void write(const Sample& s) override {
    samples.push_back(s);
    next->write(s);
  }
};

std::vector<double> read_doubles(hid_t file, const char* name, std::vector<hsize_t>& dims) {
  const hid_t d = H5Dopen2(file, name, H5P_DEFAULT);
  EXPECT_GE(d, 0) << name;
  const hid_t s = H5Dget_space(d);
  dims.assign(static_cast<std::size_t>(H5Sget_simple_extent_ndims(s)), 0);
  H5Sget_simple_extent_dims(s, dims.data(), nullptr);
  hsize_t n = 1;
  for (hsize_t x : dims) n *= x;
  std::vector<double> out(n);
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data());
  H5Sclose(s);
  H5Dclose(d);
  return out;
}

using test::string_attribute;

RunSummary run_to(const std::string& path, const std::vector<std::string>& overrides,
                  std::vector<Sample>* samples = nullptr) {
  const CaseConfig c = load_case(test::source_path("cases/report-pd.toml"), overrides);
  Hdf5Writer writer(path, c);
  Recorder rec(&writer);
  const RunSummary r = simulate(c, &rec);
  writer.finish(r);
  if (samples) *samples = rec.samples;
  return r;
}

TEST(Hdf5Writer, RoundTripsEverySample) {
  const std::string path = testing::TempDir() + "/roundtrip.h5";
  std::vector<Sample> samples;
  const RunSummary r = run_to(path, {"simulation.duration=2.5", "output.interval=0.001"}, &samples);  // > 2 chunks
  ASSERT_TRUE(r.complete);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  std::vector<hsize_t> dims;
  const auto time = read_doubles(f, "/time", dims);
  ASSERT_EQ(dims, (std::vector<hsize_t>{samples.size()}));
  const auto q = read_doubles(f, "/state/q", dims);
  ASSERT_EQ(dims, (std::vector<hsize_t>{samples.size(), 6}));
  const auto lambda = read_doubles(f, "/state/lambda", dims);
  const auto tau = read_doubles(f, "/input/tau", dims);
  const auto g = read_doubles(f, "/diagnostics/constraint", dims);
  const auto energy = read_doubles(f, "/diagnostics/energy", dims);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    EXPECT_EQ(time[k], samples[k].t);
    for (int j = 0; j < 6; ++j) EXPECT_EQ(q[6 * k + j], samples[k].q[j]);
    for (int j = 0; j < 3; ++j) {
      EXPECT_EQ(lambda[3 * k + j], samples[k].lambda[j]);
      EXPECT_EQ(tau[3 * k + j], samples[k].tau[j]);
      EXPECT_EQ(g[3 * k + j], samples[k].constraint[j]);
    }
    EXPECT_EQ(energy[k], samples[k].energy);
  }
  for (const char* name : {"/state/v", "/diagnostics/constraint_velocity", "/solver/order", "/solver/step_size"})
    EXPECT_GT(H5Lexists(f, name, H5P_DEFAULT), 0) << name;
  EXPECT_EQ(string_attribute(f, "status"), "complete");
  EXPECT_EQ(string_attribute(f, "variant"), "lumped");
  EXPECT_NE(string_attribute(f, "case_text").find("report-pd"), std::string::npos);
  const hid_t q_set = H5Dopen2(f, "/state/q", H5P_DEFAULT);
  EXPECT_GT(H5Aexists(q_set, "units"), 0);
  EXPECT_GT(H5Aexists(q_set, "columns"), 0);
  const hid_t plist = H5Dget_create_plist(q_set);
  EXPECT_EQ(H5Pget_layout(plist), H5D_CHUNKED);
  EXPECT_EQ(H5Pget_nfilters(plist), 0) << "output.compression is none by default";
  EXPECT_EQ(string_attribute(f, "output_compression"), "none");
  H5Pclose(plist);
  H5Dclose(q_set);
  H5Fclose(f);
}

TEST(Hdf5Writer, DriveRunsAddCurrentsVoltagesReferenceAndEvents) {
  const std::string path = testing::TempDir() + "/drives.h5";
  const CaseConfig c = load_case(test::source_path("cases/pick-and-place.toml"),
                                 {"drive.current_loop.current_limit=7", "output.interval=0.01"});
  Hdf5Writer writer(path, c);
  Recorder rec(&writer);
  const RunSummary r = simulate(c, &rec);
  writer.finish(r);
  ASSERT_TRUE(r.complete) << r.failure;
  ASSERT_FALSE(r.events.empty());
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  std::vector<hsize_t> dims;
  const std::size_t n = rec.samples.size();
  const std::vector<double> current = read_doubles(f, "/drive/current", dims);
  EXPECT_EQ(dims, (std::vector<hsize_t>{n, 3}));
  const std::vector<double> voltage = read_doubles(f, "/drive/voltage", dims);
  EXPECT_EQ(dims, (std::vector<hsize_t>{n, 3}));
  const std::vector<double> reference = read_doubles(f, "/reference/q", dims);
  EXPECT_EQ(dims, (std::vector<hsize_t>{n, 6}));
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t j = 0; j < 3; ++j) {
      EXPECT_EQ(current[3 * k + j], rec.samples[k].current[static_cast<Eigen::Index>(j)]);
      EXPECT_EQ(voltage[3 * k + j], rec.samples[k].voltage[static_cast<Eigen::Index>(j)]);
    }
    EXPECT_EQ(reference[6 * k + 5], rec.samples[k].reference[5]);
  }
  const std::vector<double> events = read_doubles(f, "/drive/events", dims);
  ASSERT_EQ(dims, (std::vector<hsize_t>{r.events.size(), 5}));
  for (std::size_t k = 0; k < r.events.size(); ++k) {
    EXPECT_EQ(events[5 * k], r.events[k].t);
    EXPECT_EQ(events[5 * k + 1], r.events[k].motor + 1.0);
    EXPECT_EQ(events[5 * k + 2], 1.0);  // the current limit
    EXPECT_EQ(events[5 * k + 4], r.events[k].engaged ? 1.0 : 0.0);
  }
  H5Fclose(f);
}

/// A /drive attribute: its rank (0 for a scalar) and values.
std::pair<int, std::vector<double>> drive_attribute(hid_t file, const char* name) {
  const hid_t g = H5Gopen2(file, "/drive", H5P_DEFAULT);
  const hid_t a = H5Aopen(g, name, H5P_DEFAULT);
  EXPECT_GE(a, 0) << name;
  const hid_t space = H5Aget_space(a);
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<double> values(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  H5Aread(a, H5T_NATIVE_DOUBLE, values.data());
  H5Sclose(space);
  H5Aclose(a);
  H5Gclose(g);
  return {rank, values};
}

TEST(Hdf5Writer, DriveDataIsOneNumberWhereTheArmsAgreeAndThreeWhereTheyDiffer) {
  const std::string path = testing::TempDir() + "/per-arm.h5";
  const CaseConfig c = load_case(
      test::source_path("cases/pick-and-place.toml"),
      {"simulation.duration=0.01", "drive.motor.resistance=[0.35, 0.7, 0.35]", "drive.gearbox.ratio=[40, 40, 40]"});
  Hdf5Writer writer(path, c);
  writer.finish(simulate(c, &writer));
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  using Attribute = std::pair<int, std::vector<double>>;
  const double wc = c.drive.current_loop.bandwidth;
  EXPECT_EQ(drive_attribute(f, "motor.resistance"), (Attribute{1, {0.35, 0.7, 0.35}}));
  EXPECT_EQ(drive_attribute(f, "current_loop.ki"), (Attribute{1, {0.35 * wc, 0.7 * wc, 0.35 * wc}}));  // follows R
  EXPECT_EQ(drive_attribute(f, "gearbox.ratio"), (Attribute{0, {40.0}}));        // three alike: one number
  EXPECT_EQ(drive_attribute(f, "motor.inductance"), (Attribute{0, {0.35e-3}}));  // the default on every arm
  EXPECT_EQ(drive_attribute(f, "current_loop.kp"), (Attribute{0, {0.35e-3 * wc}}));
  H5Fclose(f);
}

TEST(Hdf5Writer, FailedRunKeepsItsSamplesAndIsMarkedIncomplete) {
  const std::string path = testing::TempDir() + "/failed.h5";
  std::vector<Sample> samples;
  const RunSummary r = run_to(path, {"solver.max_steps=300"}, &samples);
  ASSERT_FALSE(r.complete);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  std::vector<hsize_t> dims;
  read_doubles(f, "/time", dims);
  EXPECT_EQ(dims[0], samples.size());
  EXPECT_GT(samples.size(), 10u);
  EXPECT_EQ(string_attribute(f, "status"), "incomplete");
  EXPECT_NE(string_attribute(f, "failure").find("max_steps"), std::string::npos);
  H5Fclose(f);
}

TEST(Hdf5Writer, AbandonedWriterLeavesAnIncompleteFile) {
  const std::string path = testing::TempDir() + "/abandoned.h5";
  std::filesystem::remove(path);
  {
    const CaseConfig c = load_case(test::source_path("cases/report-pd.toml"));
    Hdf5Writer writer(path, c);
    Sample s;
    s.q.setZero();
    s.v.setZero();
    s.lambda.setZero();
    s.tau.setZero();
    s.constraint.setZero();
    s.constraint_velocity.setZero();
    writer.write(s);
  }  // no finish(): as if the run died; the target is not replaced, the .partial keeps the sample
  EXPECT_FALSE(std::filesystem::exists(path));
  const hid_t f = H5Fopen((path + ".partial").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(string_attribute(f, "status"), "incomplete");
  std::vector<hsize_t> dims;
  read_doubles(f, "/time", dims);
  EXPECT_EQ(dims[0], 1u);
  H5Fclose(f);
}

std::vector<char> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}

TEST(Hdf5Writer, IdenticalRunsGiveIdenticalBytes) {
  for (const char* compression : {"none", "deflate"}) {
    SCOPED_TRACE(compression);
    const std::string a = testing::TempDir() + "/same_a.h5", b = testing::TempDir() + "/same_b.h5";
    // 1501 samples: a full chunk of 1024 rows and a last one written part-filled.
    const std::vector<std::string> overrides{"simulation.duration=1.5",
                                             fmt::format("output.compression={}", compression)};
    run_to(a, overrides);
    run_to(b, overrides);
    const auto x = file_bytes(a), y = file_bytes(b);
    EXPECT_GT(x.size(), 1000u);
    EXPECT_TRUE(x == y) << "run files differ";
  }
}

TEST(Hdf5Writer, AnUncompressedChunkIsWrittenWholeWithZerosPastTheLastSample) {
  const std::string path = testing::TempDir() + "/chunks.h5";
  run_to(path, {"simulation.duration=1.5"});  // 1501 samples: chunks of 1024 rows, the second holds 477
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  std::vector<hsize_t> dims;
  const std::vector<double> q = read_doubles(f, "/state/q", dims);
  ASSERT_EQ(dims[0], 1501u);
  const hid_t set = H5Dopen2(f, "/state/q", H5P_DEFAULT);
  const std::array<hsize_t, 2> offset{1024, 0};
  hsize_t bytes = 0;
  ASSERT_GE(H5Dget_chunk_storage_size(set, offset.data(), &bytes), 0);
  ASSERT_EQ(bytes, 1024u * 6 * sizeof(double));  // the whole chunk, unfiltered
  std::vector<double> chunk(1024 * 6, -1.0);
  std::uint32_t filters = 0;
  ASSERT_GE(H5Dread_chunk(set, H5P_DEFAULT, offset.data(), &filters, chunk.data()), 0);
  for (std::size_t k = 0; k < 477 * 6; ++k) ASSERT_EQ(chunk[k], q[1024 * 6 + k]) << k;
  for (std::size_t k = 477 * 6; k < chunk.size(); ++k) ASSERT_EQ(chunk[k], 0.0) << "row " << k / 6 << " past the run";
  H5Dclose(set);
  H5Fclose(f);
}

TEST(Hdf5Writer, DeflateShrinksTheFileAndKeepsEveryValue) {
  const std::string plain = testing::TempDir() + "/plain.h5", packed = testing::TempDir() + "/packed.h5";
  run_to(plain, {"simulation.duration=0.5"});
  run_to(packed, {"simulation.duration=0.5", "output.compression=deflate"});
  EXPECT_LT(file_bytes(packed).size(), file_bytes(plain).size());
  const hid_t p = H5Fopen(plain.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT),
              d = H5Fopen(packed.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(p, 0);
  ASSERT_GE(d, 0);
  EXPECT_EQ(string_attribute(d, "output_compression"), "deflate");
  for (const char* name :
       {"/time", "/state/q", "/state/v", "/state/lambda", "/input/tau", "/diagnostics/energy", "/solver/step_size"}) {
    std::vector<hsize_t> dims_p, dims_d;
    EXPECT_EQ(read_doubles(p, name, dims_p), read_doubles(d, name, dims_d)) << name;  // to the bit
    EXPECT_EQ(dims_p, dims_d) << name;
    const hid_t set = H5Dopen2(d, name, H5P_DEFAULT);
    const hid_t plist = H5Dget_create_plist(set);
    ASSERT_EQ(H5Pget_nfilters(plist), 2) << name;
    auto filter = [&](unsigned k) {
      unsigned flags = 0, config = 0, values[4] = {};
      std::size_t n = 4;
      return H5Pget_filter2(plist, k, &flags, &n, values, 0, nullptr, &config);
    };
    EXPECT_EQ(filter(0), H5Z_FILTER_SHUFFLE);
    EXPECT_EQ(filter(1), H5Z_FILTER_DEFLATE);
    H5Pclose(plist);
    H5Dclose(set);
  }
  H5Fclose(p);
  H5Fclose(d);
}

TEST(Hdf5Writer, ACheckpointLeavesTheJournalEmptyWithItsRoomTaken) {
  // The commit empties the journal; the room on disk for the next interval's records is taken
  // after it (a truncation would free room taken before), so that a full disk shows at the
  // checkpoint and not inside HDF5's next flush.
  const std::string path = testing::TempDir() + "/journal-room.h5";
  {  // where the file system cannot take room ahead (no fallocate), there is nothing to check
    const std::string probe = testing::TempDir() + "/journal-room.probe";
    const int fd = ::open(probe.c_str(), O_CREAT | O_TRUNC | O_WRONLY, 0600);
    ASSERT_GE(fd, 0);
    const bool can = ::fallocate(fd, FALLOC_FL_KEEP_SIZE, 0, 4096) == 0;
    ::close(fd);
    std::filesystem::remove(probe);
    if (!can) GTEST_SKIP() << "fallocate is not supported in " << testing::TempDir();
  }
  Hdf5File file(path);
  file.write_table("extra/values", std::vector<double>(1000, 1.0), 1000, 1, {"t"}, {"s"});
  file.checkpoint(1 << 16);
  struct stat st {};
  ASSERT_EQ(::stat(journal_file(path + ".partial").c_str(), &st), 0);
  EXPECT_EQ(st.st_size, 0);
  EXPECT_GE(static_cast<long long>(st.st_blocks) * 512, 128 << 10) << "the journal's room was not kept";
}

TEST(Hdf5Writer, UnwritablePathIsAnOutputError) {
  const CaseConfig c = load_case(test::source_path("cases/report-pd.toml"));
  EXPECT_THROW(Hdf5Writer("/nonexistent-dir/x.h5", c), OutputError);
}

}  // namespace
}  // namespace deltasim
