#pragma once
// Shared by the benchmarks: recording phi for accuracy, and IDA's counters as benchmark counters.
#include <benchmark/benchmark.h>

#include <vector>

#include "deltasim/simulation/simulate.hpp"

namespace deltasim::bench {

struct PhiRecorder : SampleSink {
  std::vector<Vec3> phi;
  void write(const Sample& s) override { phi.push_back(s.q.tail<3>()); }
};

/// Real-time factor (simulated seconds per wall second: a rate counter is per wall second only
/// where the benchmark is registered with UseRealTime(), which the solver benchmarks are) and
/// IDA's counters of the last run.
inline void solver_counters(benchmark::State& state, double duration, const RunSummary& r) {
  state.counters["rtf"] =
      benchmark::Counter(duration * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["steps"] = static_cast<double>(r.stats.steps);
  state.counters["res_evals"] = static_cast<double>(r.stats.residual_evals);
  state.counters["jac_evals"] = static_cast<double>(r.stats.jacobian_evals);
  state.counters["err_test_fails"] = static_cast<double>(r.stats.error_test_fails);
  if (r.stats.root_evals > 0) {
    state.counters["root_evals"] = static_cast<double>(r.stats.root_evals);
    state.counters["events"] = static_cast<double>(r.events.size());
  }
}

}  // namespace deltasim::bench
