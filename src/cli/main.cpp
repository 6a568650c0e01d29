// deltasim command line: a thin front end over the library.
// Exit codes: 0 ok, 1 simulation failed, 2 bad input or usage, 3 an infeasible design (run --require-feasible).

#include <malloc.h>
#include <unistd.h>

#include <atomic>
#include <csignal>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "../study/mpi_sweep.hpp"
#include "deltasim/analysis/inverse_run.hpp"
#include "deltasim/analysis/robot_report.hpp"
#include "deltasim/app/commands.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/model/bundled_systems.hpp"
#include "deltasim/model/drive_checks.hpp"
#include "deltasim/output/recover.hpp"
#include "deltasim/simulation/case_warnings.hpp"
#include "deltasim/simulation/run_metrics.hpp"
#include "deltasim/simulation/run_record.hpp"
#include "deltasim/simulation/simulate.hpp"
#include "deltasim/study/size.hpp"
#include "deltasim/study/sweep.hpp"
#include "deltasim/version.hpp"
#include "summary_json.hpp"

namespace {

// SIGINT/SIGTERM/SIGHUP (a closed terminal or SSH session) ask the run to stop after the current
// step; the HDF5 file is then closed with what was computed, marked incomplete.
std::atomic<bool> g_stop{false};
extern "C" void request_stop(int) { g_stop.store(true); }

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = request_stop;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGHUP, &sa, nullptr);
  // A file-size limit (ulimit -f) then fails the write like a full disk instead of killing us.
  std::signal(SIGXFSZ, SIG_IGN);
}

/// What `--version` prints, without its newline.
std::string version_line() { return std::string("deltasim ") + deltasim::kVersion; }

using deltasim::kExitBadInput;
using deltasim::kExitFailed;
using deltasim::kExitOk;

/// Valid input that is probably not what was meant: one line each on stderr; the run goes on.
void warn(const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings) std::cerr << "deltasim: warning: " << w << "\n";
}

/// "1 h 02 min", "3 min 05 s", "42 s": an ETA read at a glance.
std::string short_duration(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  if (s >= 3600) return fmt::format("{} h {:02} min", s / 3600, s / 60 % 60);
  if (s >= 60) return fmt::format("{} min {:02} s", s / 60, s % 60);
  return fmt::format("{} s", s);
}

/// Progress on a terminal for runs longer than a second; silent otherwise. The ETA assumes the
/// rest of the run costs what the part done did per simulated second.
class Progress {
 public:
  Progress(bool enabled, double duration) : enabled_(enabled && isatty(STDERR_FILENO)), duration_(duration) {}
  void operator()(double t, long steps, double h) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - start_ < std::chrono::seconds(1) || now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    shown_ = true;
    const double fraction = duration_ > 0 ? std::clamp(t / duration_, 0.0, 1.0) : 0.0;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const std::string eta = fraction > 0 ? short_duration(elapsed * (1 - fraction) / fraction) : std::string("?");
    const std::string text = fmt::format("  t = {:.6g} s of {:.6g} s ({:.0f} %)   ETA {}   steps {}   h = {:.3e} s", t,
                                         duration_, 100 * fraction, eta, steps, h);
    width_ = std::max(width_, text.size());
    std::fprintf(stderr, "\r%-*s", static_cast<int>(width_), text.c_str());
    std::fflush(stderr);
  }
  ~Progress() {
    if (shown_) std::fprintf(stderr, "\r%*s\r", static_cast<int>(width_), "");
  }

 private:
  bool enabled_;
  double duration_;
  bool shown_ = false;
  std::size_t width_ = 0;  // the longest line shown, so a shorter one and the end clear it all
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), last_{};
};

/// The run's first line: where it got to and where it went.
std::string headline(const deltasim::CaseConfig& c, const deltasim::RunSummary& r, const std::string& out) {
  return fmt::format("{}: {} at t = {:.6g} s -> {}", c.name, r.complete ? "complete" : "INCOMPLETE", r.t_end, out);
}

void print_lines(const std::vector<std::string>& lines) {
  for (const std::string& line : lines) std::cout << line << "\n";
  std::cout << std::flush;
}

/// What a trajectory asks of each motor and the verdict (inverse dynamics, info).
constexpr deltasim::PrintLine kSizingLines[] = {deltasim::PrintLine::shafts, deltasim::PrintLine::margins,
                                                deltasim::PrintLine::winding, deltasim::PrintLine::verdict};

