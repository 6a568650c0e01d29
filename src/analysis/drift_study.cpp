#include "deltasim/analysis/drift_study.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "deltasim/simulation/simulate.hpp"

namespace deltasim {
namespace {

constexpr double kReferenceTighter = 1e-3;  // the reference's tolerances relative to the case's

/// Keeps what the comparison needs and forwards every sample to the group writer.
class DriftRecorder final : public SampleSink {
 public:
  explicit DriftRecorder(SampleSink* next) : next_(next) {}
  void write(const Sample& s) override {
    q.push_back(s.q);
    last = s;
    if (next_) next_->write(s);
  }
  std::vector<Vec6> q;
  Sample last;

 private:
  SampleSink* next_;
};

}  // namespace

std::vector<FormulationKind> parse_formulation_list(const std::string& list) {
  std::vector<FormulationKind> out;
  std::stringstream ss(list);
  for (std::string name; std::getline(ss, name, ',');) {
    const auto kind = value_of(kFormulationNames, name);
    if (!kind)
      throw std::invalid_argument(
          fmt::format("unknown formulation '{}' (valid: {})", name, name_list(kFormulationNames)));
    // One group per formulation in the file: a second 'index1' would collide with the first.
    if (std::find(out.begin(), out.end(), *kind) != out.end())
      throw std::invalid_argument(fmt::format("formulation '{}' is listed twice", name));
    out.push_back(*kind);
  }
  if (out.empty())
    for (const auto& n : kFormulationNames) out.push_back(n.value);
  return out;
}

FormulationKind drift_reference(const CaseConfig&) { return FormulationKind::minimal; }

CaseConfig reference_config(const CaseConfig& config) {
  CaseConfig c = config;
  SolverConfig& s = c.solver;
  const double factor = std::max(kReferenceTighter, 1e-13 / s.rtol);
  s.formulation = drift_reference(config);
  s.integrator = IntegratorKind::ida;  // the study compares formulations on one integrator
  s.rtol *= factor;
  s.atol_position = s.position_atol() * factor;
  s.atol_angle = s.angle_atol() * factor;
  s.atol_velocity = s.velocity_atol() * factor;
  s.atol_multiplier = s.multiplier_atol() * factor;
  s.atol_index2_multiplier = s.index2_multiplier_atol() * factor;
  return c;
}

std::vector<DriftRow> run_drift_study(const CaseConfig& config, std::vector<FormulationKind> formulations,
                                      const RunSinkFactory& sinks) {
  // The minimal formulation at the case's tolerance is always in the table, first.
  formulations.erase(std::remove(formulations.begin(), formulations.end(), FormulationKind::minimal),
                     formulations.end());
  formulations.insert(formulations.begin(), FormulationKind::minimal);

  // Accuracy is judged against the drift-free formulation run much tighter: at the case's own
  // tolerance minimal is not more accurate than the stabilised DAE forms (docs/drift.md).
  DriftRecorder reference_run(nullptr);
  const RunSummary ref = simulate(reference_config(config), &reference_run);
  if (!ref.complete)
    throw std::runtime_error(
        fmt::format("drift study: the {} reference run failed: {}", to_string(drift_reference(config)), ref.failure));
  const std::vector<Vec6>& reference = reference_run.q;

  std::vector<DriftRow> rows;
  for (FormulationKind kind : formulations) {
    CaseConfig c = config;
    c.solver.formulation = kind;
    c.solver.integrator = IntegratorKind::ida;
    std::unique_ptr<RunSink> sink = sinks ? sinks(kind, c) : nullptr;
    DriftRecorder recorder(sink.get());
    const RunSummary s = simulate(c, &recorder);
    if (sink) sink->finish(s);

    DriftRow row;
    static_cast<RunSummary&>(row) = s;
    row.formulation = kind;
    row.final_constraint = recorder.last.constraint.lpNorm<Eigen::Infinity>();
    row.final_constraint_velocity = recorder.last.constraint_velocity.lpNorm<Eigen::Infinity>();
    const std::size_t n = std::min(reference.size(), recorder.q.size());
    for (std::size_t k = 0; k < n; ++k) {
      const Vec6 dq = recorder.q[k] - reference[k];
      row.max_angle_deviation = std::max(row.max_angle_deviation, dq.tail<3>().lpNorm<Eigen::Infinity>());
      row.max_position_deviation = std::max(row.max_position_deviation, dq.head<3>().lpNorm<Eigen::Infinity>());
    }
    rows.push_back(row);
  }
  return rows;
}

std::string format_drift_table(const std::vector<DriftRow>& rows, FormulationKind reference) {
  std::string out = fmt::format("dphi, dp: deviation from the {} formulation at {:g} times the case's tolerances\n",
                                to_string(reference), kReferenceTighter);
  out += fmt::format("{:<11} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>6} {:>6} {:>5} {:>5} {:>8}\n", "formulation",
                     "max|g|", "end|g|", "max|Gv|", "end|Gv|", "max|dE|", "dphi", "dp", "steps", "res", "jac", "proj",
                     "wall");
  out += fmt::format("{:<11} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>6} {:>6} {:>5} {:>5} {:>8}\n", "", "[m^2]",
                     "[m^2]", "[m^2/s]", "[m^2/s]", "[J]", "[rad]", "[m]", "", "", "", "", "[ms]");
  for (const DriftRow& r : rows) {
    out += fmt::format(
        "{:<11} {:9.2e} {:9.2e} {:9.2e} {:9.2e} {:9.2e} {:9.2e} {:9.2e} {:>6} {:>6} {:>5} {:>5} {:8.2f}{}\n",
        to_string(r.formulation), r.max_constraint, r.final_constraint, r.max_constraint_velocity,
        r.final_constraint_velocity, r.max_energy_error, r.max_angle_deviation, r.max_position_deviation, r.stats.steps,
        r.stats.residual_evals, r.stats.jacobian_evals, r.projections, r.wall_seconds * 1e3,
        r.complete ? "" : "  INCOMPLETE: " + r.failure);
  }
  return out;
}

}  // namespace deltasim
