// Benchmark: the default case, pick-and-place with the drives in the loop (electrical time
// constant 1 ms, current loop 3000 rad/s). Solver-only real-time factor with IDA's counters and
// the switching events, continuous against sampled position control, and the accuracy reached
// (max error in phi against the same variant at rtol 1e-9).
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "bench_support.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/integrator/solver_workspace.hpp"
#include "deltasim/simulation/simulate.hpp"

namespace {

using namespace deltasim;

const std::string kCase = std::string(DELTASIM_SOURCE_DIR) + "/cases/pick-and-place.toml";

using bench::PhiRecorder;

/// The same variant at rtol 1e-9: what the accuracy is measured against.
PhiRecorder reference(std::vector<std::string> overrides) {
  std::erase_if(overrides, [](const std::string& o) { return o.starts_with("solver.rtol="); });
  overrides.push_back("solver.rtol=1e-9");
  PhiRecorder r;
  simulate(load_case(kCase, overrides), &r);
  return r;
}

void pick_and_place(benchmark::State& state, std::vector<std::string> overrides) {
  PhiRecorder run;
  const RunSummary checked = simulate(load_case(kCase, overrides), &run);
  const PhiRecorder ref = reference(overrides);
  double error = 0;
  for (std::size_t k = 0; k < run.phi.size() && k < ref.phi.size(); ++k)
    error = std::max(error, (run.phi[k] - ref.phi[k]).cwiseAbs().maxCoeff());
  overrides.push_back("output.interval=1.2");  // two samples: time the solver only
  const CaseConfig config = load_case(kCase, overrides);
  RunSummary r;
  deltasim::SolverWorkspace workspace;  // as a loop or a study keeps it: IDA set up once
  for (auto _ : state) {
    r = simulate(config, nullptr, {}, nullptr, &workspace);
    benchmark::DoNotOptimize(r);
  }
  bench::solver_counters(state, config.simulation.duration, r);
  state.counters["phi_err"] = error;
  state.counters["track_err"] = checked.max_tracking_error;
  if (!checked.complete) state.SkipWithError(checked.failure.c_str());
}

[[maybe_unused]] const bool registered = [] {
  const std::vector<std::pair<std::string, std::vector<std::string>>> variants = {
      {"default", {}},
      {"sample_rate=1000", {"drive.position_loop.sample_rate=1000"}},
      {"rtol=1e-6", {"solver.rtol=1e-6"}},
      {"rtol=1e-7", {"solver.rtol=1e-7"}},
      {"profile=double_s", {"trajectory.profile=double_s"}},
      {"formulation=index1", {"solver.formulation=index1"}},
      {"current_limit=8", {"drive.current_loop.current_limit=8"}},
      {"dense", {"solver.linear_solver=dense"}},
      // The drives' smooth switches (Coulomb friction's tanh, the gear efficiency's change-over
      // at zero power) taken out one at a time and together: what they cost the solver.
      {"coulomb=0", {"drive.gearbox.coulomb=0"}},
      {"efficiency=1", {"drive.gearbox.efficiency=1"}},
      {"coulomb=0,efficiency=1", {"drive.gearbox.coulomb=0", "drive.gearbox.efficiency=1"}},
      // A wider change-over of the gear's efficiency: the user's trade of a less sharp gear loss
      // for speed; and IDA's order capped at 4 (fewer Jacobians, more steps).
      {"power_smoothing=10", {"drive.gearbox.power_smoothing=10"}},
      {"max_order=4", {"solver.max_order=4"}},
      // The windings' thermal states in the DAE (six more states, R(T_w) in the loop).
      {"thermal", {"drive.thermal=true"}},
  };
  for (const auto& [name, overrides] : variants)
    benchmark::RegisterBenchmark(("pick_and_place/" + name).c_str(),
                                 [o = overrides](benchmark::State& s) { pick_and_place(s, o); })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  return true;
}();

}  // namespace
