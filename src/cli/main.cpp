// deltasim command line: a thin front end over the library.
// Exit codes: 0 ok, 1 simulation failed, 2 bad input or usage.
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "deltasim/config/case_file.hpp"
#include "deltasim/output/hdf5_writer.hpp"
#include "deltasim/simulation/drift_study.hpp"
#include "deltasim/simulation/robot_report.hpp"
#include "deltasim/simulation/simulate.hpp"
#include "deltasim/version.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitBadInput = 2;

/// Progress on a terminal for runs longer than a second; silent otherwise.
class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled && isatty(STDERR_FILENO)) {}
  void operator()(double t, long steps, double h) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - start_ < std::chrono::seconds(1) || now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    shown_ = true;
    std::fprintf(stderr, "\r  t = %.6g s   steps %ld   h = %.3e s   ", t, steps, h);
    std::fflush(stderr);
  }
  ~Progress() {
    if (shown_) std::fprintf(stderr, "\r%60s\r", "");
  }

 private:
  bool enabled_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), last_{};
};

std::string summary_line(const deltasim::CaseConfig& c, const deltasim::RunSummary& r, const std::string& out) {
  return fmt::format(
      "{}: {} at t = {:.6g} s: {} steps, {} residual and {} Jacobian evaluations, max |g| {:.2e} m^2, "
      "max |G v| {:.2e} m^2/s, max energy error {:.2e} J, wall {:.1f} ms -> {}",
      c.name, r.complete ? "complete" : "INCOMPLETE", r.t_end, r.stats.steps, r.stats.residual_evals,
      r.stats.jacobian_evals, r.max_constraint, r.max_constraint_velocity, r.max_energy_error, r.wall_seconds * 1e3, out);
}

int run(const std::string& case_file, const std::vector<std::string>& overrides, const std::string& output, bool quiet) {
  const deltasim::CaseConfig config = deltasim::load_case(case_file, overrides);
  deltasim::Hdf5Writer writer(output, config);
  deltasim::RunSummary summary;
  {
    Progress progress(!quiet);
    summary = deltasim::simulate(config, &writer, [&](double t, long n, double h) { progress(t, n, h); });
  }
  writer.finish(summary);
  std::cout << summary_line(config, summary, output) << std::endl;
  if (!summary.complete) std::cerr << "deltasim: simulation failed: " << summary.failure << "\n";
  return summary.complete ? kExitOk : kExitFailed;
}

int drift(const std::string& case_file, std::vector<std::string> overrides, const std::string& output,
          const std::string& formulations, double duration) {
  if (duration > 0) overrides.push_back(fmt::format("simulation.duration={}", duration));
  const deltasim::CaseConfig config = deltasim::load_case(case_file, overrides);
  std::vector<deltasim::FormulationKind> kinds;
  try {
    kinds = deltasim::parse_formulation_list(formulations);
  } catch (const std::invalid_argument& e) {
    throw deltasim::CaseError(std::string("--formulations: ") + e.what());
  }
  deltasim::Hdf5File file(output);
  deltasim::write_case_attributes(file.id(), config);
  const auto rows = deltasim::run_drift_study(config, kinds, &file);
  std::cout << fmt::format("{}: drift study over {} s -> {}\n", config.name,
                           config.simulation.duration, output)
            << deltasim::format_drift_table(rows);
  const bool all = std::all_of(rows.begin(), rows.end(), [](const auto& r) { return r.complete; });
  return all ? kExitOk : kExitFailed;
}

}  // namespace

int main(int argc, char** argv) {
  // zlib (HDF5's deflate filter) allocates and frees ~300 KB per chunk it compresses: keep that
  // memory in the process instead of mapping and unmapping it each time (page faults dominated
  // short runs).
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  CLI::App app{"deltasim: dynamics of 3-DOF Delta parallel robots (index-reduced DAE, SUNDIALS IDA)"};
  app.set_version_flag("--version", std::string("deltasim ") + deltasim::kVersion);
  app.require_subcommand(1);
  app.footer("Exit codes: 0 ok, 1 simulation failed, 2 bad input or usage.");

  std::string case_file, output = "out.h5";
  std::vector<std::string> overrides;
  bool quiet = false;

  CLI::App* run_cmd = app.add_subcommand("run", "Simulate a case and write the results to HDF5");
  run_cmd->add_option("case", case_file, "Case file (TOML)")->required();
  run_cmd->add_option("-o,--output", output, "HDF5 result file (overwritten if it exists)")->capture_default_str();
  run_cmd->add_option("--set", overrides, "Override a case key: KEY.PATH=VALUE (repeatable)");
  run_cmd->add_flag("-q,--quiet", quiet, "No progress display");

  CLI::App* info_cmd = app.add_subcommand("info", "Print the resolved robot, home pose, statics and singularity margins");
  info_cmd->add_option("case", case_file, "Case file (TOML)")->required();
  info_cmd->add_option("--set", overrides, "Override a case key: KEY.PATH=VALUE (repeatable)");

  CLI::App* drift_cmd = app.add_subcommand("drift", "Run a case under each formulation and compare constraint drift, accuracy and cost");
  std::string drift_output = "drift.h5", formulations;
  double duration = 0;
  drift_cmd->add_option("case", case_file, "Case file (TOML)")->required();
  drift_cmd->add_option("-o,--output", drift_output, "HDF5 file: one group per formulation and /drift_table")->capture_default_str();
  drift_cmd->add_option("--formulations", formulations, "Comma-separated list (default: all): index1,baumgarte,ggl,minimal,projection");
  drift_cmd->add_option("--duration", duration, "Override simulation.duration [s]");
  drift_cmd->add_option("--set", overrides, "Override a case key: KEY.PATH=VALUE (repeatable)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }

  try {
    if (*run_cmd) return run(case_file, overrides, output, quiet);
    if (*drift_cmd) return drift(case_file, overrides, drift_output, formulations, duration);
    if (*info_cmd) {
      std::cout << deltasim::robot_report(deltasim::load_case(case_file, overrides));
      return kExitOk;
    }
  } catch (const deltasim::CaseError& e) {
    std::cerr << "deltasim: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const deltasim::OutputError& e) {
    std::cerr << "deltasim: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "deltasim: " << e.what() << "\n";
    return kExitFailed;
  }
  return kExitBadInput;
}
