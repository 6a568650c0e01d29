#pragma once
// One simulation case: every layer's settings together, as the case-file compiler (config/)
// produces them or as code builds them (docs/api.md), plus how long to run and how often to sample.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "deltasim/enum_names.hpp"
#include "deltasim/formulation/solver_config.hpp"
#include "deltasim/model/actuation_config.hpp"
#include "deltasim/model/model.hpp"
#include "deltasim/model/robot_config.hpp"

namespace deltasim {

struct SimulationConfig {
  double duration = 1.0;  ///< [s]
};

/// The time series' filters. Off by default: shuffle and deflate shrink a run's doubles by a
/// third but cost twice the whole solve of report-pd (docs/bench/output.md); readers undo them
/// transparently, so a file's consumers see no difference either way.
enum class OutputCompression { none, deflate };
inline constexpr EnumNames<OutputCompression, 2> kCompressionNames{
    {{"none", OutputCompression::none}, {"deflate", OutputCompression::deflate}}};

struct OutputConfig {
  double interval = 1e-3;  ///< sample spacing [s]
  OutputCompression compression = OutputCompression::none;
};

/// What a run must achieve to be feasible (docs/sizing.md): the verdict of every run with drives.
struct RequirementsConfig {
  std::optional<double> tracking_error;  ///< max |phi - phi_ref| after settling [rad]; unset: not required
  std::optional<double> platform_error;  ///< max |p - p_ref| [m]; unset: not required
  double margin = 1.0;                   ///< every envelope margin (limit / need) at least this
  /// The tracking-error figures "after settling" leave out the first this many seconds: the
  /// reference's initial step (report-pd: 174 mrad at t = 3 ms) is not a tracking error [s].
  double settling_time = 0.05;
};

struct CaseConfig {
  std::string name;                    ///< case name (file stem unless given)
  std::string source;                  ///< path of the case file
  std::string text;                    ///< full case text, stored in the output
  std::vector<std::string> overrides;  ///< --set arguments applied, in order
  std::vector<std::string> files;      ///< the other files it reads (a torque table, a catalogue), resolved
  RobotConfig robot;
  ModelConfig model;
  InitialConfig initial;
  InputConfig input;
  DriveConfig drive;
  SolverConfig solver;
  SafetyConfig safety;
  TrajectoryConfig trajectory;
  SimulationConfig simulation;
  OutputConfig output;
  RequirementsConfig requirements;
};

/// The case file and every other file it reads: what no output may replace.
std::vector<std::filesystem::path> input_paths(const CaseConfig& config);

/// The case's robot (its robot and model settings) at the start: with robot.payload_mass unless
/// trajectory.carry_payload picks it later.
Model build_model(const CaseConfig& config);
/// The case's robot with the payload on the platform or not (trajectory.carry_payload).
Model build_model(const CaseConfig& config, bool carrying);

/// True when a controller is sampled (a held output jumps at every sample): the position loop of
/// the drives, or a feedback torque input (pd, tracking) with input.sample_rate.
bool sampled_control(const CaseConfig& config);

/// The solver settings the run uses: `integrator = automatic` becomes arkode on the task-space
/// ODE (formulation minimal, whatever `formulation` says) for sampled control, where it is faster
/// and far more accurate (docs/bench/sampled.md), and ida on `formulation` otherwise.
SolverConfig resolved_solver(const CaseConfig& config);

}  // namespace deltasim
