// Reading a run file for `compare`. Every HDF5 call is checked: a dataset of the wrong type or
// shape, or one that cannot be read, is an error naming the file and the dataset, because a
// silently skipped or zero-filled dataset would let the comparison pass by accident.
#include <algorithm>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>
#include <hdf5.h>

#include "../output/hdf5_visit.hpp"
#include "deltasim/compare/run_data.hpp"
#include "deltasim/output/hdf5_handle.hpp"
#include "deltasim/output/recover.hpp"
#include "deltasim/simulation/sample_layout.hpp"

namespace deltasim {
namespace {

/// "float64", "int32", "string", ... for messages.
std::string type_name(hid_t type) {
  const auto bits = 8 * H5Tget_size(type);
  switch (H5Tget_class(type)) {
    case H5T_FLOAT:
      return fmt::format("float{}", bits);
    case H5T_INTEGER:
      return fmt::format("{}int{}", H5Tget_sign(type) == H5T_SGN_NONE ? "u" : "", bits);
    case H5T_STRING:
      return "string";
    case H5T_COMPOUND:
      return "compound";
    case H5T_ENUM:
      return "enum";
    case H5T_ARRAY:
      return "array";
    case H5T_VLEN:
      return "variable-length";
    default:
      return "non-numeric";
  }
}

std::vector<hsize_t> dimensions(hid_t space) {
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  if (rank > 0) H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return dims;
}

/// "string 201 x 6", "float64 scalar".
std::string describe(hid_t type, const std::vector<hsize_t>& dims) {
  std::string shape;
  for (hsize_t d : dims) shape += (shape.empty() ? "" : " x ") + std::to_string(d);
  return type_name(type) + " " + (shape.empty() ? "scalar" : shape);
}

std::vector<double> read_doubles(hid_t dataset, std::size_t count, const std::string& what) {
  std::vector<double> values(count);
  if (count > 0 && H5Dread(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    throw CompareError(fmt::format("{}: cannot be read (the file may be damaged)", what));
  return values;
}

struct Visit {
  RunData* run;
  hsize_t n;
  std::string error;  // exceptions must not cross HDF5's C iteration
};

void read_series(hid_t root, const std::string& name, Visit& v) {
  const std::string what = fmt::format("{}: /{}", v.run->path, name);
  const Hdf5Handle d(H5Dopen2(root, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!d.ok()) throw CompareError(what + ": cannot be opened (the file may be damaged)");
  const Hdf5Handle space(H5Dget_space(d.get()), H5Sclose);
  const Hdf5Handle type(H5Dget_type(d.get()), H5Tclose);
  const std::vector<hsize_t> dims = dimensions(space.get());
  if (dims.empty() || dims[0] != v.n) return;  // not a time series (e.g. a table of events)
  const H5T_class_t cls = H5Tget_class(type.get());
  const hsize_t cols = dims.size() == 2 ? dims[1] : 1;
  if (dims.size() > 2 || cols == 0 || (cls != H5T_FLOAT && cls != H5T_INTEGER))
    throw CompareError(fmt::format("{}: expected float64 {} or {} x columns (it has /time's length), got {}", what, v.n,
                                   v.n, describe(type.get(), dims)));
  RunData::Series s;
  s.cols = static_cast<int>(cols);
  s.values = read_doubles(d.get(), static_cast<std::size_t>(v.n * cols), what);
  s.columns = read_string_array_attribute(d.get(), "columns");
  s.units = read_string_array_attribute(d.get(), "units");
  v.run->series[name] = std::move(s);
}

herr_t visit_dataset(hid_t root, const char* name, const H5O_info_t* info, void* data) {
  auto* v = static_cast<Visit*>(data);
  const std::string path(name);
  // An event table has one row per event: not a time series even when it has N rows.
  if (info->type != H5O_TYPE_DATASET || path == "time" || is_event_table(path)) return 0;
  try {
    read_series(root, path, *v);
  } catch (const std::exception& e) {
    v->error = e.what();
    return -1;
  }
  return 0;
}

std::vector<double> read_time(hid_t file, const std::string& path) {
  if (H5Lexists(file, "time", H5P_DEFAULT) <= 0)
    throw CompareError(fmt::format("{}: no /time dataset (not a deltasim run?)", path));
  const Hdf5Handle t(H5Dopen2(file, "/time", H5P_DEFAULT), H5Dclose);
  if (!t.ok()) throw CompareError(fmt::format("{}: /time is not a dataset (not a deltasim run?)", path));
  const Hdf5Handle space(H5Dget_space(t.get()), H5Sclose);
  const Hdf5Handle type(H5Dget_type(t.get()), H5Tclose);
  const std::vector<hsize_t> dims = dimensions(space.get());
  if (dims.size() != 1 || H5Tget_class(type.get()) != H5T_FLOAT)
    throw CompareError(fmt::format("{}: /time: expected float64 N, got {}", path, describe(type.get(), dims)));
  return read_doubles(t.get(), static_cast<std::size_t>(dims[0]), path + ": /time");
}

}  // namespace

RunData read_run(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  // A run killed inside a checkpoint: its file is not whole until the journal is played back.
  std::error_code ec;
  if (std::filesystem::exists(journal_file(path), ec))
    throw CompareError(
        fmt::format("{}: a run killed inside a checkpoint (its journal {} exists): restore it first with "
                    "`deltasim recover {}`",
                    path, journal_file(path), path));
  const Hdf5Handle f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!f.ok()) throw CompareError(fmt::format("{}: cannot open as HDF5", path));
  RunData run;
  run.path = path;
  run.status = read_string_attribute(f.get(), "status");
  run.failure = read_string_attribute(f.get(), "failure");
  try {
    run.time = read_time(f.get(), path);
    Visit v{&run, run.time.size(), ""};
    const herr_t visited = visit_objects(f.get(), visit_dataset, &v);
    if (!v.error.empty()) throw CompareError(v.error);
    if (visited < 0) throw CompareError(fmt::format("{}: cannot list its datasets (the file may be damaged)", path));
    validate_run(run);
  } catch (const CompareError& e) {
    if (run.status == "complete") throw;
    // A run that failed while writing (a full disk) leaves such damage: say so.
    throw CompareError(fmt::format("{}; the run is incomplete: {}", e.what(),
                                   !run.failure.empty()  ? run.failure
                                   : !run.status.empty() ? run.status
                                                         : "no status attribute"));
  }
  return run;
}

void validate_run(const RunData& run) {
  const std::size_t n = run.time.size();
  if (n < 2)
    throw CompareError(
        fmt::format("{}: /time has {} sample{}; a run needs at least 2", run.path, n, n == 1 ? "" : "s"));
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(run.time[k]))
      throw CompareError(fmt::format("{}: /time[{}] = {}: time stamps must be finite", run.path, k, run.time[k]));
    if (k > 0 && run.time[k] < run.time[k - 1])
      throw CompareError(
          fmt::format("{}: /time[{}] = {} s is before /time[{}] = {} s: time stamps must not decrease "
                      "(only repeat, at events)",
                      run.path, k, run.time[k], k - 1, run.time[k - 1]));
  }
  for (const auto& [name, s] : run.series)
    if (s.cols < 1 || s.values.size() != n * static_cast<std::size_t>(s.cols))
      throw CompareError(
          fmt::format("{}: /{}: {} values for {} samples of {} columns", run.path, name, s.values.size(), n, s.cols));
}

}  // namespace deltasim
