#pragma once
// The schema of a case file, one reader per section (docs/case-format.md): each reads its keys
// through a Section, checks their values and ranges, and fills its part of the CaseConfig.
// parse_case (case_file.cpp) calls them in the order of the format and runs the checks across
// sections. Internal to src/config.
#include <filesystem>

#include "case_section.hpp"
#include "deltasim/config/case_config.hpp"

namespace deltasim::case_reader {

// Physical ranges of the case's keys (docs/case-format.md): generous for any Delta robot, but
// they keep 1e308 or 5e-324 from reaching the model, where they end in misleading solver errors.
inline constexpr double kMinLength = 1e-3, kMaxLength = 10;  // m
inline constexpr double kMinMass = 1e-4, kMaxMass = 1e4;     // kg
inline constexpr double kMaxStiffness = 1e7;                 // N m/rad
inline constexpr double kMaxDamping = 1e6;                   // N m s/rad
inline constexpr double kMaxCurrent = 1e4;                   // A
inline constexpr double kMaxVoltage = 1e4;                   // V
inline constexpr double kPi = 3.14159265358979323846;

// system_case_file.cpp: the `system` key ("delta" when absent), one of system_names().
std::string read_system(Section& root);

// case_schema_robot.cpp
void read_robot(Section s, RobotConfig& r);
void read_model(Section s, ModelConfig& m);
void read_initial(Section s, InitialConfig& initial);

// case_schema_drive.cpp
void read_drive(Section s, DriveConfig& d);

// case_schema_catalog.cpp: drive.motor.catalog and drive.gearbox.catalog, the named entries'
// keys written into `doc` (before read_drive); `base_dir` resolves drive.catalog_file.
/// Returns the catalogue file read (empty: the bundled ones, or none).
std::string name_catalog_entries(toml::table& doc, Origin& origin, const std::filesystem::path& base_dir);

// case_schema_input.cpp: `base_dir` resolves a relative torque-table path.
void read_input(Section s, InputConfig& in, const std::filesystem::path& base_dir);

// case_schema_solver.cpp
void read_solver(Section s, SolverConfig& c);

// case_schema_trajectory.cpp
void read_trajectory(Section s, TrajectoryConfig& c);

// case_schema_run.cpp: the margins, the duration, and the sampling (checked against `duration`).
void read_safety(Section s, SafetyConfig& safety);
void read_simulation(Section s, SimulationConfig& simulation);
void read_requirements(Section s, RequirementsConfig& requirements);
void read_output(Section s, OutputConfig& output, double duration);

}  // namespace deltasim::case_reader