/// The case, with what looks wrong in its data said on stderr (the run goes on): the drives'
/// data, and for a command that simulates (`use`) a trajectory nothing follows or a duration
/// that does not fit it.
deltasim::CaseConfig load_case_and_warn(const std::string& case_file, const std::vector<std::string>& overrides,
                                        std::optional<deltasim::CaseUse> use = std::nullopt) {
  deltasim::CaseConfig config = deltasim::load_case(case_file, overrides);
  warn(deltasim::drive_warnings(config.drive));
  if (use) warn(deltasim::case_warnings(config, *use));
  return config;
}

/// `deltasim run` on another mechanical system's case (Andrews' squeezer): its run file and one line.
int run_system(const std::string& case_file, const std::vector<std::string>& overrides, const std::string& output,
               const std::string& summary_json) {
  const deltasim::SystemCaseConfig config = deltasim::load_system_case(case_file, overrides);
  if (!summary_json.empty())
    throw deltasim::InputError(
        "--summary-json: the run summary is the Delta's; a system run's figures are in its "
        "file's /solver and /diagnostics attributes",
        {"", 0, "", "--summary-json"});
  const deltasim::SystemRun r = deltasim::system_run_to_file(config, output, &g_stop);
  std::cout << fmt::format(
                   "{}: {} at t = {:.9g} s ({} {}): {} steps, {} residual and {} Jacobian evaluations, max |g| "
                   "{:.3g}, max |G v| {:.3g}{}, wall {:.1f} ms -> {}",
                   config.name, r.complete ? "complete" : "stopped", r.t_end, config.system,
                   deltasim::to_string(config.solver.formulation), r.stats.steps, r.stats.residual_evals,
                   r.stats.jacobian_evals, r.max_constraint, r.max_constraint_velocity,
                   r.energy.size() > 0 ? fmt::format(", max energy error {:.3g} J", r.max_energy_error) : "",
                   r.wall_seconds * 1e3, output)
            << std::endl;
  if (!r.complete) std::cerr << "deltasim: simulation failed: " << r.failure << "\n";
  return r.complete ? kExitOk : kExitFailed;
}

int run(const std::string& case_file, const std::vector<std::string>& overrides, const std::string& output, bool quiet,
        const std::string& summary_json, bool require_feasible) {
  if (deltasim::case_system_of_file(case_file, overrides) != "delta")
    return run_system(case_file, overrides, output, summary_json);
  const deltasim::CaseConfig config = load_case_and_warn(case_file, overrides, deltasim::CaseUse::run);
  deltasim::cli::refuse_summary_path(summary_json, config, output);
  deltasim::RunSummary summary;
  {
    Progress progress(!quiet, config.simulation.duration);
    summary = deltasim::run_to_file(
        config, output, [&](double t, long n, double h) { progress(t, n, h); }, &g_stop);
  }
  const bool drives = config.drive.mode != deltasim::DriveMode::none;
  std::cout << headline(config, summary, output) << "\n";
  print_lines(deltasim::summary_printout(summary, deltasim::printout_context(config, summary)));
  if (!summary_json.empty())
    deltasim::cli::write_summary_json(summary_json, deltasim::cli::run_summary_json(config, summary, output));
  if (!summary.complete) std::cerr << "deltasim: simulation failed: " << summary.failure << "\n";
  if (!summary.complete) return kExitFailed;
  if (drives && !summary.feasible) {
    std::cerr << "deltasim: warning: the design is not feasible for this case: " << summary.limiting
              << " (docs/sizing.md)\n";
    if (require_feasible) return deltasim::kExitInfeasible;
  }
  return kExitOk;
}

int inverse(const std::string& case_file, const std::vector<std::string>& overrides, const std::string& output,
            const std::string& summary_json) {
  const deltasim::CaseConfig config = load_case_and_warn(case_file, overrides, deltasim::CaseUse::inverse);
  deltasim::cli::refuse_summary_path(summary_json, config, output);
  const deltasim::InverseSummary s = deltasim::inverse_to_file(config, output);
  std::cout << fmt::format(
      "{}: inverse dynamics over {:.6g} s ({} samples): peak arm |tau| = ({:.4g}, {:.4g}, {:.4g}) N m, "
      "peak |phi'| = ({:.4g}, {:.4g}, {:.4g}) rad/s, peak |i| = ({:.4g}, {:.4g}, {:.4g}) A, "
      "peak |u| = ({:.4g}, {:.4g}, {:.4g}) V{}; rms arm |tau| = ({:.4g}, {:.4g}, {:.4g}) N m, "
      "rms |i| = ({:.4g}, {:.4g}, {:.4g}) A, wall {:.1f} ms -> {}\n",
      config.name, s.t_end, s.samples, s.peak_torque[0], s.peak_torque[1], s.peak_torque[2], s.peak_rate[0],
      s.peak_rate[1], s.peak_rate[2], s.peak_current[0], s.peak_current[1], s.peak_current[2], s.peak_voltage[0],
      s.peak_voltage[1], s.peak_voltage[2], config.drive.mode == deltasim::DriveMode::none ? " (default drive)" : "",
      s.rms_torque[0], s.rms_torque[1], s.rms_torque[2], s.rms_current[0], s.rms_current[1], s.rms_current[2],
      s.wall_seconds * 1e3, output);
  print_lines(deltasim::summary_printout(s.sizing, {false, true, true, 0.0}, kSizingLines));
  if (!summary_json.empty())
    deltasim::cli::write_summary_json(summary_json, deltasim::cli::inverse_summary_json(config, s, output));
  return kExitOk;
}

