// Benchmark: report-pd at several tolerances with KLU and dense. Reports the solver-only
// real-time factor (simulated seconds per wall second, two output samples so only the solver is
// timed), IDA's counters, and the accuracy reached: the max error in phi against a tight
// reference run (rtol 1e-12, multipliers out of the error test). Compare ratios within one run.
#include <benchmark/benchmark.h>

#include <map>
#include <string>
#include <vector>

#include "bench_support.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/integrator/solver_workspace.hpp"
#include "deltasim/simulation/simulate.hpp"

namespace {

using namespace deltasim;

const std::string kCase = std::string(DELTASIM_SOURCE_DIR) + "/cases/report-pd.toml";

using bench::PhiRecorder;
using bench::solver_counters;

const PhiRecorder& reference() {
  static const PhiRecorder ref = [] {
    PhiRecorder r;
    simulate(load_case(kCase, {"solver.rtol=1e-12"}), &r);
    return r;
  }();
  return ref;
}

double phi_error(const std::vector<std::string>& overrides) {
  PhiRecorder run;
  simulate(load_case(kCase, overrides), &run);
  double e = 0;
  for (std::size_t k = 0; k < run.phi.size(); ++k)
    e = std::max(e, (run.phi[k] - reference().phi[k]).cwiseAbs().maxCoeff());
  return e;
}

void report_pd(benchmark::State& state, const std::string& rtol, const std::string& solver) {
  const std::vector<std::string> overrides{"solver.rtol=" + rtol, "solver.linear_solver=" + solver};
  std::vector<std::string> solver_only = overrides;
  solver_only.push_back("output.interval=2");
  const CaseConfig config = load_case(kCase, solver_only);
  RunSummary r;
  deltasim::SolverWorkspace workspace;  // as a loop or a study keeps it: IDA set up once
  for (auto _ : state) {
    r = simulate(config, nullptr, {}, nullptr, &workspace);
    benchmark::DoNotOptimize(r);
  }
  solver_counters(state, config.simulation.duration, r);
  state.counters["phi_err"] = phi_error(overrides);
}

void full_run_with_output(benchmark::State& state) {
  // Everything but the HDF5 file: 2001 samples with their diagnostics.
  const CaseConfig config = load_case(kCase);
  struct Null : SampleSink {
    void write(const Sample&) override {}
  } sink;
  deltasim::SolverWorkspace workspace;  // as a loop or a study keeps it: IDA set up once
  for (auto _ : state) benchmark::DoNotOptimize(simulate(config, &sink, {}, nullptr, &workspace));
}

void report_pd_formulation(benchmark::State& state, const std::string& formulation) {
  const std::vector<std::string> overrides{"solver.formulation=" + formulation};
  std::vector<std::string> solver_only = overrides;
  solver_only.push_back("output.interval=2");
  const CaseConfig config = load_case(kCase, solver_only);
  RunSummary r;
  deltasim::SolverWorkspace workspace;  // as a loop or a study keeps it: IDA set up once
  for (auto _ : state) r = simulate(config, nullptr, {}, nullptr, &workspace);
  solver_counters(state, config.simulation.duration, r);
  state.counters["phi_err"] = phi_error(overrides);
}

void report_pd_sampled(benchmark::State& state, const std::string& rate) {
  const CaseConfig config = load_case(kCase, {"input.sample_rate=" + rate, "output.interval=2"});
  RunSummary r;
  deltasim::SolverWorkspace workspace;  // as a loop or a study keeps it: IDA set up once
  for (auto _ : state) r = simulate(config, nullptr, {}, nullptr, &workspace);
  solver_counters(state, config.simulation.duration, r);
}

[[maybe_unused]] const bool registered = [] {
  for (const char* rtol : {"1e-6", "1e-8", "3e-9", "1e-9", "4e-10", "1e-10"})
    for (const char* solver : {"klu", "dense"})
      benchmark::RegisterBenchmark(
          (std::string("report_pd/rtol=") + rtol + "/" + solver).c_str(),
          [rtol = std::string(rtol), solver = std::string(solver)](benchmark::State& s) { report_pd(s, rtol, solver); })
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
  benchmark::RegisterBenchmark("report_pd/default/with_2001_samples", full_run_with_output)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  for (const char* rate : {"0", "1000"})
    benchmark::RegisterBenchmark((std::string("report_pd/sample_rate=") + rate).c_str(),
                                 [rate = std::string(rate)](benchmark::State& s) { report_pd_sampled(s, rate); })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  for (const char* f : {"index1", "baumgarte", "ggl", "minimal", "projection"})
    benchmark::RegisterBenchmark((std::string("report_pd/formulation=") + f).c_str(),
                                 [f = std::string(f)](benchmark::State& s) { report_pd_formulation(s, f); })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
