#include "deltasim/output/study_table.hpp"

#include <cmath>
#include <cstdlib>
#include <string_view>

#include <fmt/format.h>
#include <hdf5.h>

#include "deltasim/output/hdf5_handle.hpp"

namespace deltasim {

namespace {

// Room kept on disk beyond the table at each checkpoint (docs/output-format.md): the messages
// and attributes written at the end, and HDF5's metadata.
constexpr unsigned long long kTableRoom = 256ull << 10;
constexpr unsigned long long kRoomPerRun = 512;

bool has_group(const StudyTableLayout& layout, MetricGroup g) {
  switch (g) {
    case MetricGroup::common:
      return true;
    case MetricGroup::timing:
      return layout.wall_time;
    case MetricGroup::arm_torques:
      return layout.arm_torques;
    case MetricGroup::tracking:
      return layout.tracking;
    case MetricGroup::drive:
      return layout.drive;
  }
  return false;
}

bool run_has(const RunMetrics& m, MetricGroup g) {
  return (g != MetricGroup::tracking || m.tracking) && (g != MetricGroup::drive || m.drive);
}

StudyColumn parameter_column(const std::string& key, const std::vector<std::string>& values) {
  // Numbers where every value is one, else the TOML text.
  StudyColumn c;
  c.path = "runs/parameters/" + key;
  bool numeric = !values.empty();
  for (const std::string& v : values) {
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    numeric = numeric && end && *end == '\0' && !v.empty();
    c.values.push_back(x);
  }
  if (!numeric) {
    c.values.clear();
    c.text = true;
    c.strings = values;
  }
  return c;
}

}  // namespace

std::vector<StudyColumn> study_columns(const StudyTableLayout& layout, const StudyRows& rows, bool final) {
  const std::size_t n = rows.size();
  std::vector<StudyColumn> t;
  StudyColumn done;
  done.path = "runs/done";
  done.integer = true;
  done.units = {"1"};
  for (const auto& r : rows) done.values.push_back(r && (final || r->status == 0) ? 1.0 : 0.0);
  t.push_back(std::move(done));
  for (const MetricField& f : metric_fields()) {
    if (!has_group(layout, f.group)) continue;
    StudyColumn c;
    c.path = "runs/" + std::string(f.name);
    c.cols = f.cols;
    c.integer = f.integer;
    c.values.assign(n * f.cols, f.integer ? 0.0 : std::nan(""));
    for (std::size_t k = 0; k < n; ++k)
      if (rows[k] && run_has(*rows[k], f.group)) f.get(*rows[k], &c.values[k * f.cols]);
    if (f.cols == 3) c.columns = {"1", "2", "3"};
    // g's unit is the system's (the Delta's m^2, Andrews' loops' m).
    c.units.assign(f.cols, f.name == "max_constraint" ? layout.constraint_unit : std::string(f.unit));
    t.push_back(std::move(c));
  }
  if (final) {
    StudyColumn message;
    message.path = "runs/message";
    message.text = true;
    for (const auto& r : rows) message.strings.push_back(r ? r->message : "not run");
    t.push_back(std::move(message));
    if (layout.drive) {  // the verdict's words beside its number
      StudyColumn limiting;
      limiting.path = "runs/limiting";
      limiting.text = true;
      for (const auto& r : rows) limiting.strings.push_back(r ? r->limiting : "");
      t.push_back(std::move(limiting));
    }
  }
  for (std::size_t j = 0; j < layout.parameter_keys.size(); ++j)
    t.push_back(parameter_column(layout.parameter_keys[j], layout.parameter_values[j]));
  for (std::size_t j = 0; j < layout.label_names.size(); ++j) {
    StudyColumn c;  // text always: a label is a name, even one that reads as a number
    c.path = "runs/parameters/" + layout.label_names[j];
    c.text = true;
    c.strings = layout.label_values[j];
    t.push_back(std::move(c));
  }
  return t;
}

StudyTableWriter::StudyTableWriter(Hdf5File& file, StudyTableLayout layout, const StudyRows& rows)
    : file_(file), layout_(std::move(layout)) {
  for (const StudyColumn& c : study_columns(layout_, rows, false)) {
    if (c.text)
      file_.write_strings(c.path, c.strings);
    else
      file_.write_table(c.path, c.values, c.values.size() / c.cols, c.cols, c.columns, c.units, c.integer);
  }
  file_.checkpoint(kTableRoom + kRoomPerRun * rows.size());
}

void StudyTableWriter::checkpoint(const StudyRows& rows) {
  const std::vector<StudyColumn> t = study_columns(layout_, rows, false);
  for (std::size_t k = 1; k < t.size(); ++k)
    if (!t[k].text && t[k].path.rfind("runs/parameters/", 0) != 0) file_.rewrite_table(t[k].path, t[k].values);
  file_.flush();  // the figures are on disk before `done` says so
  file_.rewrite_table(t.front().path, t.front().values);
  file_.checkpoint(kTableRoom + kRoomPerRun * rows.size());
}

void StudyTableWriter::finish(const StudyRows& rows) {
  for (const StudyColumn& c : study_columns(layout_, rows, true)) {
    if (c.path.rfind("runs/parameters/", 0) == 0) continue;
    if (c.text)
      file_.write_strings(c.path, c.strings);
    else
      file_.rewrite_table(c.path, c.values);
  }
}

StudyRows study_rows_from_columns(const std::vector<StudyColumn>& columns, std::size_t runs, const std::string& path) {
  auto find = [&](std::string_view name) -> const StudyColumn* {
    for (const StudyColumn& c : columns)
      if (c.path.size() == name.size() + 5 && c.path.compare(5, std::string::npos, name) == 0 &&
          c.path.rfind("runs/", 0) == 0)
        return &c;
    return nullptr;
  };
  const StudyColumn* done = find("done");
  if (!done || done->text || done->values.size() != runs)
    throw OutputError(fmt::format("'{}' does not hold this study's runs", path));
  const StudyColumn* message = find("message");
  const StudyColumn* limiting = find("limiting");
  StudyRows rows(runs);
  for (std::size_t k = 0; k < runs; ++k) {
    if (done->values[k] != 1) continue;
    RunMetrics m;
    for (const MetricField& f : metric_fields())
      if (const StudyColumn* c = find(f.name); c && !c->text && c->cols == f.cols && c->values.size() == runs * f.cols)
        f.put(m, &c->values[k * f.cols]);
    const StudyColumn* tracking = find("max_tracking_error");
    m.tracking = tracking && tracking->values.size() == runs && !std::isnan(tracking->values[k]);
    const StudyColumn* current = find("max_abs_current");
    m.drive = current && current->values.size() == 3 * runs && !std::isnan(current->values[3 * k]);
    if (message && message->text && message->strings.size() == runs) m.message = message->strings[k];
    if (limiting && limiting->text && limiting->strings.size() == runs) m.limiting = limiting->strings[k];
    rows[k] = std::move(m);
  }
  return rows;
}

namespace {

struct Reader {
  std::vector<StudyColumn>* out;
  std::string error;
};

herr_t visit(hid_t group, const char* name, const H5L_info_t*, void* data) {
  auto& r = *static_cast<Reader*>(data);
  const hid_t object = H5Oopen(group, name, H5P_DEFAULT);
  const bool dataset = object >= 0 && H5Iget_type(object) == H5I_DATASET;
  if (object >= 0) H5Oclose(object);
  if (!dataset) return 0;
  const hid_t set = H5Dopen2(group, name, H5P_DEFAULT);
  const hid_t space = H5Dget_space(set), type = H5Dget_type(set);
  StudyColumn c;
  c.path = std::string("runs/") + name;
  hsize_t dims[2] = {0, 1};
  const int rank = H5Sget_simple_extent_ndims(space);
  const std::string path(name);
  const bool nested = path.find('/') != std::string::npos && path.rfind("parameters/", 0) != 0;
  if (rank < 1 || rank > 2 || nested) {
    // Not a table column (a kept run's time series under runs/<k>/): skip it.
    H5Tclose(type);
    H5Sclose(space);
    H5Dclose(set);
    return 0;
  }
  H5Sget_simple_extent_dims(space, dims, nullptr);
  c.cols = rank == 2 ? dims[1] : 1;
  herr_t status = 0;
  if (H5Tget_class(type) == H5T_STRING) {
    c.text = true;
    std::vector<char*> ptrs(dims[0], nullptr);
    const hid_t mem = H5Tcopy(H5T_C_S1);
    H5Tset_size(mem, H5T_VARIABLE);
    H5Tset_cset(mem, H5T_CSET_UTF8);
    if (dims[0] > 0) status = H5Dread(set, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data());
    for (char* p : ptrs) c.strings.emplace_back(p ? p : "");
    if (dims[0] > 0 && status >= 0) H5Dvlen_reclaim(mem, space, H5P_DEFAULT, ptrs.data());
    H5Tclose(mem);
  } else {
    c.integer = H5Tget_class(type) == H5T_INTEGER;
    c.values.resize(dims[0] * c.cols);
    if (!c.values.empty()) status = H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, c.values.data());
  }
  if (status < 0) r.error = c.path;
  if (H5Aexists(set, "units") > 0) c.units = read_string_array_attribute(set, "units");  // (a system's g: m, not m^2)
  H5Tclose(type);
  H5Sclose(space);
  H5Dclose(set);
  r.out->push_back(std::move(c));
  return 0;
}

}  // namespace

std::string read_study_attribute(const std::string& path, const char* name) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) throw OutputError(fmt::format("cannot open the study file '{}'", path));
  std::string value = read_string_attribute(f, name);
  H5Fclose(f);
  return value;
}

std::vector<StudyColumn> read_study_columns(const std::string& path, std::string& study_text) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) throw OutputError(fmt::format("--resume: cannot open the study file '{}'", path));
  study_text = read_string_attribute(f, "study_text");
  std::vector<StudyColumn> columns;
  Reader reader{&columns, {}};
  if (H5Lexists(f, "runs", H5P_DEFAULT) > 0) {
    const hid_t runs = H5Gopen2(f, "runs", H5P_DEFAULT);
    H5Lvisit(runs, H5_INDEX_NAME, H5_ITER_INC, visit, &reader);
    H5Gclose(runs);
  }
  H5Fclose(f);
  if (!reader.error.empty()) throw OutputError(fmt::format("--resume: '{}': {} cannot be read", path, reader.error));
  return columns;
}

}  // namespace deltasim