int drift(const std::string& case_file, std::vector<std::string> overrides, const std::string& output,
          const std::string& formulations, double duration, const std::string& summary_json) {
  if (duration > 0) overrides.push_back(fmt::format("simulation.duration={}", duration));
  if (deltasim::case_system_of_file(case_file, overrides) != "delta") {
    if (!summary_json.empty())
      throw deltasim::InputError(
          "--summary-json: the drift summary is the Delta's; a system's drift table is in its "
          "file's /drift_table",
          {"", 0, "", "--summary-json"});
    const deltasim::SystemCaseConfig config = deltasim::load_system_case(case_file, overrides);
    const auto rows = deltasim::system_drift_to_file(config, formulations, output);
    std::cout << fmt::format("{}: drift study over {} s -> {}\n", config.name, config.simulation.duration, output)
              << deltasim::format_system_drift_table(*deltasim::make_bundled_system(config.system), rows);
    const bool all = std::all_of(rows.begin(), rows.end(), [](const auto& r) { return r.run.complete; });
    return all ? kExitOk : kExitFailed;
  }
  const deltasim::CaseConfig config = load_case_and_warn(case_file, overrides, deltasim::CaseUse::run);
  deltasim::cli::refuse_summary_path(summary_json, config, output);
  const auto rows = deltasim::drift_to_file(config, formulations, output);
  std::cout << fmt::format("{}: drift study over {} s -> {}\n", config.name, config.simulation.duration, output)
            << deltasim::format_drift_table(rows, deltasim::drift_reference(config));
  if (!summary_json.empty())
    deltasim::cli::write_summary_json(summary_json, deltasim::cli::drift_summary_json(config, rows, output));
  const bool all = std::all_of(rows.begin(), rows.end(), [](const auto& r) { return r.complete; });
  return all ? kExitOk : kExitFailed;
}

int workspace(const std::string& case_file, const std::vector<std::string>& overrides, const std::string& output,
              int resolution) {
  const deltasim::CaseConfig config = deltasim::load_case(case_file, overrides);
  const auto start = std::chrono::steady_clock::now();
  const deltasim::WorkspaceMap map = deltasim::workspace_to_file(config, deltasim::WorkspaceGrid{resolution}, output);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << fmt::format(
      "{}: workspace on {}^3 points: {} reachable ({:.2f} %), volume {:.4g} m^3, wall {:.1f} ms -> {}\n", config.name,
      resolution, map.reachable_points(), 100.0 * map.reachable_fraction(), map.reachable_volume(), seconds * 1e3,
      output);
  return kExitOk;
}

/// Study progress on a terminal: runs done/total, failures, elapsed, ETA.
class SweepProgress {
 public:
  explicit SweepProgress(bool enabled) : enabled_(enabled && isatty(STDERR_FILENO)) {}
  void operator()(long done, long total, long failed) {
    if (!enabled_) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double eta = done > 0 ? elapsed * static_cast<double>(total - done) / static_cast<double>(done) : 0;
    std::fprintf(stderr, "\r  runs %ld/%ld   failed %ld   elapsed %.0f s   ETA %.0f s   ", done, total, failed, elapsed,
                 eta);
    std::fflush(stderr);
    shown_ = true;
  }
  ~SweepProgress() {
    if (shown_) std::fprintf(stderr, "\r%70s\r", "");
  }

