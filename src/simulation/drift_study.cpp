#include "deltasim/simulation/drift_study.hpp"

#include <algorithm>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <hdf5.h>

#include "deltasim/output/hdf5_writer.hpp"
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

/// One row of /drift_table (an HDF5 compound type).
struct TableRecord {
  char formulation[16];
  int complete;
  double max_abs_constraint, final_abs_constraint, max_abs_constraint_velocity, final_abs_constraint_velocity;
  double max_energy_error, max_angle_deviation, max_position_deviation;
  long long steps, residual_evals, jacobian_evals, projections;
  double wall_seconds;
};

void write_table(Hdf5File& file, const std::vector<DriftRow>& rows) {
  std::vector<TableRecord> records;
  for (const DriftRow& r : rows) {
    TableRecord t{};
    std::strncpy(t.formulation, to_string(r.formulation), sizeof t.formulation - 1);
    t.complete = r.complete;
    t.max_abs_constraint = r.max_constraint;
    t.final_abs_constraint = r.final_constraint;
    t.max_abs_constraint_velocity = r.max_constraint_velocity;
    t.final_abs_constraint_velocity = r.final_constraint_velocity;
    t.max_energy_error = r.max_energy_error;
    t.max_angle_deviation = r.max_angle_deviation;
    t.max_position_deviation = r.max_position_deviation;
    t.steps = r.stats.steps;
    t.residual_evals = r.stats.residual_evals;
    t.jacobian_evals = r.stats.jacobian_evals;
    t.projections = r.projections;
    t.wall_seconds = r.wall_seconds;
    records.push_back(t);
  }
  const hid_t name_type = H5Tcopy(H5T_C_S1);
  H5Tset_size(name_type, sizeof(TableRecord::formulation));
  const hid_t type = H5Tcreate(H5T_COMPOUND, sizeof(TableRecord));
  H5Tinsert(type, "formulation", HOFFSET(TableRecord, formulation), name_type);
  H5Tinsert(type, "complete", HOFFSET(TableRecord, complete), H5T_NATIVE_INT);
#define DELTASIM_FIELD(name, h5type) H5Tinsert(type, #name, HOFFSET(TableRecord, name), h5type)
  DELTASIM_FIELD(max_abs_constraint, H5T_NATIVE_DOUBLE);
  DELTASIM_FIELD(final_abs_constraint, H5T_NATIVE_DOUBLE);
  DELTASIM_FIELD(max_abs_constraint_velocity, H5T_NATIVE_DOUBLE);
  DELTASIM_FIELD(final_abs_constraint_velocity, H5T_NATIVE_DOUBLE);
  DELTASIM_FIELD(max_energy_error, H5T_NATIVE_DOUBLE);
  DELTASIM_FIELD(max_angle_deviation, H5T_NATIVE_DOUBLE);
  DELTASIM_FIELD(max_position_deviation, H5T_NATIVE_DOUBLE);
  DELTASIM_FIELD(steps, H5T_NATIVE_LLONG);
  DELTASIM_FIELD(residual_evals, H5T_NATIVE_LLONG);
  DELTASIM_FIELD(jacobian_evals, H5T_NATIVE_LLONG);
  DELTASIM_FIELD(projections, H5T_NATIVE_LLONG);
  DELTASIM_FIELD(wall_seconds, H5T_NATIVE_DOUBLE);
#undef DELTASIM_FIELD
  const hsize_t n = records.size();
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const hid_t plist = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_obj_track_times(plist, false);
  const hid_t set = H5Dcreate2(static_cast<hid_t>(file.id()), "drift_table", type, space, H5P_DEFAULT, plist, H5P_DEFAULT);
  const herr_t status = set < 0 ? -1 : H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, records.data());
  if (set >= 0) H5Dclose(set);
  H5Pclose(plist);
  H5Sclose(space);
  H5Tclose(type);
  H5Tclose(name_type);
  if (status < 0) throw OutputError("HDF5: writing /drift_table failed");
}

}  // namespace

std::vector<FormulationKind> parse_formulation_list(const std::string& list) {
  static const std::vector<FormulationKind> all = {FormulationKind::index1, FormulationKind::baumgarte,
                                                   FormulationKind::ggl, FormulationKind::minimal,
                                                   FormulationKind::projection};
  std::vector<FormulationKind> out;
  std::stringstream ss(list);
  for (std::string name; std::getline(ss, name, ',');) {
    const auto it = std::find_if(all.begin(), all.end(), [&](FormulationKind k) { return name == to_string(k); });
    if (it == all.end())
      throw std::invalid_argument(fmt::format(
          "unknown formulation '{}' (valid: index1, baumgarte, ggl, minimal, projection)", name));
    out.push_back(*it);
  }
  return out.empty() ? all : out;
}

