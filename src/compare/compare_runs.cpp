#include "deltasim/compare/compare_runs.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>

#include <fmt/format.h>
#include <hdf5.h>

namespace deltasim {
namespace {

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

std::vector<double> column_values(const RunData::Series& s, int j) {
  std::vector<double> y;
  for (std::size_t k = static_cast<std::size_t>(j); k < s.values.size(); k += static_cast<std::size_t>(s.cols))
    y.push_back(s.values[k]);
  return y;
}

/// A NaN or infinity would disable the tube's comparisons: it is a failure, said where it is.
std::string non_finite(const std::string& file, const std::string& signal, const std::vector<double>& t,
                       const std::vector<double>& y) {
  for (std::size_t k = 0; k < y.size(); ++k)
    if (!std::isfinite(y[k]))
      return fmt::format("{}: {} is {} at t = {:.6g} s (sample {})", file, signal, y[k], t[k], k);
  return "";
}

}  // namespace

CompareResult compare_runs(const RunData& run, const RunData& reference, const CompareOptions& options) {
  validate_run(run);
  validate_run(reference);
  CompareResult result;
  if (run.status != "complete")
    result.problems.push_back(fmt::format("{} is incomplete: {}", run.path, run.failure.empty() ? run.status : run.failure));
  if (reference.status != "complete")
    result.problems.push_back(fmt::format("reference {} is incomplete: {}", reference.path,
                                          reference.failure.empty() ? reference.status : reference.failure));
  // Every dataset of either file: one that only one file has must fail, not be skipped.
  std::set<std::string> datasets;
  for (const auto& [name, s] : reference.series) datasets.insert(name);
  for (const auto& [name, s] : run.series) datasets.insert(name);
  for (const std::string& name : datasets) {
    const auto ref_it = reference.series.find(name);
    const auto run_it = run.series.find(name);
    const RunData::Series& named = ref_it != reference.series.end() ? ref_it->second : run_it->second;
    for (int j = 0; j < named.cols; ++j) {
      const std::string column = column_name(named, j);
      if (!selected(options, name, column)) continue;
      SignalVerdict v;
      v.name = name + ":" + column;
      v.unit = j < static_cast<int>(named.units.size()) ? named.units[j] : "";
      v.tolerance = tolerance_for(options, name, column);
      if (ref_it == reference.series.end()) {
        v.problem = "missing in the reference";
        result.signals.push_back(std::move(v));
        continue;
      }
      const RunData::Series& ref = ref_it->second;
      v.time = reference.time;
      v.reference = column_values(ref, j);
      if (run_it == run.series.end()) {
        v.problem = "missing in the run";
      } else if (run_it->second.cols != ref.cols) {
        v.problem = fmt::format("shape mismatch: {} columns in the run, {} in the reference", run_it->second.cols, ref.cols);
      } else {
        const std::vector<double> y = column_values(run_it->second, j);
        v.problem = non_finite("reference " + reference.path, v.name, reference.time, v.reference);
        if (v.problem.empty()) v.problem = non_finite("run " + run.path, v.name, run.time, y);
        if (v.problem.empty()) {
          v.tube = compare_tube(reference.time, v.reference, run.time, y, v.tolerance);
          if (!v.tube.covered) v.problem = "the run does not cover the reference's time span";
          v.pass = v.tube.covered && v.tube.violations == 0;
        }
      }
      result.signals.push_back(std::move(v));
    }
  }
  // A signal asked for by name that neither file has (or a misspelt column) fails too.
  for (const std::string& s : options.signals) {
    const bool found = std::any_of(result.signals.begin(), result.signals.end(), [&](const SignalVerdict& v) {
      return v.name == s || v.name.rfind(s + ":", 0) == 0;
    });
    if (!found) {
      SignalVerdict v;
      v.name = s;
      v.problem = "in neither the run nor the reference";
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
      out += fmt::format("pass  {:<40} max {:.2g} of the tube\n", v.name, v.tube.max_fraction);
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
