// Benchmark: design studies. Runs per second of a 64-point study of report-pd (metrics only, no
// run kept) on one and two threads, against the same 64 runs' solver work alone (pre-parsed cases
// into the metrics sink): what the study adds per run (parsing, scheduling, the study file); and
// those runs each on a fresh IDA (no SolverWorkspace): what reusing the last run's IDA memory
// saves.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "deltasim/config/case_file.hpp"
#include "deltasim/integrator/solver_workspace.hpp"
#include "deltasim/simulation/run_metrics.hpp"
#include "deltasim/study/design.hpp"
#include "deltasim/study/sweep.hpp"

namespace {

using namespace deltasim;

const std::string kCase = std::string(DELTASIM_SOURCE_DIR) + "/cases/report-pd.toml";
constexpr int kPoints = 64;  // a study of some size: its fixed cost (the file) is shared out

StudyDefinition study() {
  std::vector<double> alpha;
  for (int k = 0; k < kPoints; ++k) alpha.push_back(0.2 + 0.009 * k);
  return study_from_arguments(kCase, {fmt::format("model.alpha={}", fmt::join(alpha, ","))});
}

void sweep_threads(benchmark::State& state) {
  const StudyDefinition s = study();
  const std::string path = (std::filesystem::temp_directory_path() / "deltasim-bench-sweep.h5").string();
  SweepOptions options;
  options.threads = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(sweep_to_file(s, path, options));
  state.counters["runs_per_s"] =
      benchmark::Counter(kPoints * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  std::filesystem::remove(path);
}

void solver_only(benchmark::State& state, bool fresh_ida) {
  const StudyDefinition s = study();
  std::vector<CaseConfig> configs;
  for (const StudyPoint& p : expand_study(s)) configs.push_back(load_case(kCase, p.overrides));
  SolverWorkspace workspace;  // what a study's worker keeps
  for (auto _ : state)
    for (const CaseConfig& c : configs)
      benchmark::DoNotOptimize(metrics_of(simulate(c, nullptr, {}, nullptr, fresh_ida ? nullptr : &workspace)));
  state.counters["runs_per_s"] =
      benchmark::Counter(kPoints * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

[[maybe_unused]] const bool registered = [] {
  benchmark::RegisterBenchmark("sweep/report_pd/solver_only", solver_only, false)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark("sweep/report_pd/solver_only_fresh_ida", solver_only, true)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark("sweep/report_pd/threads", sweep_threads)
      ->Arg(1)
      ->Arg(2)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  return true;
}();

}  // namespace
