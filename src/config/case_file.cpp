// The case-file compiler's top level: parse the TOML, merge the --set arguments into it (each
// remembered, so that errors name it), read the sections in the format's order (their schema is
// in case_schema_*.cpp), and run the checks that span sections or need the model.
#include "deltasim/config/case_file.hpp"

#include <set>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "case_overrides.hpp"
#include "case_schema.hpp"
#include "case_section.hpp"
#include "deltasim/config/case_validation.hpp"
#include "deltasim/config/system_case.hpp"
#include "deltasim/config/toml_bounds.hpp"

namespace deltasim {

using case_reader::Origin;
using case_reader::Section;

CaseConfig parse_case(const std::string& text, const std::string& source, const std::vector<std::string>& overrides) {
  Origin origin{source, {}, {}, {}, {}, {}};
  toml::table doc = case_reader::parse_document(text, source, overrides, origin);

  CaseConfig c;
  c.source = source;
  c.text = text;
  c.overrides = overrides;
  const std::filesystem::path base_dir = std::filesystem::path(source).parent_path();
  Section root(&doc, "", origin);
  c.name = root.string("name").value_or(std::filesystem::path(source).stem().string());
  if (const std::string system = case_reader::read_system(root); system != "delta")
    root.fail("system", fmt::format("\"{}\" is not the Delta robot: `deltasim run` and `deltasim drift` take its case; "
                                    "this reads Delta cases only",
                                    system));
  case_reader::read_robot(root.sub("robot"), c.robot);
  case_reader::read_model(root.sub("model"), c.model);
  case_reader::read_initial(root.sub("initial"), c.initial);
  if (std::string catalog = case_reader::name_catalog_entries(doc, origin, base_dir); !catalog.empty())
    c.files.push_back(std::move(catalog));
  case_reader::read_drive(root.sub("drive"), c.drive);
  if (c.drive.mode != DriveMode::none && doc.contains("input"))
    root.sub("input").fail(
        "",
        fmt::format("the drives (drive.mode = {}) drive the arms: remove [input] or set drive.mode = \"none\"",
                    to_string(c.drive.mode)),
        {"drive.mode"});
  case_reader::read_input(root.sub("input"), c.input, base_dir);
  if (!c.input.table_file.empty()) c.files.push_back(c.input.table_file);
  case_reader::read_solver(root.sub("solver"), c.solver);
  // With drive states ARKODE integrates them implicitly: its additive methods have orders 3-5.
  // Checked where ARKODE runs (auto takes it for sampled control); elsewhere the key is not read.
  const bool arkode_runs = c.solver.integrator == IntegratorKind::arkode ||
                           (c.solver.integrator == IntegratorKind::automatic && sampled_control(c));
  if (arkode_runs && c.solver.arkode_order && drive_has_states(c.drive.mode) &&
      (*c.solver.arkode_order < 3 || *c.solver.arkode_order > 5))
    root.sub("solver").fail("arkode_order",
                            fmt::format("must be 3 to 5 with drive.mode = {} (ARKODE's additive methods: the drive's "
                                        "states are implicit), got {}",
                                        to_string(c.drive.mode), *c.solver.arkode_order),
                            {"drive.mode"});
  case_reader::read_trajectory(root.sub("trajectory"), c.trajectory);
  for (const MotorInputConfig& m : c.input.motors)
    if (m.kind == InputKind::tracking && c.trajectory.kind == TrajectoryKind::none)
      root.sub("input").fail("kind", "input kind tracking follows the planned trajectory: add a [trajectory] section");
  case_reader::read_safety(root.sub("safety"), c.safety);
  case_reader::read_simulation(root.sub("simulation"), c.simulation);
  case_reader::read_requirements(root.sub("requirements"), c.requirements);
  // Checks across sections, once the duration is known.
  if (c.drive.position_loop.sample_rate * c.simulation.duration > 1e8)
    root.sub("drive")
        .sub("position_loop")
        .fail("sample_rate", "gives more than 1e8 controller samples over simulation.duration",
              {"simulation.duration"});
  if (c.input.sample_rate * c.simulation.duration > 1e8)
    root.sub("input").fail("sample_rate", "gives more than 1e8 controller samples over simulation.duration",
                           {"simulation.duration"});
  // A tracking requirement judges the samples after settling: there must be some.
  if (c.requirements.tracking_error && !(c.requirements.settling_time < c.simulation.duration))
    root.sub("requirements")
        .fail("settling_time",
              fmt::format("{:g} s is not shorter than simulation.duration = {:g} s: requirements.tracking_error would "
                          "judge no sample",
                          c.requirements.settling_time, c.simulation.duration),
              {"simulation.duration"});
  case_reader::read_output(root.sub("output"), c.output, c.simulation.duration);
  root.finish();
  case_reader::check_elements_applied(origin);

  // Checks that need the model: the pose must assemble and stay clear of singularities, and so
  // must every point of a planned trajectory.
  // The pose and the path follow from several sections' values: one set by --set is reported
  // at its argument.
  if (c.trajectory.carry_payload && !(c.robot.payload_mass > 0)) {
    Section s = Section(&doc, "", origin).sub("trajectory");
    s.fail("carry_payload",
           "robot.payload_mass is 0: there is nothing to pick (give the payload's mass, or drop carry_payload)",
           {"robot.payload_mass"});
  }
  if (auto problem = check_initial_pose(c)) {
    Section s = Section(&doc, "", origin).sub("initial");
    s.fail(c.initial.phi ? "phi" : "position", *problem, {"robot", "model", "safety"});
  }
  if (auto problem = check_start_within_drive_limits(c)) {
    const std::string section = "drive.current_loop";
    Section s = Section(&doc, "", origin).sub("drive").sub("current_loop");
    s.fail(problem->key.substr(section.size() + 1), problem->message, {"robot", "initial"});
  }
  if (auto problem = check_planned_trajectory(c)) {
    Section s = Section(&doc, "", origin).sub("trajectory");
    // Named by a key that places the path, if a --set changed one (timing keys do not move
    // it); else by the key that defines the path.
    std::string key = c.trajectory.kind == TrajectoryKind::pick_and_place
                          ? "kind"
                          : (c.trajectory.waypoints.empty() ? "waypoints_phi" : "waypoints");
    const std::set<std::string> placing = {"trajectory.kind",     "trajectory.waypoints", "trajectory.waypoints_phi",
                                           "trajectory.relative", "trajectory.lift",      "trajectory.across",
                                           "trajectory.direction"};
    for (auto it = origin.override_order.rbegin(); it != origin.override_order.rend(); ++it)
      if (placing.count(*it)) {
        key = it->substr(std::string("trajectory.").size());
        break;
      }
    s.fail(key, *problem, {"trajectory", "robot", "model", "initial", "safety"});
  }
  return c;
}

CaseConfig load_case(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  return parse_case(read_toml_file_as<CaseError>(file, "case file"), file.string(), overrides);
}

}  // namespace deltasim
