#include "deltasim/compare/compare_runs.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>

#include <fmt/format.h>

#include "deltasim/output/hdf5_file.hpp"
#include "deltasim/output/replacing_file.hpp"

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
    result.problems.push_back(
        fmt::format("{} is incomplete: {}", run.path, run.failure.empty() ? run.status : run.failure));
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
        v.problem =
            fmt::format("shape mismatch: {} columns in the run, {} in the reference", run_it->second.cols, ref.cols);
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
  result.pass =
      result.problems.empty() && !result.signals.empty() &&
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

void write_compare_report(const std::string& path, const CompareResult& r,
                          const std::vector<std::filesystem::path>& inputs) {
  const bool csv = path.size() >= 4 && path.substr(path.size() - 4) == ".csv";
  if (csv) {
    // Atomic as every other output: PATH.partial, renamed over PATH once whole.
    ReplacingFile file(path, inputs);
    {
      std::ofstream out(file.temporary());
      if (!out) throw CompareError(fmt::format("cannot write the report '{}'", path));
      out << "signal,time,reference,actual,low,high,violation\n";
      for (const SignalVerdict& v : r.signals)
        for (std::size_t k = 0; k < v.tube.low.size(); ++k)
          out << fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", v.name, v.time[k], v.reference[k],
                             v.tube.actual[k], v.tube.low[k], v.tube.high[k], v.tube.violation[k]);
      out.flush();
      if (!out) throw CompareError(fmt::format("writing the report '{}' failed", path));
    }
    file.commit();
    return;
  }
  // The run file's crash-safe file type: written as PATH.partial, renamed when closed.
  Hdf5File file(path, inputs);
  file.set_status(false, "the comparison was interrupted before its report was whole");
  file.set_root_attribute("program", "deltasim compare");
  file.set_root_attribute("pass", static_cast<long long>(r.pass));
  for (const SignalVerdict& v : r.signals) {
    if (v.tube.low.empty()) continue;
    std::string group = v.name;
    std::replace(group.begin(), group.end(), '/', '.');
    const std::pair<const char*, const std::vector<double>*> columns[] = {
        {"time", &v.time},    {"reference", &v.reference}, {"actual", &v.tube.actual},
        {"low", &v.tube.low}, {"high", &v.tube.high},      {"violation", &v.tube.violation}};
    for (const auto& [name, data] : columns)
      file.write_table(group + "/" + name, *data, data->size(), 1, {name},
                       {name == std::string("time") ? "s" : v.unit});
    file.set_group_attribute(group, "pass", static_cast<long long>(v.pass));
  }
  file.set_status(true, "");
  file.close();
}

}  // namespace deltasim