FormulationKind drift_reference(const CaseConfig& config) {
  return config.drive.mode == DriveMode::none ? FormulationKind::minimal : FormulationKind::baumgarte;
}

CaseConfig reference_config(const CaseConfig& config) {
  CaseConfig c = config;
  SolverConfig& s = c.solver;
  const double factor = std::max(kReferenceTighter, 1e-13 / s.rtol);
  s.formulation = drift_reference(config);
  s.rtol *= factor;
  s.atol_position = s.position_atol() * factor;
  s.atol_angle = s.angle_atol() * factor;
  s.atol_velocity = s.velocity_atol() * factor;
  s.atol_multiplier = s.multiplier_atol() * factor;
  s.atol_index2_multiplier = s.index2_multiplier_atol() * factor;
  return c;
}

std::vector<DriftRow> run_drift_study(const CaseConfig& config, std::vector<FormulationKind> formulations,
                                      Hdf5File* file) {
  // The minimal formulation at the case's tolerance is always in the table, first (it cannot run
  // a case with drives).
  formulations.erase(std::remove(formulations.begin(), formulations.end(), FormulationKind::minimal), formulations.end());
  if (config.drive.mode == DriveMode::none) formulations.insert(formulations.begin(), FormulationKind::minimal);
  if (formulations.empty())
    throw std::invalid_argument("drift study: minimal does not carry the drives' states; choose other formulations");

  // Accuracy is judged against the drift-free formulation run much tighter: at the case's own
  // tolerance minimal is not more accurate than the stabilised DAE forms (docs/drift.md).
  DriftRecorder reference_run(nullptr);
  const RunSummary ref = simulate(reference_config(config), &reference_run);
  if (!ref.complete)
    throw std::runtime_error(fmt::format("drift study: the {} reference run failed: {}", to_string(drift_reference(config)),
                                         ref.failure));
  const std::vector<Vec6>& reference = reference_run.q;

  std::vector<DriftRow> rows;
  for (FormulationKind kind : formulations) {
    CaseConfig c = config;
    c.solver.formulation = kind;
    std::unique_ptr<Hdf5Writer> writer;
    if (file) writer = std::make_unique<Hdf5Writer>(*file, to_string(kind), c);
    DriftRecorder recorder(writer.get());
    const RunSummary s = simulate(c, &recorder);
    if (writer) writer->finish(s);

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
  if (file) {
    write_table(*file, rows);
    const bool all = std::all_of(rows.begin(), rows.end(), [](const DriftRow& r) { return r.complete; });
    file->set_status(all, all ? "" : "some formulations did not finish; see each group's failure attribute");
    file->flush();
  }
  return rows;
}

std::string format_drift_table(const std::vector<DriftRow>& rows, FormulationKind reference) {
  std::string out = fmt::format("dphi, dp: deviation from the {} formulation at {:g} times the case's tolerances\n",
                                to_string(reference), kReferenceTighter);
  out += fmt::format("{:<11} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>6} {:>6} {:>5} {:>5} {:>8}\n",
                                "formulation", "max|g|", "end|g|", "max|Gv|", "end|Gv|", "max|dE|", "dphi", "dp",
                                "steps", "res", "jac", "proj", "wall");
  out += fmt::format("{:<11} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>6} {:>6} {:>5} {:>5} {:>8}\n", "", "[m^2]",
                     "[m^2]", "[m^2/s]", "[m^2/s]", "[J]", "[rad]", "[m]", "", "", "", "", "[ms]");
  for (const DriftRow& r : rows) {
    out += fmt::format("{:<11} {:9.2e} {:9.2e} {:9.2e} {:9.2e} {:9.2e} {:9.2e} {:9.2e} {:>6} {:>6} {:>5} {:>5} {:8.2f}{}\n",
                       to_string(r.formulation), r.max_constraint, r.final_constraint, r.max_constraint_velocity,
                       r.final_constraint_velocity, r.max_energy_error, r.max_angle_deviation,
                       r.max_position_deviation, r.stats.steps, r.stats.residual_evals, r.stats.jacobian_evals,
                       r.projections, r.wall_seconds * 1e3, r.complete ? "" : "  INCOMPLETE: " + r.failure);
  }
  return out;
}

}  // namespace deltasim
