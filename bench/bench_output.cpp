// Benchmark: what the HDF5 output costs on report-pd (2001 samples), and what crash safety adds
// to it (a checkpoint after every full chunk, room reserved on disk, fsync before the rename).
// Compare them in one run: the machine is shared and noisy. The two-sample variants are the same
// run with output.interval = duration (the first and the last sample only): against them, the
// crash-safe run's 2001 samples cost what sampling, diagnostics and the file add to the solve.
// hdf5_crash_safe_deflate is the crash-safe run with output.compression = "deflate" (shuffle and
// deflate level 1 on every time series); deflate_only is those filters alone on the same chunks.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <zlib.h>

#include "deltasim/config/case_file.hpp"
#include "deltasim/integrator/solver_workspace.hpp"
#include "deltasim/output/hdf5_writer.hpp"
#include "deltasim/simulation/sample_layout.hpp"
#include "deltasim/simulation/simulate.hpp"

namespace {

using namespace deltasim;

const std::string kCase = std::string(DELTASIM_SOURCE_DIR) + "/cases/report-pd.toml";

const std::vector<std::string> kTwoSamples{"output.interval=2"};
const std::vector<std::string> kDeflate{"output.compression=\"deflate\""};

void no_file(benchmark::State& state, const std::vector<std::string>& overrides) {
  const CaseConfig config = load_case(kCase, overrides);
  struct Null : SampleSink {
    void write(const Sample&) override {}
  } sink;
  RunSummary r;
  deltasim::SolverWorkspace workspace;  // as a loop or a study keeps it: IDA set up once
  for (auto _ : state) {
    r = simulate(config, &sink, {}, nullptr, &workspace);
    benchmark::DoNotOptimize(r);
  }
  state.counters["samples"] = static_cast<double>(r.samples);
}

void to_hdf5(benchmark::State& state, bool crash_safe, const std::vector<std::string>& overrides) {
  const CaseConfig config = load_case(kCase, overrides);
  const std::string path = (std::filesystem::temp_directory_path() / "deltasim-bench-output.h5").string();
  long checkpoints = 0, samples = 0;
  deltasim::SolverWorkspace workspace;  // as a loop or a study keeps it: IDA set up once
  for (auto _ : state) {
    Hdf5Writer writer(path, config, Hdf5Options{crash_safe});
    const RunSummary r = simulate(config, &writer, {}, nullptr, &workspace);
    writer.finish(r);
    checkpoints = writer.checkpoints();
    samples = r.samples;
  }
  state.counters["checkpoints"] = static_cast<double>(checkpoints);
  state.counters["samples"] = static_cast<double>(samples);
  state.counters["bytes"] = static_cast<double>(std::filesystem::file_size(path));
  std::filesystem::remove(path);
}

/// The chunks (1024 rows, zero-filled past the last sample) of every sample dataset of the run,
/// shuffled as HDF5's shuffle filter does (byte k of every element together).
struct Chunk {
  std::vector<unsigned char> bytes;
};

std::vector<Chunk> shuffled_chunks(const CaseConfig& config) {
  struct Keep : SampleSink {
    std::vector<Sample> samples;
    void write(const Sample& s) override { samples.push_back(s); }
  } run;
  simulate(config, &run);
  constexpr std::size_t kRows = 1024;
  std::vector<Chunk> chunks;
  for (const DatasetLayout& d : sample_layout()) {
    if (!sample_has(run.samples.front(), d)) continue;
    const std::size_t cols = d.columns.size(), size = d.path == "solver/order" ? sizeof(std::int32_t) : sizeof(double);
    std::vector<double> row(cols);
    for (std::size_t first = 0; first < run.samples.size(); first += kRows) {
      std::vector<unsigned char> raw(kRows * cols * size, 0);
      for (std::size_t r = 0; r < kRows && first + r < run.samples.size(); ++r) {
        sample_row(run.samples[first + r], d, row.data());
        for (std::size_t c = 0; c < cols; ++c) {
          unsigned char* at = raw.data() + (r * cols + c) * size;
          if (size == sizeof(double)) {
            std::memcpy(at, &row[c], size);
          } else {
            const auto v = static_cast<std::int32_t>(row[c]);
            std::memcpy(at, &v, size);
          }
        }
      }
      const std::size_t elements = kRows * cols;
      Chunk chunk{std::vector<unsigned char>(raw.size())};
      for (std::size_t e = 0; e < elements; ++e)
        for (std::size_t b = 0; b < size; ++b) chunk.bytes[b * elements + e] = raw[e * size + b];
      chunks.push_back(std::move(chunk));
    }
  }
  return chunks;
}

void deflate_only(benchmark::State& state) {
  const std::vector<Chunk> chunks = shuffled_chunks(load_case(kCase));
  std::vector<unsigned char> out;
  unsigned long compressed = 0;
  for (auto _ : state) {
    compressed = 0;
    for (const Chunk& c : chunks) {
      uLongf size = compressBound(c.bytes.size());
      out.resize(size);
      if (compress2(out.data(), &size, c.bytes.data(), c.bytes.size(), 1) != Z_OK)
        state.SkipWithError("compress2 failed");
      compressed += size;
    }
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["chunks"] = static_cast<double>(chunks.size());
  state.counters["compressed"] = static_cast<double>(compressed);
}

[[maybe_unused]] const bool registered = [] {
  benchmark::RegisterBenchmark("output/report_pd/no_file", [](benchmark::State& s) {
    no_file(s, {});
  })->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("output/report_pd/hdf5", [](benchmark::State& s) {
    to_hdf5(s, false, {});
  })->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("output/report_pd/hdf5_crash_safe", [](benchmark::State& s) {
    to_hdf5(s, true, {});
  })->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("output/report_pd/no_file_two_samples", [](benchmark::State& s) {
    no_file(s, kTwoSamples);
  })->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("output/report_pd/hdf5_crash_safe_two_samples", [](benchmark::State& s) {
    to_hdf5(s, true, kTwoSamples);
  })->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("output/report_pd/hdf5_crash_safe_deflate", [](benchmark::State& s) {
    to_hdf5(s, true, kDeflate);
  })->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("output/report_pd/deflate_only", deflate_only)->Unit(benchmark::kMillisecond);
  return true;
}();

}  // namespace
