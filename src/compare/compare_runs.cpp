#include "deltasim/compare/compare_runs.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>

#include <fmt/format.h>
#include <hdf5.h>
#include <toml++/toml.h>

#include "deltasim/config/toml_bounds.hpp"

namespace deltasim {
namespace {

std::vector<std::string> read_string_array(hid_t obj, const char* name) {
  std::vector<std::string> out;
  if (H5Aexists(obj, name) <= 0) return out;
  const hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
  const hid_t space = H5Aget_space(a);
  const hid_t type = H5Aget_type(a);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  if (H5Tget_class(type) == H5T_STRING && H5Tis_variable_str(type) > 0 && n > 0) {
    std::vector<char*> raw(static_cast<std::size_t>(n));
    const hid_t mem = H5Tcopy(H5T_C_S1);
    H5Tset_size(mem, H5T_VARIABLE);
    H5Tset_cset(mem, H5Tget_cset(type));  // HDF5 does not convert between ASCII and UTF-8
    if (H5Aread(a, mem, raw.data()) >= 0) {
      for (char* s : raw) out.emplace_back(s ? s : "");
      H5Dvlen_reclaim(mem, space, H5P_DEFAULT, raw.data());
    }
    H5Tclose(mem);
  }
  H5Tclose(type);
  H5Sclose(space);
  H5Aclose(a);
  return out;
}

std::string read_string(hid_t obj, const char* name) {
  const auto v = read_string_array(obj, name);
  return v.empty() ? "" : v.front();
}

struct Visit {
  RunData* run;
  hsize_t n;
};

herr_t visit_dataset(hid_t root, const char* name, const H5O_info_t* info, void* data) {
  if (info->type != H5O_TYPE_DATASET) return 0;
  auto* v = static_cast<Visit*>(data);
  const std::string path(name);
  if (path == "time") return 0;
  const hid_t d = H5Dopen2(root, name, H5P_DEFAULT);
  if (d < 0) return 0;
  const hid_t space = H5Dget_space(d);
  const hid_t type = H5Dget_type(d);
  const int rank = H5Sget_simple_extent_ndims(space);
  hsize_t dims[2] = {0, 1};
  const H5T_class_t cls = H5Tget_class(type);
  if ((rank == 1 || rank == 2) && (cls == H5T_FLOAT || cls == H5T_INTEGER)) {
    H5Sget_simple_extent_dims(space, dims, nullptr);
    if (rank == 1) dims[1] = 1;
    if (dims[0] == v->n) {
      RunData::Series s;
      s.cols = static_cast<int>(dims[1]);
      s.values.resize(dims[0] * dims[1]);
      if (dims[0] > 0) H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, s.values.data());
      s.columns = read_string_array(d, "columns");
      s.units = read_string_array(d, "units");
      v->run->series[path] = std::move(s);
    }
  }
  H5Tclose(type);
  H5Sclose(space);
  H5Dclose(d);
  return 0;
}

/// Most specific tolerance: "dataset:column", then "dataset", then the defaults.
TubeTolerance tolerance_for(const CompareOptions& o, const std::string& dataset, const std::string& column) {
  if (auto it = o.per_signal.find(dataset + ":" + column); it != o.per_signal.end()) return it->second;
  if (auto it = o.per_signal.find(dataset); it != o.per_signal.end()) return it->second;
  return o.defaults;
}

bool selected(const CompareOptions& o, const std::string& dataset, const std::string& column) {
  if (o.signals.empty()) return dataset.rfind("solver/", 0) != 0;
  return std::find(o.signals.begin(), o.signals.end(), dataset) != o.signals.end() ||
         std::find(o.signals.begin(), o.signals.end(), dataset + ":" + column) != o.signals.end();
}

std::string column_name(const RunData::Series& s, int j) {
  return j < static_cast<int>(s.columns.size()) ? s.columns[j] : std::to_string(j);
}

}  // namespace

