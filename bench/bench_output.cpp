// Benchmark: what the HDF5 output costs on report-pd (2001 samples), and what crash safety adds
// to it (a checkpoint after every full chunk, room reserved on disk, fsync before the rename).
// Compare the three in one run: the machine is shared and noisy.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include "deltasim/config/case_file.hpp"
#include "deltasim/output/hdf5_writer.hpp"
#include "deltasim/simulation/simulate.hpp"

namespace {

using namespace deltasim;

const std::string kCase = std::string(DELTASIM_SOURCE_DIR) + "/cases/report-pd.toml";

void no_file(benchmark::State& state) {
  const CaseConfig config = load_case(kCase);
  struct Null : SampleSink {
    void write(const Sample&) override {}
  } sink;
  for (auto _ : state) benchmark::DoNotOptimize(simulate(config, &sink));
}

void to_hdf5(benchmark::State& state, bool crash_safe) {
  const CaseConfig config = load_case(kCase);
  const std::string path = (std::filesystem::temp_directory_path() / "deltasim-bench-output.h5").string();
  long checkpoints = 0;
  for (auto _ : state) {
    Hdf5Writer writer(path, config, Hdf5Options{crash_safe});
    writer.finish(simulate(config, &writer));
    checkpoints = writer.checkpoints();
  }
  state.counters["checkpoints"] = static_cast<double>(checkpoints);
  state.counters["bytes"] = static_cast<double>(std::filesystem::file_size(path));
  std::filesystem::remove(path);
}

[[maybe_unused]] const bool registered = [] {
  benchmark::RegisterBenchmark("output/report_pd/no_file", no_file)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("output/report_pd/hdf5", [](benchmark::State& s) { to_hdf5(s, false); })
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("output/report_pd/hdf5_crash_safe", [](benchmark::State& s) { to_hdf5(s, true); })
      ->Unit(benchmark::kMillisecond);
  return true;
}();

}  // namespace
