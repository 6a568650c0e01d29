#include "deltasim/output/drift_table.hpp"

#include <cstring>

#include <hdf5.h>

namespace deltasim {
namespace {

/// One row of /drift_table (an HDF5 compound type).
struct TableRecord {
  char formulation[16];
  int complete;
  double max_abs_constraint, final_abs_constraint, max_abs_constraint_velocity, final_abs_constraint_velocity;
  double max_energy_error, max_angle_deviation, max_position_deviation;
  long long steps, residual_evals, jacobian_evals, projections;
  double wall_seconds;
};

}  // namespace

void write_drift_table(Hdf5File& file, const std::vector<DriftRow>& rows) {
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
  const hid_t set =
      H5Dcreate2(static_cast<hid_t>(file.id()), "drift_table", type, space, H5P_DEFAULT, plist, H5P_DEFAULT);
  const herr_t status = set < 0 ? -1 : H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, records.data());
  if (set >= 0) H5Dclose(set);
  H5Pclose(plist);
  H5Sclose(space);
  H5Tclose(type);
  H5Tclose(name_type);
  if (status < 0) throw OutputError("HDF5: writing /drift_table failed");
}

}  // namespace deltasim