RunData read_run(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) throw CompareError(fmt::format("{}: cannot open as HDF5", path));
  RunData run;
  run.path = path;
  run.status = read_string(f, "status");
  run.failure = read_string(f, "failure");
  const hid_t t = H5Dopen2(f, "/time", H5P_DEFAULT);
  if (t < 0) {
    H5Fclose(f);
    throw CompareError(fmt::format("{}: no /time dataset (not a deltasim run?)", path));
  }
  const hid_t space = H5Dget_space(t);
  hsize_t n = 0;
  if (H5Sget_simple_extent_ndims(space) == 1) H5Sget_simple_extent_dims(space, &n, nullptr);
  run.time.resize(n);
  if (n > 0) H5Dread(t, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, run.time.data());
  H5Sclose(space);
  H5Dclose(t);
  Visit v{&run, n};
  H5Ovisit(f, H5_INDEX_NAME, H5_ITER_NATIVE, visit_dataset, &v);
  H5Fclose(f);
  if (!std::is_sorted(run.time.begin(), run.time.end())) throw CompareError(fmt::format("{}: /time is not ascending", path));
  return run;
}

CompareOptions default_compare_options() {
  CompareOptions o;
  TubeTolerance drift = o.defaults;
  drift.absolute = 1e-7;  // m^2 and m^2/s: the level of the integration error, not of the signal
  o.per_signal["diagnostics/constraint"] = drift;
  o.per_signal["diagnostics/constraint_velocity"] = drift;
  TubeTolerance energy = o.defaults;
  energy.absolute = 1e-6;  // J
  o.per_signal["diagnostics/energy"] = energy;
  return o;
}

CompareOptions load_tolerance_file(const std::string& path, CompareOptions base) {
  toml::table doc;
  try {
    doc = toml::parse(read_toml_file_as<CompareError>(path, "tolerance file"), path);
  } catch (const toml::parse_error& e) {
    throw CompareError(fmt::format("{}:{}: {}", path, e.source().begin.line, e.description()));
  }
  auto read = [&](const toml::table& t, const std::string& where, TubeTolerance tol) {
    for (auto&& [k, node] : t) {
      const std::string key(k.str());
      double* field = key == "relative" ? &tol.relative
                      : key == "range"  ? &tol.range
                      : key == "absolute" ? &tol.absolute
                      : key == "time"   ? &tol.time
                                        : nullptr;
      const auto value = node.value<double>();
      if (!field)
        throw CompareError(fmt::format("{}:{}: {}.{}: unknown key (relative, range, absolute, time)", path,
                                       k.source().begin.line, where, key));
      if (!value || !(*value >= 0) || !std::isfinite(*value))
        throw CompareError(fmt::format("{}:{}: {}.{}: expected a non-negative number", path, node.source().begin.line,
                                       where, key));
      *field = *value;
    }
    return tol;
  };
  for (auto&& [k, node] : doc) {
    const std::string key(k.str());
    if (key == "default" && node.is_table()) {
      base.defaults = read(*node.as_table(), "default", base.defaults);
    } else if (key == "signal" && node.is_table()) {
      for (auto&& [name, sub] : *node.as_table()) {
        if (!sub.is_table()) throw CompareError(fmt::format("{}: signal.{}: expected a table", path, name.str()));
        base.per_signal[std::string(name.str())] = read(*sub.as_table(), "signal." + std::string(name.str()), base.defaults);
      }
    } else {
      throw CompareError(fmt::format("{}:{}: {}: unknown key (default, signal)", path, k.source().begin.line, key));
    }
  }
  return base;
}

CompareResult compare_runs(const RunData& run, const RunData& reference, const CompareOptions& options) {
  CompareResult result;
  if (run.status != "complete")
    result.problems.push_back(fmt::format("{} is incomplete: {}", run.path, run.failure.empty() ? run.status : run.failure));
  if (reference.status != "complete")
    result.problems.push_back(fmt::format("reference {} is incomplete: {}", reference.path,
                                          reference.failure.empty() ? reference.status : reference.failure));
  for (const auto& [name, ref] : reference.series) {
    for (int j = 0; j < ref.cols; ++j) {
      const std::string column = column_name(ref, j);
      if (!selected(options, name, column)) continue;
      SignalVerdict v;
      v.name = name + ":" + column;
      v.unit = j < static_cast<int>(ref.units.size()) ? ref.units[j] : "";
      v.tolerance = tolerance_for(options, name, column);
      v.time = reference.time;
      for (std::size_t k = 0; k < reference.time.size(); ++k) v.reference.push_back(ref.values[k * ref.cols + j]);
      const auto it = run.series.find(name);
      if (it == run.series.end()) {
        v.problem = "missing in the run";
      } else if (it->second.cols != ref.cols) {
        v.problem = fmt::format("shape mismatch: {} columns in the run, {} in the reference", it->second.cols, ref.cols);
      } else {
        std::vector<double> y;
        for (std::size_t k = 0; k < run.time.size(); ++k) y.push_back(it->second.values[k * ref.cols + j]);
        v.tube = compare_tube(reference.time, v.reference, run.time, y, v.tolerance);
        if (!v.tube.covered) v.problem = "the run does not cover the reference's time span";
        v.pass = v.tube.covered && v.tube.violations == 0;
      }
      result.signals.push_back(std::move(v));
    }
  }
  // Signals asked for by name must exist in the reference.
  for (const std::string& s : options.signals) {
    const std::string dataset = s.substr(0, s.find(':'));
    if (!reference.series.count(dataset)) {
      SignalVerdict v;
      v.name = s;
      v.problem = "missing in the reference";
      result.signals.push_back(std::move(v));
    }
  }
  result.pass = result.problems.empty() && !result.signals.empty() &&
                std::all_of(result.signals.begin(), result.signals.end(), [](const SignalVerdict& v) { return v.pass; });
  if (result.signals.empty()) result.problems.push_back("no signals to compare");
  return result;
}