 private:
  bool enabled_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

/// What a study's summary adds after its counts: the failed runs and why (the first few), and how
/// many designs with drives are not feasible (docs/sizing.md).
void print_failures_and_verdicts(const deltasim::SweepSummary& s) {
  constexpr std::size_t kShown = 5;
  for (std::size_t k = 0; k < std::min(kShown, s.failures.size()); ++k)
    std::cout << "  failed: " << s.failures[k] << "\n";
  if (s.failures.size() > kShown)
    std::cout << fmt::format("  ... and {} more failed runs (runs/status and runs/message in the file)\n",
                             s.failures.size() - kShown);
  if (s.infeasible > 0)
    std::cout << fmt::format("  {} of the completed runs are not feasible designs (runs/feasible = 0)\n", s.infeasible);
}

/// What sweep and size share: the study's options from the command line.
struct StudyRunOptions {
  int threads = 0;
  bool resume = false, quiet = false, no_wall_time = false;
  std::string csv, shard;
};

/// A study into `output`: in this process's threads, or under mpirun, where rank 0 hands out the
/// points and writes the file and the other ranks run them (and get nothing back).
std::optional<deltasim::SweepSummary> run_study(const deltasim::StudyDefinition& study, const std::string& output,
                                                const StudyRunOptions& o) {
  deltasim::SweepOptions options;
  options.threads = o.threads;
  options.resume = o.resume;
  options.csv = o.csv;
  options.wall_time = !o.no_wall_time;
  if (!o.shard.empty()) options.shard = deltasim::parse_shard(o.shard);
  options.stop = &g_stop;
  if (deltasim::cli::mpi_ranks() > 1) {
    if (deltasim::cli::mpi_rank() != 0) {
      deltasim::cli::mpi_work(study);
      deltasim::cli::mpi_finish();
      return std::nullopt;
    }
    options.distributor = deltasim::cli::mpi_distributor();
  }
  SweepProgress progress(!o.quiet);
  options.progress = [&](long d, long t, long f) { progress(d, t, f); };
  deltasim::SweepSummary s;
  try {
    s = deltasim::sweep_to_file(study, output, options);
  } catch (const deltasim::Error& e) {
    if (!options.distributor) throw;
    std::cerr << "deltasim: " << e.what() << "\n";
    deltasim::cli::mpi_abort(e.exit_code());  // the worker ranks would wait for work forever
  }
  deltasim::cli::mpi_finish();
  return s;
}

int sweep(const std::string& study_file, const std::string& case_file, const std::vector<std::string>& vary,
          const std::string& output, const StudyRunOptions& o) {
  if (!study_file.empty() && (!case_file.empty() || !vary.empty()))
    throw deltasim::StudyError("sweep: give a study file or --case with --vary, not both");
  const deltasim::StudyDefinition study =
      study_file.empty() ? deltasim::study_from_arguments(case_file, vary) : deltasim::load_study(study_file);
  if (study_file.empty() && case_file.empty()) throw deltasim::StudyError("sweep: --vary needs --case CASE.toml");
  const std::optional<deltasim::SweepSummary> result = run_study(study, output, o);
  if (!result) return kExitOk;  // a worker rank
  const deltasim::SweepSummary& s = *result;
  std::cout << fmt::format("sweep: {} of {} runs done ({} resumed), {} failed, wall {:.1f} s -> {}{}\n", s.done, s.runs,
                           s.resumed, s.failed, s.wall_seconds, output,
                           s.complete ? "" : " (INCOMPLETE: --resume completes it)");
  print_failures_and_verdicts(s);
  if (!s.complete) return kExitFailed;
  return s.failed == 0 ? kExitOk : kExitFailed;
}

/// `--ratios auto` (every ratio offered: none named) or "N1,N2,...".
std::vector<double> parse_ratios(const std::string& text) {
  if (text == "auto") return {};
  std::vector<double> out;
  std::size_t from = 0;
  while (from <= text.size()) {
    const std::size_t comma = std::min(text.find(',', from), text.size());
    const std::string item = text.substr(from, comma - from);
    double r = 0;  // from_chars: no leading space, no hexadecimal, the whole item
    const auto [end, error] = std::from_chars(item.data(), item.data() + item.size(), r);
    if (item.empty() || error != std::errc() || end != item.data() + item.size() || !(r > 0) || !std::isfinite(r))
      throw deltasim::StudyError(
          fmt::format("size: --ratios {}: expected auto or positive numbers separated by commas", text));
    out.push_back(r);
    from = comma + 1;
  }
  return out;
}

/// One design of a search's ranking, printed.
std::string design_line(const deltasim::RankedDesign& d, const std::string& objective, bool feasible) {
  static const std::map<std::string, std::string> kUnits{
      {"mass", "kg"}, {"price", ""}, {"rotor_inertia", "kg m^2"}, {"temperature", "degC"}, {"margin", ""}};
  const std::string figure = feasible && objective != "margin"
                                 ? fmt::format("{} {:.4g}{}{}, ", objective, d.objective,
                                               kUnits.at(objective).empty() ? "" : " ", kUnits.at(objective))
                                 : "";
  std::string at;
  for (const auto& [key, value] : d.varied) at += fmt::format(", {}={}", key, value);
  return fmt::format("{} + {} {:g}:1{} (run {}): {}smallest margin {:.3g}; {}", d.motor, d.gearbox, d.ratio, at, d.run,
                     figure, d.smallest_margin, d.limiting);
}

int size(const std::string& case_file, const deltasim::SizeOptions& search, const std::string& output,
         const StudyRunOptions& o) {
  const deltasim::StudyDefinition study = deltasim::size_study(case_file, search);
  const deltasim::SizeSpec& z = *study.size;
  const long designs = static_cast<long>(z.candidates) - static_cast<long>(z.pruned.size());
  if (deltasim::cli::mpi_ranks() == 1 || deltasim::cli::mpi_rank() == 0)
    std::cout << fmt::format(
        "size: {} combinations, {} pruned by their plan's needs before simulating, {} to simulate\n", z.candidates,
        z.pruned.size(), designs);
  const std::optional<deltasim::SweepSummary> result = run_study(study, output, o);
  if (!result) return kExitOk;  // a worker rank
  const deltasim::SweepSummary& s = *result;
  if (!o.shard.empty()) {
    std::cout << fmt::format(
        "size: shard {}: {} of {} designs simulated, {} failed -> {}{}\n"
        "  `deltasim sweep merge` combines the shards and ranks the designs\n",
        o.shard, s.done, s.runs, s.failed, output, s.complete ? "" : " (INCOMPLETE: --resume completes it)");
    return s.complete ? kExitOk : kExitFailed;
  }
  std::cout << fmt::format(
      "size: {} of {} designs simulated ({} resumed), {} failed, {} feasible, wall {:.1f} s -> {}{}\n", s.done, s.runs,
      s.resumed, s.failed, s.ranking.size(), s.wall_seconds, output,
      s.complete ? "" : " (INCOMPLETE: --resume completes it)");
  // Designs that could not be simulated (a solver failure, say) are in no ranking: named, and exit 1.
  deltasim::SweepSummary failures_only = s;
  failures_only.infeasible = 0;  // (the ranking says which are feasible)
  print_failures_and_verdicts(failures_only);
  if (!s.complete) return kExitFailed;
  const std::size_t shown = static_cast<std::size_t>(search.top);
  if (s.ranking.empty()) {
    std::cout << fmt::format("size: no design is feasible; the nearest{}:\n", s.nearest.empty() ? " (none ran)" : "");
    for (std::size_t k = 0; k < std::min(shown, s.nearest.size()); ++k)
      std::cout << fmt::format("  {}\n", design_line(s.nearest[k], z.objective, false));
    return kExitFailed;
  }
  std::cout << fmt::format("best by {} (of {} feasible):\n", z.objective, s.ranking.size());
  for (std::size_t k = 0; k < std::min(shown, s.ranking.size()); ++k)
    std::cout << fmt::format("  {}. {}\n", k + 1, design_line(s.ranking[k], z.objective, true));
  return s.failed == 0 ? kExitOk : kExitFailed;
}

int sweep_merge(const std::vector<std::string>& shards, const std::string& output, const std::string& csv) {
  const deltasim::SweepSummary s = deltasim::merge_study_files(shards, output, csv);
  std::cout << fmt::format("sweep merge: {} of {} runs from {} shard files, {} failed -> {}{}\n", s.done, s.runs,
                           shards.size(), s.failed, output,
                           s.complete ? "" : " (INCOMPLETE: some runs are in no shard)");
  print_failures_and_verdicts(s);
  if (!s.complete) return kExitFailed;
  return s.failed == 0 ? kExitOk : kExitFailed;
}

/// "unknown subcommand 'runn'; did you mean 'run'?" for a first argument that names no
/// subcommand (CLI11 only says it was not expected); empty when the first argument is not a word.
std::string unknown_subcommand(const CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-' || argv[1][0] == '\0') return "";
  const std::string word = argv[1];
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    names.push_back(sub->get_name());
  if (std::find(names.begin(), names.end(), word) != names.end()) return "";
  const std::string best = deltasim::nearest(word, names);  // the case file's rule for suggestions
  return fmt::format("unknown subcommand '{}'{} (valid: {})", word,
                     best.empty() ? "" : fmt::format("; did you mean '{}'?", best), fmt::join(names, ", "));
}

/// Every file is tried; the exit code is that of the worst (an OutputError is bad input: 2).
int recover(const std::vector<std::string>& files) {
  int code = kExitOk;
  for (const std::string& f : files) {
    try {
      const deltasim::RecoveredFile r = deltasim::recover_partial(f);
      const std::string what =
          r.samples >= 0 ? fmt::format("{} samples up to t = {:g} s", r.samples, r.t_end) : "readable";
      std::cout << fmt::format("{}: {}, status {}; {}\n", f, what, r.status.empty() ? "unknown" : r.status,
                               r.restored_blocks > 0
                                   ? fmt::format("{} blocks restored from its journal", r.restored_blocks)
                                   : "it was whole");
    } catch (const deltasim::Error& e) {
      std::cerr << "deltasim: " << e.what() << "\n";
      code = std::max(code, e.exit_code());
    }
  }
  return code;
}

int compare(const deltasim::CompareRequest& request) {
  const deltasim::CompareResult result = deltasim::compare_files(request);
  std::cout << deltasim::format_compare_summary(result);
  return result.pass ? kExitOk : kExitFailed;
}

}  // namespace

