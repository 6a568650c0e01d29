#include "summary_json.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <type_traits>
#include <variant>

#include <fmt/format.h>

#include "deltasim/analysis/inverse_run.hpp"
#include "deltasim/analysis/robot_report.hpp"
#include "deltasim/output/output_error.hpp"
#include "deltasim/output/replacing_file.hpp"
#include "deltasim/simulation/run_record.hpp"
#include "deltasim/version.hpp"

namespace deltasim::cli {
namespace {

/// A JSON object built key by key (numbers that are not finite become null).
class Json {
 public:
  template <typename T>
  Json& add(const std::string& key, T value) {
    if constexpr (std::is_same_v<T, bool>)
      put(key, value ? "true" : "false");
    else if constexpr (std::is_integral_v<T>)
      put(key, fmt::format("{}", value));
    else
      put(key, number(static_cast<double>(value)));
    return *this;
  }
  Json& add(const std::string& key, const std::string& value) {
    put(key, quoted(value));
    return *this;
  }
  Json& add(const std::string& key, const char* value) { return add(key, std::string(value)); }
  Json& add(const std::string& key, const Vec3& v) {
    put(key, fmt::format("[{}, {}, {}]", number(v[0]), number(v[1]), number(v[2])));
    return *this;
  }
  Json& add(const std::string& key, const Json& object) {
    put(key, object.str());
    return *this;
  }
  Json& add(const std::string& key, const std::vector<Json>& array) {
    std::string s = "[";
    for (std::size_t k = 0; k < array.size(); ++k) s += (k ? ", " : "") + array[k].str();
    put(key, s + "]");
    return *this;
  }
  std::string str() const { return "{" + body_ + "}"; }

 private:
  static std::string number(double x) { return std::isfinite(x) ? fmt::format("{:.17g}", x) : "null"; }
  static std::string quoted(const std::string& s) {
    std::string out = "\"";
    for (const char c : s) {
      if (c == '"' || c == '\\')
        out += std::string("\\") + c;
      else if (static_cast<unsigned char>(c) < 0x20)
        out += fmt::format("\\u{:04x}", static_cast<int>(c));
      else
        out += c;
    }
    return out + "\"";
  }
  void put(const std::string& key, const std::string& value) {
    body_ += (body_.empty() ? "" : ", ") + quoted(key) + ": " + value;
  }
  std::string body_;
};

Json head(const CaseConfig& config, const char* command, const std::string& output) {
  Json j;
  j.add("program", "deltasim").add("version", kVersion).add("command", command).add("case", config.name);
  j.add("case_file", config.source);
  if (!output.empty()) j.add("output", output);
  return j;
}

/// What `info` and `inverse` give: the needs and margins along the planned trajectory (the robot
/// report's; a run's own margins are its summary's).
Json margins(const CaseConfig& config) {
  const DriveMargins m = drive_margins(config);
  Json needs, limits;
  needs.add("torque", m.torque).add("motor_speed", m.speed).add("current", m.current).add("rms_current", m.rms_current);
  needs.add("voltage", m.voltage).add("along_trajectory", m.along_trajectory);
  limits.add("torque", m.torque_margin).add("speed", m.speed_margin).add("current", m.current_margin);
  limits.add("rms_current", m.rms_current_margin).add("voltage", m.voltage_margin);
  Json j;
  j.add("needs", needs).add("margins", limits);
  return j;
}

/// The summary's figures from run_record.cpp's table: the run's own under "run" (the solver's
/// under "run.solver"), the drives' under "drive".
void add_value(Json& j, const std::string& key, const FieldValue& value) {
  std::visit([&](const auto& v) { j.add(key, v); }, value);
}

Json run_figures(const RunSummary& r) {
  Json j, solver;
  for (const SummaryField& f : summary_fields()) {
    if (f.when == FieldWhen::drive || f.when == FieldWhen::verdict) continue;
    add_value(f.place == FieldPlace::solver ? solver : j, std::string(f.name), f.get(r));
  }
  j.add("solver", solver);
  return j;
}

Json drive_figures(const CaseConfig& config, const RunSummary& r) {
  Json d;
  for (const SummaryField& f : summary_fields())
    if (f.when == FieldWhen::drive || f.when == FieldWhen::verdict) add_value(d, std::string(f.name), f.get(r));
  d.add("regenerative_supply", config.drive.regenerative_supply);
  return d;
}

}  // namespace

std::string run_summary_json(const CaseConfig& config, const RunSummary& r, const std::string& output) {
  Json j = head(config, "run", output);
  j.add("run", run_figures(r));
  if (config.drive.mode != DriveMode::none) j.add("drive", drive_figures(config, r));
  return j.str() + "\n";
}

std::string inverse_summary_json(const CaseConfig& config, const InverseSummary& s, const std::string& output) {
  Json j = head(config, "inverse", output), f;
  f.add("t_end", s.t_end).add("samples", s.samples).add("peak_torque", s.peak_torque).add("rms_torque", s.rms_torque);
  f.add("peak_rate", s.peak_rate).add("peak_current", s.peak_current).add("rms_current", s.rms_current);
  f.add("peak_voltage", s.peak_voltage).add("default_drive", config.drive.mode == DriveMode::none);
  f.add("wall_seconds", s.wall_seconds);
  j.add("inverse", f).add("sizing", margins(config)).add("drive", drive_figures(config, s.sizing));
  return j.str() + "\n";
}

std::string info_summary_json(const CaseConfig& config, const RunSummary* plan) {
  Json j = head(config, "info", "");
  j.add("sizing", margins(config));
  if (plan) j.add("drive", drive_figures(config, *plan));  // along the planned trajectory
  return j.str() + "\n";
}

std::string drift_summary_json(const CaseConfig& config, const std::vector<DriftRow>& rows, const std::string& output) {
  std::vector<Json> table;
  for (const DriftRow& r : rows) {
    Json row = run_figures(r);
    row.add("formulation", to_string(r.formulation)).add("final_constraint", r.final_constraint);
    row.add("final_constraint_velocity", r.final_constraint_velocity).add("max_angle_deviation", r.max_angle_deviation);
    row.add("max_position_deviation", r.max_position_deviation);
    table.push_back(row);
  }
  Json j = head(config, "drift", output);
  j.add("reference", to_string(drift_reference(config))).add("formulations", table);
  return j.str() + "\n";
}

void refuse_summary_path(const std::string& path, const CaseConfig& config, const std::string& output) {
  if (path.empty()) return;
  std::vector<std::pair<std::string, const char*>> others = {
      {config.source, "case file"},
      {output, "output file"},
      {output.empty() ? "" : output + ".partial", "output's partial file"}};
  for (const std::string& f : config.files) others.emplace_back(f, "input file (torque table, catalogue)");
  for (const auto& [other, what] : others)
    if (!other.empty() && same_path(path, other))
      throw OutputError(
          fmt::format("--summary-json {}: is the command's {} '{}': choose another name", path, what, other));
}

void write_summary_json(const std::string& path, const std::string& text) {
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial, std::ios::trunc);
    out << text;
    out.flush();
    if (!out) throw OutputError(fmt::format("cannot write the summary file '{}'", path));
  }
  std::error_code ec;
  std::filesystem::rename(partial, path, ec);
  if (ec) throw OutputError(fmt::format("cannot write the summary file '{}': {}", path, ec.message()));
}

}  // namespace deltasim::cli
