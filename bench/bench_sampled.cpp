// Benchmark: controllers sampled at servo rates, IDA against ARKODE (solver.integrator), on
// report-pd (torque PD loop, input.sample_rate) and on the default case (the drives' position
// loop, drive.position_loop.sample_rate), with the continuous runs for comparison. Solver-only
// real-time factor, the integrators' counters, steps per controller sample, and the phi error
// against the same control at rtol 1e-11 on the drift-free task-space ODE.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <string>
#include <vector>

#include "bench_support.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/integrator/solver_workspace.hpp"
#include "deltasim/simulation/simulate.hpp"

namespace {

using namespace deltasim;
using bench::PhiRecorder;

std::string case_path(const std::string& name) { return std::string(DELTASIM_SOURCE_DIR) + "/cases/" + name + ".toml"; }

void sampled(benchmark::State& state, const std::string& name, std::vector<std::string> control,
             const std::string& integrator, double rate) {
  PhiRecorder ref, run;
  std::vector<std::string> tight = control;
  tight.insert(tight.end(), {"solver.formulation=minimal", "solver.rtol=1e-11"});
  simulate(load_case(case_path(name), tight), &ref);
  std::vector<std::string> overrides = control;
  overrides.push_back("solver.integrator=" + integrator);
  const RunSummary checked = simulate(load_case(case_path(name), overrides), &run);
  double error = 0;
  for (std::size_t k = 0; k < run.phi.size() && k < ref.phi.size(); ++k)
    error = std::max(error, (run.phi[k] - ref.phi[k]).cwiseAbs().maxCoeff());
  CaseConfig config = load_case(case_path(name), overrides);
  config.output.interval = config.simulation.duration;  // two samples: time the solver only
  RunSummary r;
  deltasim::SolverWorkspace workspace;  // as a loop or a study keeps it: IDA set up once
  for (auto _ : state) {
    r = simulate(config, nullptr, {}, nullptr, &workspace);
    benchmark::DoNotOptimize(r);
  }
  bench::solver_counters(state, config.simulation.duration, r);
  state.counters["phi_err"] = error;
  if (rate > 0)
    state.counters["steps_per_sample"] = static_cast<double>(r.stats.steps) / (rate * config.simulation.duration);
  if (!checked.complete) state.SkipWithError(checked.failure.c_str());
}

[[maybe_unused]] const bool registered = [] {
  struct Case {
    std::string name, key;
  };
  for (const Case& c :
       {Case{"report_pd", "input.sample_rate"}, Case{"pick_and_place", "drive.position_loop.sample_rate"}}) {
    std::string file = c.name;
    std::replace(file.begin(), file.end(), '_', '-');
    for (double rate : {0.0, 1000.0, 8000.0})
      for (const char* integrator : {"ida", "arkode"}) {
        std::vector<std::string> control;
        if (rate > 0) control.push_back(c.key + "=" + std::to_string(static_cast<int>(rate)));
        const std::string label = rate > 0 ? std::to_string(static_cast<int>(rate / 1000)) + "kHz" : "continuous";
        benchmark::RegisterBenchmark(("sampled/" + c.name + "/" + label + "/" + integrator).c_str(),
                                     [=](benchmark::State& s) { sampled(s, file, control, integrator, rate); })
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
      }
    // ARKODE's other orders at each sampling rate: the candidates side by side.
    for (double rate : {1000.0, 8000.0})
      for (int order : {3, 4, 5}) {
        const std::string hz = std::to_string(static_cast<int>(rate));
        const std::vector<std::string> control = {c.key + "=" + hz, "solver.integrator=arkode",
                                                  "solver.arkode_order=" + std::to_string(order)};
        const std::string label =
            std::to_string(static_cast<int>(rate / 1000)) + "kHz/arkode_order" + std::to_string(order);
        benchmark::RegisterBenchmark(("sampled/" + c.name + "/" + label).c_str(),
                                     [=](benchmark::State& s) { sampled(s, file, control, "arkode", rate); })
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
      }
  }
  return true;
}();

}  // namespace