int main(int argc, char** argv) {
  // `deltasim --version` answers before the command tree is built: CLI11 building it cost most of
  // the start-up beyond loading the libraries (docs/bench/startup.md). Same text, same exit code.
  if (argc == 2 && std::strcmp(argv[1], "--version") == 0) {
    std::printf("%s\n", version_line().c_str());
    return kExitOk;
  }
  // zlib (HDF5's deflate filter) allocates and frees ~300 KB per chunk it compresses: keep that
  // memory in the process instead of mapping and unmapping it each time (page faults dominated
  // short runs).
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  install_signal_handlers();
  CLI::App app{"deltasim: dynamics of 3-DOF Delta parallel robots (index-reduced DAE, SUNDIALS IDA)"};
  app.set_version_flag("--version", version_line());
  app.require_subcommand(1);
  app.footer("Exit codes: 0 ok, 1 simulation failed, 2 bad input or usage.");

  std::string case_file, output = "out.h5";
  std::vector<std::string> overrides;
  bool quiet = false;
  std::string summary_json;
  const char* summary_json_help = "Also write every figure of the summary (and the drive margins) as JSON";

  CLI::App* run_cmd = app.add_subcommand("run", "Simulate a case and write the results to HDF5");
  run_cmd->add_option("case", case_file, "Case file (TOML)")->required();
  run_cmd
      ->add_option("-o,--output", output,
                   "HDF5 result file (replaced when the run ends; written as OUT.partial until then)")
      ->capture_default_str();
  run_cmd->add_option("--set", overrides, "Override a case key: KEY.PATH=VALUE (repeatable)");
  run_cmd->add_flag("-q,--quiet", quiet, "No progress display");
  run_cmd->add_option("--summary-json", summary_json, summary_json_help);
  bool require_feasible = false;
  run_cmd->add_flag("--require-feasible", require_feasible,
                    "Exit 3 when the run's design does not meet its requirements and margins (docs/sizing.md)");

  CLI::App* info_cmd =
      app.add_subcommand("info", "Print the resolved robot, home pose, statics and singularity margins");
  info_cmd->add_option("case", case_file, "Case file (TOML)")->required();
  info_cmd->add_option("--set", overrides, "Override a case key: KEY.PATH=VALUE (repeatable)");
  info_cmd->add_option("--summary-json", summary_json, summary_json_help);

  CLI::App* drift_cmd =
      app.add_subcommand("drift", "Run a case under each formulation and compare constraint drift, accuracy and cost");
  std::string drift_output = "drift.h5", formulations;
  double duration = 0;
  drift_cmd->add_option("case", case_file, "Case file (TOML)")->required();
  drift_cmd->add_option("-o,--output", drift_output, "HDF5 file: one group per formulation and /drift_table")
      ->capture_default_str();
  drift_cmd->add_option("--summary-json", summary_json, summary_json_help);
  drift_cmd->add_option(
      "--formulations", formulations,
      "Comma-separated list (default: all): " + deltasim::name_list(deltasim::kFormulationNames, ","));
  drift_cmd->add_option("--duration", duration, "Override simulation.duration [s]");
  drift_cmd->add_option("--set", overrides, "Override a case key: KEY.PATH=VALUE (repeatable)");

  CLI::App* inverse_cmd =
      app.add_subcommand("inverse", "Inverse dynamics along the case's planned trajectory (report control procedure)");
  std::string inverse_output = "inverse.h5";
  inverse_cmd->add_option("case", case_file, "Case file (TOML) with a [trajectory]")->required();
  inverse_cmd->add_option("-o,--output", inverse_output, "HDF5 file (run layout plus /state/a)")->capture_default_str();
  inverse_cmd->add_option("--set", overrides, "Override a case key: KEY.PATH=VALUE (repeatable)");
  inverse_cmd->add_option("--summary-json", summary_json, summary_json_help);

  CLI::App* workspace_cmd =
      app.add_subcommand("workspace", "Map the reachable workspace of the case's robot on a grid into HDF5");
  std::string workspace_output = "workspace.h5";
  int resolution = deltasim::kDefaultWorkspaceResolution;
  workspace_cmd->add_option("case", case_file, "Case file (TOML)")->required();
  workspace_cmd->add_option("-o,--output", workspace_output, "HDF5 file (docs/workspace.md)")->capture_default_str();
  workspace_cmd
      ->add_option("--resolution", resolution,
                   fmt::format("Grid points per axis, 2 to {}", deltasim::kMaxWorkspaceResolution))
      ->capture_default_str();
  workspace_cmd->add_option("--set", overrides, "Override a case key: KEY.PATH=VALUE (repeatable)");

  CLI::App* compare_cmd =
      app.add_subcommand("compare", "Tube comparison of a run against a reference run (exit 0 pass, 1 fail, 2 error)");
  std::string run_file, reference_file, tolerance_file, report;
  std::vector<std::string> signals;
  deltasim::TubeTolerance tube;
  compare_cmd->add_option("run", run_file, "HDF5 run to check")->required();
  compare_cmd->add_option("reference", reference_file, "HDF5 reference run")->required();
  compare_cmd->add_option("--signals", signals,
                          "Datasets or columns to compare (state/q, state/q:phi1); default all but solver/*");
  compare_cmd->add_option("--relative", tube.relative, "Tolerance relative to |reference|")->capture_default_str();
  compare_cmd->add_option("--range", tube.range, "Tolerance relative to the reference's range")->capture_default_str();
  compare_cmd->add_option("--absolute", tube.absolute, "Absolute tolerance in the signal's units")
      ->capture_default_str();
  compare_cmd->add_option("--time", tube.time, "Time tolerance relative to the reference's time span")
      ->capture_default_str();
  compare_cmd->add_option("--tolerances", tolerance_file, "TOML file with [default] and [signal.\"NAME\"] tolerances");
  compare_cmd->add_option("--report", report, "Write time, reference, actual, low, high, violation (.csv or .h5)");

  CLI::App* sweep_cmd = app.add_subcommand(
      "sweep", "Run a design study (grid, zipped, random or Latin-hypercube points) into one study file");
  std::string study_file, sweep_case, sweep_output = "study.h5";
  std::vector<std::string> vary;
  StudyRunOptions study_options;
  sweep_cmd->add_option("study", study_file, "Study file (TOML, docs/studies.md)");
  sweep_cmd->add_option("--case", sweep_case, "Base case for a quick grid with --vary");
  sweep_cmd->add_option("--vary", vary, "KEY=V1,V2,...: a grid axis (repeatable: the full grid)");
  sweep_cmd->add_option("-o,--output", sweep_output, "HDF5 study file")->capture_default_str();
  // The options a study run takes (sweep and size alike).
  auto study_run_options = [&study_options](CLI::App* cmd) {
    cmd->add_option("-j,--jobs", study_options.threads, "Threads (default: every core)");
    cmd->add_flag("--resume", study_options.resume,
                  "Keep the finished runs of an interrupted study file and run the rest");
    cmd->add_option("--csv", study_options.csv, "Also write the table as CSV");
    cmd->add_flag("-q,--quiet", study_options.quiet, "No progress display");
    cmd->add_flag("--no-wall-time", study_options.no_wall_time,
                  "Leave out /runs/wall_s: the file is then the same to the byte on any machine");
    cmd->add_option("--shard", study_options.shard,
                    "I/N: run only the points k with k % N == I into a shard file (batch job arrays)");
  };
  study_run_options(sweep_cmd);
  CLI::App* merge_cmd = sweep_cmd->add_subcommand("merge", "Combine the shard files of one study into its study file");
  std::vector<std::string> shard_files;
  std::string merge_output = "study.h5", merge_csv;
  merge_cmd->add_option("shards", shard_files, "Shard files (from --shard I/N)")->required();
  merge_cmd->add_option("-o,--output", merge_output, "HDF5 study file")->capture_default_str();
  merge_cmd->add_option("--csv", merge_csv, "Also write the table as CSV");

  CLI::App* size_cmd = app.add_subcommand("size",
                                          "Choose the motor, gearbox and ratio from catalogues: prune by the plan, "
                                          "simulate the rest, rank (docs/sizing.md)");
  std::string size_case, size_output = "size.h5", size_ratios = "auto";
  std::vector<std::string> size_vary;
  deltasim::SizeOptions search;
  bool no_prune = false;
  size_cmd->add_option("case", size_case, "Case file with drives and a trajectory")->required();
  size_cmd->add_option("--motors", search.motors, "Motor catalogue (TOML [[motor]]; default: the bundled one)");
  size_cmd->add_option("--gearboxes", search.gearboxes,
                       "Gearbox catalogue (TOML [[gearbox]]; default: the bundled one)");
  size_cmd->add_option("--ratios", size_ratios, "auto (every ratio each gearbox offers) or N1,N2,...")
      ->capture_default_str();
  size_cmd->add_option("--vary", size_vary, "KEY=V1,V2,...: every design at each point of this grid (repeatable)");
  std::vector<std::string> size_set;
  size_cmd->add_option("--set", size_set, "KEY=VALUE: a case value for every design (repeatable)");
  size_cmd->add_option("--objective", search.objective, "mass, price, rotor_inertia, temperature or margin")
      ->capture_default_str();
  size_cmd->add_option("--top", search.top, "Designs printed")->capture_default_str();
  size_cmd->add_flag("--no-prune", no_prune, "Simulate every combination, also those whose plan already fails");
  size_cmd->add_option("-o,--output", size_output, "HDF5 size file (a study file with /ranking)")
      ->capture_default_str();
  study_run_options(size_cmd);

  CLI::App* recover_cmd = app.add_subcommand(
      "recover", "Bring a killed run's OUT.partial back to its last checkpoint (plays back OUT.partial.journal)");
  std::vector<std::string> recover_files;
  recover_cmd->add_option("files", recover_files, "Files a killed deltasim was writing (OUT.partial)")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (const std::string unknown = unknown_subcommand(app, argc, argv); !unknown.empty()) {
      std::cerr << "deltasim: " << unknown << "\n";
      return kExitBadInput;
    }
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }

  try {
    if (*run_cmd) return run(case_file, overrides, output, quiet, summary_json, require_feasible);
    if (*compare_cmd) {
      const bool custom = compare_cmd->count("--relative") + compare_cmd->count("--range") +
                              compare_cmd->count("--absolute") + compare_cmd->count("--time") >
                          0;
      deltasim::CompareRequest request{run_file, reference_file, {}, tolerance_file, signals, report};
      if (custom) request.tolerance = tube;
      return compare(request);
    }
    if (*inverse_cmd) return inverse(case_file, overrides, inverse_output, summary_json);
    if (*workspace_cmd) return workspace(case_file, overrides, workspace_output, resolution);
    if (*drift_cmd) return drift(case_file, overrides, drift_output, formulations, duration, summary_json);
    if (*recover_cmd) return recover(recover_files);
    if (*merge_cmd) return sweep_merge(shard_files, merge_output, merge_csv);
    if (*sweep_cmd) return sweep(study_file, sweep_case, vary, sweep_output, study_options);
    if (*size_cmd) {
      search.vary = size_vary;
      search.set = size_set;
      search.prune = !no_prune;
      search.threads = study_options.threads;
      search.ratios = parse_ratios(size_ratios);
      return size(size_case, search, size_output, study_options);
    }
    if (*info_cmd) {
      const deltasim::CaseConfig config = deltasim::load_case(case_file, overrides);
      deltasim::cli::refuse_summary_path(summary_json, config, "");
      std::cout << deltasim::robot_report(config);
      std::optional<deltasim::RunSummary> plan;  // computed once, for the printout and the JSON
      if (config.drive.mode != deltasim::DriveMode::none && config.trajectory.kind != deltasim::TrajectoryKind::none) {
        plan = deltasim::run_inverse(config).sizing;
        std::cout << "sizing      along the planned trajectory (inverse dynamics; docs/sizing.md):\n";
        print_lines(deltasim::summary_printout(*plan, {false, true, true, 0.0}, kSizingLines));
      }
      if (!summary_json.empty())
        deltasim::cli::write_summary_json(summary_json,
                                          deltasim::cli::info_summary_json(config, plan ? &*plan : nullptr));
      return kExitOk;
    }
  } catch (const deltasim::Error& e) {
    std::cerr << "deltasim: " << e.what() << "\n";
    return e.exit_code();
  } catch (const std::exception& e) {
    std::cerr << "deltasim: " << e.what() << "\n";
    return kExitFailed;
  }
  return kExitBadInput;
}