std::string format_compare_summary(const CompareResult& r) {
  std::string out;
  long failed = 0;
  for (const SignalVerdict& v : r.signals) {
    if (!v.pass) ++failed;
    if (!v.problem.empty()) {
      out += fmt::format("FAIL  {:<40} {}\n", v.name, v.problem);
    } else if (v.pass) {
      out += fmt::format("pass  {:<40}\n", v.name);
    } else {
      out += fmt::format("FAIL  {:<40} {} of {} samples outside the tube; max violation {:.3e} {} at t = {:.6g} s\n",
                         v.name, v.tube.violations, v.time.size(), v.tube.max_violation, v.unit, v.tube.time_of_max);
    }
  }
  for (const std::string& p : r.problems) out += "FAIL  " + p + "\n";
  out += fmt::format("{}: {} signals, {} failed\n", r.pass ? "PASS" : "FAIL", r.signals.size(), failed);
  return out;
}

void write_compare_report(const std::string& path, const CompareResult& r) {
  const bool csv = path.size() >= 4 && path.substr(path.size() - 4) == ".csv";
  if (csv) {
    std::ofstream out(path);
    if (!out) throw CompareError(fmt::format("cannot write the report '{}'", path));
    out << "signal,time,reference,actual,low,high,violation\n";
    for (const SignalVerdict& v : r.signals)
      for (std::size_t k = 0; k < v.tube.low.size(); ++k)
        out << fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", v.name, v.time[k], v.reference[k],
                           v.tube.actual[k], v.tube.low[k], v.tube.high[k], v.tube.violation[k]);
    if (!out) throw CompareError(fmt::format("writing the report '{}' failed", path));
    return;
  }
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (f < 0) throw CompareError(fmt::format("cannot create the report '{}'", path));
  bool ok = true;
  for (const SignalVerdict& v : r.signals) {
    if (v.tube.low.empty()) continue;
    std::string group_name = v.name;
    std::replace(group_name.begin(), group_name.end(), '/', '.');
    const hid_t g = H5Gcreate2(f, group_name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const hsize_t n = v.time.size();
    const std::pair<const char*, const std::vector<double>*> columns[] = {
        {"time", &v.time}, {"reference", &v.reference}, {"actual", &v.tube.actual},
        {"low", &v.tube.low}, {"high", &v.tube.high}, {"violation", &v.tube.violation}};
    for (const auto& [name, data] : columns) {
      const hid_t space = H5Screate_simple(1, &n, nullptr);
      const hid_t d = H5Dcreate2(g, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      ok = ok && d >= 0 && H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data->data()) >= 0;
      if (d >= 0) H5Dclose(d);
      H5Sclose(space);
    }
    const hid_t as = H5Screate(H5S_SCALAR);
    const hid_t a = H5Acreate2(g, "pass", H5T_NATIVE_INT, as, H5P_DEFAULT, H5P_DEFAULT);
    const int pass = v.pass;
    H5Awrite(a, H5T_NATIVE_INT, &pass);
    H5Aclose(a);
    H5Sclose(as);
    H5Gclose(g);
  }
  H5Fclose(f);
  if (!ok) throw CompareError(fmt::format("writing the report '{}' failed", path));
}

}  // namespace deltasim
