// docs/validation.md's numbers: deltasim on Andrews' squeezer against the Test Set for IVP
// Solvers' reference solution at t = 0.03, across tolerances and formulations, and the drift
// study on it. Prints Markdown; scripts/validation-figures writes it into the page.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <fmt/format.h>

#include "deltasim/analysis/system_drift_study.hpp"
#include "deltasim/model/andrews.hpp"
#include "deltasim/simulation/simulate_system.hpp"

namespace {

using namespace deltasim;

/// The test set's significant correct digits of the mixed error: -log10(|y - ref| / (1 + |ref|)).
double digits(double y, double reference) {
  const double e = std::abs(y - reference) / (1 + std::abs(reference));
  return e > 0 ? -std::log10(e) : 17.0;
}

struct Accuracy {
  double q = 99, v = 99, a = 99, lambda = 99;
  std::array<double, 7> per_q{};
};

Accuracy accuracy(const SystemRun& run) {
  const auto& ref = andrews_reference_solution();
  const Eigen::Index last = run.q.rows() - 1;
  Accuracy acc;
  for (int k = 0; k < 7; ++k) {
    acc.per_q[k] = digits(run.q(last, k), ref[k]);
    acc.q = std::min(acc.q, acc.per_q[k]);
    acc.v = std::min(acc.v, digits(run.v(last, k), ref[7 + k]));
    acc.a = std::min(acc.a, digits(run.a(last, k), ref[14 + k]));
  }
  for (int k = 0; k < 6; ++k) acc.lambda = std::min(acc.lambda, digits(run.lambda(last, k), ref[21 + k]));
  return acc;
}

SolverConfig solver(FormulationKind kind, double rtol) {
  SolverConfig s;
  s.formulation = kind;
  s.rtol = rtol;
  s.atol_index2_multiplier = 1e-2;  // as cases/andrews.toml (ggl's index-2 multipliers)
  return s;
}

}  // namespace

int main() {
  const AndrewsSqueezer system;
  const double duration = 0.03, interval = 1e-3;
  std::printf("### Accuracy at t = 0.03 against the reference, by tolerance (index1)\n\n");
  std::printf(
      "Digits are the test set's mixed-error significant digits, -log10(|y - y_ref| / (1 + |y_ref|)),\n"
      "the smallest over the components of each group (7 angles, 7 rates, 7 accelerations, 6 multipliers).\n"
      "Absolute tolerances follow rtol (the multipliers' 0.1 rtol, out of the error test).\n\n");
  std::printf("| rtol | steps | residual evals | Jacobian evals | digits q | digits v | digits a | digits lambda |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const double rtol : {1e-4, 1e-6, 1e-8, 1e-10, 1e-12}) {
    const SystemRun run = simulate_system(system, solver(FormulationKind::index1, rtol), duration, interval);
    if (!run.complete) {
      std::printf("| %g | stopped at t = %.6g s: %s | | | | | | |\n", rtol, run.t_end, run.failure.c_str());
      continue;
    }
    const Accuracy acc = accuracy(run);
    std::printf("| %g | %ld | %ld | %ld | %.1f | %.1f | %.1f | %.1f |\n", rtol, run.stats.steps,
                run.stats.residual_evals, run.stats.jacobian_evals, acc.q, acc.v, acc.a, acc.lambda);
  }

  std::printf(
      "\n### Each angle at rtol = 1e-10 (index1)\n\n| component | deltasim | reference | digits "
      "|\n|---|---|---|---|\n");
  {
    const SystemRun run = simulate_system(system, solver(FormulationKind::index1, 1e-10), duration, interval);
    const Accuracy acc = accuracy(run);
    const Eigen::Index last = run.q.rows() - 1;
    for (int k = 0; k < 7; ++k)
      std::printf("| %s | %.15e | %.15e | %.1f |\n", system.coordinate_name(k).c_str(), run.q(last, k),
                  andrews_reference_solution()[k], acc.per_q[k]);
  }

  std::printf("\n### By formulation at rtol = 1e-8\n\n");
  std::printf("| formulation | steps | residual evals | Jacobian evals | projections | digits q | digits v |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (const FormulationKind kind :
       {FormulationKind::index1, FormulationKind::baumgarte, FormulationKind::projection, FormulationKind::ggl}) {
    const SystemRun run = simulate_system(system, solver(kind, 1e-8), duration, interval);
    const Accuracy acc = accuracy(run);
    std::printf("| %s | %ld | %ld | %ld | %ld | %.1f | %.1f |\n", to_string(kind), run.stats.steps,
                run.stats.residual_evals, run.stats.jacobian_evals, run.projections, acc.q, acc.v);
  }

  std::printf("\n### Drift study (`deltasim drift cases/andrews.toml`, rtol = 1e-8)\n\n");
  std::printf(
      "`minimal` is the Delta's task-space ODE and has no counterpart here; the other four run.\n\n```\n%s```\n",
      format_system_drift_table(
          system, run_system_drift_study(system, solver(FormulationKind::index1, 1e-8), duration, 1e-4, {}))
          .c_str());
  return 0;
}
