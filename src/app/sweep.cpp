#include "deltasim/app/sweep.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <optional>
#include <thread>

#include <fmt/format.h>

#include "deltasim/app/commands.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/config/toml_bounds.hpp"
#include "deltasim/output/hdf5_writer.hpp"
#include "deltasim/output/study_table.hpp"
#include "deltasim/simulation/robot_report.hpp"
#include "deltasim/simulation/run_metrics.hpp"

namespace deltasim {
namespace {

/// One point's outcome: its figures, and its whole run when the study keeps them.
struct Outcome {
  RunMetrics metrics;
  std::optional<CaseConfig> config;
  std::optional<RunResult> run;
};

Outcome run_point(const StudyDefinition& study, const StudyPoint& point) {
  Outcome out;
  try {
    const CaseConfig config = parse_case(study.base_case_text, study.base_case.string(), point.overrides);
    MetricsSink metrics;
    RunSummary summary;
    if (study.keep_runs) {
      // The samples are kept to be written in study order at the end: files do not depend on threads.
      struct Tee final : SampleSink {
        MetricsSink* m;
        ResultRecorder r;
        void write(const Sample& s) override {
          m->write(s);
          r.write(s);
        }
      } tee;
      tee.m = &metrics;
      summary = simulate(config, &tee);
      out.run = RunResult{summary, tee.r.take()};
      out.config = config;
    } else {
      summary = simulate(config, &metrics);
    }
    out.metrics = metrics.finish(summary);
    if (config.drive.mode != DriveMode::none) {
      const DriveMargins dm = drive_margins(config);
      RunMetrics& m = out.metrics;
      m.torque_margin = dm.torque_margin;
      m.speed_margin = dm.speed_margin;
      m.current_margin = dm.current_margin;
      m.rms_current_margin = dm.rms_current_margin;
      m.voltage_margin = dm.voltage_margin;
    }
  } catch (const InputError& e) {
    out.metrics.status = 2;
    out.metrics.message = e.what();
  } catch (const std::exception& e) {
    out.metrics.status = 1;  // a run that cannot start (inconsistent initial values, say)
    out.metrics.message = e.what();
  }
  return out;
}

/// The study's table: metrics and parameters, one row per point (rows not run are marked by done = 0).
std::vector<StudyColumn> table(const StudyDefinition& study, const std::vector<StudyPoint>& points,
                               const std::vector<std::optional<Outcome>>& outcomes) {
  const std::size_t n = points.size();
  auto column = [&](const std::string& name, std::size_t cols, const std::string& unit, bool integer,
                    const std::function<void(const RunMetrics&, double*)>& get) {
    StudyColumn c;
    c.path = "runs/" + name;
    c.cols = cols;
    c.integer = integer;
    c.values.assign(n * cols, integer ? 0.0 : std::nan(""));
    for (std::size_t k = 0; k < n; ++k)
      if (outcomes[k]) get(outcomes[k]->metrics, &c.values[k * cols]);
    if (cols == 3) c.columns = {"1", "2", "3"};
    c.units.assign(cols, unit);
    return c;
  };
  auto vec = [](const Vec3& v, double* row) { std::copy(v.data(), v.data() + 3, row); };
  std::vector<StudyColumn> t;
  t.push_back(column("done", 1, "1", true, [](const RunMetrics&, double* r) { *r = 1; }));
  t.push_back(column("status", 1, "1", true, [](const RunMetrics& m, double* r) { *r = m.status; }));
  StudyColumn message;
  message.path = "runs/message";
  message.text = true;
  for (std::size_t k = 0; k < n; ++k) message.strings.push_back(outcomes[k] ? outcomes[k]->metrics.message : "not run");
  t.push_back(message);
  t.push_back(column("t_end", 1, "s", false, [](const RunMetrics& m, double* r) { *r = m.t_end; }));
  t.push_back(column("steps", 1, "1", true, [](const RunMetrics& m, double* r) { *r = static_cast<double>(m.steps); }));
  t.push_back(column("wall_s", 1, "s", false, [](const RunMetrics& m, double* r) { *r = m.wall_s; }));
  t.push_back(column("max_abs_tau", 3, "N m", false, [&](const RunMetrics& m, double* r) { vec(m.max_abs_tau, r); }));
  t.push_back(column("rms_tau", 3, "N m", false, [&](const RunMetrics& m, double* r) { vec(m.rms_tau, r); }));
  t.push_back(column("max_constraint", 1, "m^2", false, [](const RunMetrics& m, double* r) { *r = m.max_constraint; }));
  t.push_back(column("max_energy_error", 1, "J", false, [](const RunMetrics& m, double* r) { *r = m.max_energy_error; }));
  const bool tracking = std::any_of(outcomes.begin(), outcomes.end(), [](const auto& o) { return o && o->metrics.tracking; });
  const bool drive = std::any_of(outcomes.begin(), outcomes.end(), [](const auto& o) { return o && o->metrics.drive; });
  auto nan_unless = [](bool has, double x) { return has ? x : std::nan(""); };
  if (tracking) {
    t.push_back(column("max_tracking_error", 1, "rad", false,
                       [&](const RunMetrics& m, double* r) { *r = nan_unless(m.tracking, m.max_tracking_error); }));
    t.push_back(column("rms_tracking_error", 1, "rad", false,
                       [&](const RunMetrics& m, double* r) { *r = nan_unless(m.tracking, m.rms_tracking_error); }));
  }
  if (drive) {
    t.push_back(column("max_abs_current", 3, "A", false, [&](const RunMetrics& m, double* r) { vec(m.max_abs_current, r); }));
    t.push_back(column("rms_current", 3, "A", false, [&](const RunMetrics& m, double* r) { vec(m.rms_current, r); }));
    t.push_back(column("max_abs_voltage", 3, "V", false, [&](const RunMetrics& m, double* r) { vec(m.max_abs_voltage, r); }));
    t.push_back(column("electrical_energy", 1, "J", false, [](const RunMetrics& m, double* r) { *r = m.electrical_energy; }));
    t.push_back(column("limit_events", 1, "1", true,
                       [](const RunMetrics& m, double* r) { *r = static_cast<double>(m.limit_events); }));
    t.push_back(column("torque_margin", 1, "1", false, [](const RunMetrics& m, double* r) { *r = m.torque_margin; }));
    t.push_back(column("speed_margin", 1, "1", false, [](const RunMetrics& m, double* r) { *r = m.speed_margin; }));
    t.push_back(column("current_margin", 1, "1", false, [](const RunMetrics& m, double* r) { *r = m.current_margin; }));
    t.push_back(column("rms_current_margin", 1, "1", false, [](const RunMetrics& m, double* r) { *r = m.rms_current_margin; }));
    t.push_back(column("voltage_margin", 1, "1", false, [](const RunMetrics& m, double* r) { *r = m.voltage_margin; }));
  }
  // Parameters: numbers where every value is one, else the TOML text.
  for (std::size_t j = 0; j < varied_keys(study).size(); ++j) {
    StudyColumn c;
    c.path = "runs/parameters/" + points.front().values[j].first;
    std::vector<double> numbers;
    bool numeric = true;
    for (const StudyPoint& p : points) {
      const std::string& v = p.values[j].second;
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      numeric = numeric && end && *end == '\0' && !v.empty();
      numbers.push_back(x);
      c.strings.push_back(v);
    }
    if (numeric) {
      c.values = numbers;
      c.strings.clear();
    } else {
      c.text = true;
    }
    t.push_back(c);
  }
  return t;
}

void write_csv(const std::string& path, const std::vector<StudyColumn>& t, std::size_t rows) {
  std::ofstream out(path);
  if (!out) throw OutputError(fmt::format("cannot write the CSV file '{}'", path));
  std::string header = "run";
  for (const StudyColumn& c : t) {
    const std::string name = c.path.substr(c.path.rfind('/') + 1);
    if (c.cols == 1)
      header += "," + name;
    else
      for (std::size_t j = 0; j < c.cols; ++j) header += fmt::format(",{}_{}", name, j + 1);
  }
  out << header << "\n";
  for (std::size_t k = 0; k < rows; ++k) {
    out << k;
    for (const StudyColumn& c : t) {
      if (c.text) {
        std::string s = c.strings[k];
        std::replace(s.begin(), s.end(), '"', '\'');
        std::replace(s.begin(), s.end(), '\n', ' ');  // one row per run
        out << ",\"" << s << "\"";
      } else {
        for (std::size_t j = 0; j < c.cols; ++j) out << fmt::format(",{:.17g}", c.values[k * c.cols + j]);
      }
    }
    out << "\n";
  }
  if (!out) throw OutputError(fmt::format("writing the CSV file '{}' failed", path));
}

/// The metrics of the runs an earlier file finished (done = 1), for --resume and merge.
void resume_from(const std::string& path, const StudyDefinition& study, std::vector<std::optional<Outcome>>& outcomes) {
  std::string text;
  const std::vector<StudyColumn> old = read_study_columns(path, text);
  if (text != study.text || read_study_attribute(path, "base_case_text") != study.base_case_text)
    throw StudyError(fmt::format("'{}' was made by another study definition (--resume: remove it or choose another output)", path));
  auto find = [&](const std::string& name) -> const StudyColumn* {
    for (const StudyColumn& c : old)
      if (c.path == "runs/" + name) return &c;
    return nullptr;
  };
  const StudyColumn* done = find("done");
  if (!done || done->values.size() != outcomes.size())
    throw StudyError(fmt::format("'{}' does not hold this study's runs", path));
  auto num = [&](const char* name, std::size_t k, double fallback = 0) {
    const StudyColumn* c = find(name);
    return c && c->values.size() > k ? c->values[k] : fallback;
  };
  auto vec = [&](const char* name, std::size_t k) {
    Vec3 v = Vec3::Zero();
    if (const StudyColumn* c = find(name); c && c->cols == 3 && c->values.size() >= 3 * (k + 1))
      v = Vec3(c->values[3 * k], c->values[3 * k + 1], c->values[3 * k + 2]);
    return v;
  };
  const StudyColumn* message = find("message");
  for (std::size_t k = 0; k < outcomes.size(); ++k) {
    if (done->values[k] != 1) continue;
    Outcome o;
    RunMetrics& m = o.metrics;
    m.status = static_cast<int>(num("status", k));
    m.message = message && message->strings.size() > k ? message->strings[k] : "";
    m.t_end = num("t_end", k);
    m.steps = static_cast<long>(num("steps", k));
    m.wall_s = num("wall_s", k);
    m.max_abs_tau = vec("max_abs_tau", k);
    m.rms_tau = vec("rms_tau", k);
    m.max_constraint = num("max_constraint", k);
    m.max_energy_error = num("max_energy_error", k);
    m.tracking = find("max_tracking_error") && !std::isnan(num("max_tracking_error", k));
    m.max_tracking_error = num("max_tracking_error", k);
    m.rms_tracking_error = num("rms_tracking_error", k);
    m.drive = find("max_abs_current") != nullptr;
    m.max_abs_current = vec("max_abs_current", k);
    m.rms_current = vec("rms_current", k);
    m.max_abs_voltage = vec("max_abs_voltage", k);
    m.electrical_energy = num("electrical_energy", k);
    m.limit_events = static_cast<long>(num("limit_events", k));
    m.torque_margin = num("torque_margin", k);
    m.speed_margin = num("speed_margin", k);
    m.current_margin = num("current_margin", k);
    m.rms_current_margin = num("rms_current_margin", k);
    m.voltage_margin = num("voltage_margin", k);
    outcomes[k] = std::move(o);
  }
}

void write_study(Hdf5File& file, const StudyDefinition& study, const std::vector<StudyPoint>& points,
                 const std::vector<std::optional<Outcome>>& outcomes, const SweepSummary& summary, const StudyShard& shard,
                 const std::string& csv);

}  // namespace

StudyDefinition with_base_case_text(StudyDefinition study) {
  if (study.base_case_text.empty()) study.base_case_text = read_toml_file_as<CaseError>(study.base_case, "case file");
  return study;
}

SweepSummary sweep_to_file(const StudyDefinition& definition, const std::string& output, const SweepOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const StudyDefinition study = with_base_case_text(definition);
  if (options.distributor && study.keep_runs)
    throw StudyError("a study that keeps every run's result runs in one process (no MPI)");
  const std::vector<StudyPoint> points = expand_study(study);
  parse_case(study.base_case_text, study.base_case.string(), study.fixed);  // a bad base case stops the study here
  const StudyShard shard = options.shard;
  std::vector<std::optional<Outcome>> outcomes(points.size());
  SweepSummary summary;
  summary.runs = static_cast<long>(points.size());
  if (options.resume) {
    std::error_code ec;
    if (std::filesystem::exists(output, ec)) resume_from(output, study, outcomes);
    for (const auto& o : outcomes) summary.resumed += o ? 1 : 0;
  }
  if (study.keep_runs && summary.resumed > 0)
    throw StudyError("--resume: a study that keeps every run's result cannot resume (the runs are not stored until the end)");

  // Open the output first: a file that cannot be written fails before hours of work.
  std::vector<std::filesystem::path> inputs{study.base_case};
  if (!study.source.empty()) inputs.emplace_back(study.source);
  Hdf5File file(output, inputs);

  std::atomic<std::size_t> next{0};
  std::atomic<long> done{summary.resumed}, failed{0};
  for (const auto& o : outcomes) failed += o && o->metrics.status != 0 ? 1 : 0;
  std::mutex progress_mutex;
  auto worker = [&] {
    for (std::size_t k; (k = next++) < points.size();) {
      if (outcomes[k] || static_cast<long>(k) % shard.count != shard.index) continue;
      if (options.stop && options.stop->load()) return;
      Outcome o = run_point(study, points[k]);
      if (o.metrics.status != 0) ++failed;
      outcomes[k] = std::move(o);  // each thread writes its own rows only
      const long d = ++done;
      if (options.progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        options.progress(d, summary.runs, failed.load());
      }
    }
  };
  if (options.distributor) {
    std::vector<std::size_t> todo;
    for (std::size_t k = 0; k < points.size(); ++k)
      if (!outcomes[k] && static_cast<long>(k) % shard.count == shard.index) todo.push_back(k);
    options.distributor(todo, [&](std::size_t k, RunMetrics m) {
      if (m.status != 0) ++failed;
      outcomes.at(k) = Outcome{std::move(m), std::nullopt, std::nullopt};
      const long d = ++done;
      if (options.progress) options.progress(d, summary.runs, failed.load());
    });
  } else {
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    const std::size_t threads =
        std::min<std::size_t>(options.threads > 0 ? static_cast<std::size_t>(options.threads) : cores, points.size());
    std::vector<std::thread> pool;
    for (std::size_t i = 1; i < threads; ++i) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
  }

  summary.done = done.load();
  summary.failed = failed.load();
  const long mine = shard.count == 1 ? summary.runs
                                     : static_cast<long>((points.size() + static_cast<std::size_t>(shard.count - 1 - shard.index)) /
                                                         static_cast<std::size_t>(shard.count));
  summary.complete = summary.done == mine;
  write_study(file, study, points, outcomes, summary, shard, options.csv);
  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

RunMetrics run_study_point(const StudyDefinition& study, const StudyPoint& point) {
  StudyDefinition metrics_only = with_base_case_text(study);
  metrics_only.keep_runs = false;
  return run_point(metrics_only, point).metrics;
}

SweepSummary merge_study_files(const std::vector<std::string>& shards, const std::string& output, const std::string& csv) {
  const auto start = std::chrono::steady_clock::now();
  if (shards.empty()) throw StudyError("sweep merge: name the shard files");
  const std::string text = read_study_attribute(shards.front(), "study_text");
  StudyDefinition study = study_from_text(text, read_study_attribute(shards.front(), "study_source"),
                                          read_study_attribute(shards.front(), "base_case"));
  study.base_case_text = read_study_attribute(shards.front(), "base_case_text");  // as the runs saw it
  const std::vector<StudyPoint> points = expand_study(study);
  std::vector<std::optional<Outcome>> outcomes(points.size());
  for (const std::string& shard : shards) resume_from(shard, study, outcomes);
  SweepSummary summary;
  summary.runs = static_cast<long>(points.size());
  for (const auto& o : outcomes) {
    summary.done += o ? 1 : 0;
    summary.failed += o && o->metrics.status != 0 ? 1 : 0;
  }
  summary.resumed = summary.done;
  summary.complete = summary.done == summary.runs;
  std::vector<std::filesystem::path> inputs(shards.begin(), shards.end());
  Hdf5File file(output, inputs);
  write_study(file, study, points, outcomes, summary, StudyShard{}, csv);
  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

namespace {

void write_study(Hdf5File& file, const StudyDefinition& study, const std::vector<StudyPoint>& points,
                 const std::vector<std::optional<Outcome>>& outcomes, const SweepSummary& summary, const StudyShard& shard,
                 const std::string& csv) {
  const std::vector<StudyColumn> t = table(study, points, outcomes);
  write_study_columns(file, t);
  if (study.keep_runs)
    for (std::size_t k = 0; k < points.size(); ++k)
      if (outcomes[k] && outcomes[k]->run) {
        Hdf5Writer writer(file, fmt::format("runs/{}", k), *outcomes[k]->config);
        for (const Sample& s : outcomes[k]->run->samples) writer.write(s);
        writer.finish(outcomes[k]->run->summary);
      }
  file.set_root_attribute("program", "deltasim sweep");
  file.set_root_attribute("study_source", study.source);
  file.set_root_attribute("study_text", study.text);
  file.set_root_attribute("base_case", study.base_case.string());
  file.set_root_attribute("base_case_text", study.base_case_text);
  file.set_root_attribute("runs", summary.runs);
  file.set_root_attribute("failed", summary.failed);
  if (shard.count > 1) {
    file.set_root_attribute("shard", fmt::format("{}/{}", shard.index, shard.count));
    file.set_status(false, fmt::format("shard {}/{} of the study: `deltasim sweep merge` combines the shards", shard.index,
                                       shard.count));
  } else {
    file.set_status(summary.complete, summary.complete ? "" : fmt::format("interrupted: {} of {} runs done; --resume completes it",
                                                                            summary.done, summary.runs));
  }
  file.close();
  if (!csv.empty()) write_csv(csv, t, points.size());
}

}  // namespace

}  // namespace deltasim
