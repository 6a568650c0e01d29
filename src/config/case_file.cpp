// The case-file compiler's top level: parse the TOML, merge the --set arguments into it (each
// remembered, so that errors name it), read the sections in the format's order (their schema is
// in case_schema_*.cpp), and run the checks that span sections or need the model.
#include "deltasim/config/case_file.hpp"

#include <set>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "case_schema.hpp"
#include "case_section.hpp"
#include "deltasim/config/case_validation.hpp"
#include "deltasim/config/toml_bounds.hpp"

namespace deltasim {

namespace {

using case_reader::Origin;
using case_reader::Section;

/// An argument as shown in messages: control characters escaped, long ones shortened.
std::string shown(const std::string& arg) {
  constexpr std::size_t kShown = 100;
  std::string out;
  for (const char c : arg.substr(0, kShown)) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n') out += "\\n";
    else if (c == '\t') out += "\\t";
    else if (u < 0x20 || u == 0x7f) out += fmt::format("\\x{:02x}", u);
    else out += c;
  }
  return arg.size() > kShown ? out + "..." : out;
}

/// "solver.rtol=1e-6" for `--set solver={rtol=1e-6}`: the table's first key spelt out, with its
/// value as typed (`text` is what was parsed, "v = VALUE").
std::string one_key_example(std::string path, const toml::table& table, const std::string& text) {
  for (const toml::table* t = &table;;) {
    if (t->empty()) return path + ".KEY=VALUE";
    const auto first = t->begin();
    const toml::node& node = first->second;
    path.append(".").append(first->first.str());
    if (const toml::table* sub = node.as_table()) {
      t = sub;
      continue;
    }
    const toml::source_region& r = node.source();
    if (r.begin.line != 1 || r.end.line != 1 || r.end.column <= r.begin.column) return path + "=VALUE";
    return path + "=" + text.substr(r.begin.column - 1, r.end.column - r.begin.column);
  }
}

/// Apply "a.b.c=value" to the document: the value is read as TOML, or taken as a bare string.
/// One argument sets one key: anything that would set more (a newline, a table) is refused.
void apply_override(toml::table& doc, const std::string& arg, Origin& origin) {
  const std::string where = "--set " + shown(arg);
  // A newline would let one argument set several keys (or silently drop the rest).
  for (const char c : arg)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      throw CaseError(fmt::format("{}: contains {}: give one KEY.PATH=VALUE per --set", where,
                                  c == '\n' ? "a newline" : c == '\r' ? "a carriage return" : c == '\t' ? "a tab" : "a control character"));
  const auto eq = arg.find('=');
  if (eq == std::string::npos || eq == 0) throw CaseError(fmt::format("{}: expected KEY.PATH=VALUE", where));
  std::string path = arg.substr(0, eq);
  const std::string value = arg.substr(eq + 1);
  // KEY[i]: one element of a key with a value per chain or arm (applied by its reader).
  std::optional<int> element;
  if (path.back() == ']') {
    const std::size_t open = path.rfind('[');
    const bool valid = open != std::string::npos && open > 0 && path[open - 1] != '.' && open + 3 == path.size() &&
                       path[open + 1] >= '0' && path[open + 1] <= '2';
    if (!valid)
      throw CaseError(fmt::format("{}: '{}': one element of a key is KEY[0], KEY[1] or KEY[2] (chain or arm 1, 2 or 3)",
                                  where, shown(path)));
    element = path[open + 1] - '0';
    path.resize(open);
  }
  if (path.find_first_of("[]") != std::string::npos)
    throw CaseError(fmt::format("{}: '{}': brackets only at the end, for one element (KEY[0], KEY[1], KEY[2])", where,
                                shown(arg.substr(0, eq))));
  // Split by hand: getline would drop a trailing empty part ("solver." would read as "solver").
  std::vector<std::string> parts;
  for (std::size_t begin = 0;;) {
    const std::size_t dot = path.find('.', begin);
    parts.push_back(path.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin));
    if (parts.back().empty()) throw CaseError(fmt::format("{}: empty key in '{}'", where, shown(path)));
    if (dot == std::string::npos) break;
    begin = dot + 1;
  }
  const int depth = static_cast<int>(parts.size());
  if (depth > kMaxTomlDepth) throw CaseError(fmt::format("{}: the key path has more than {} parts", where, kMaxTomlDepth));
  const std::string text = "v = " + value;
  // The value sits below the key path ("v" stands for its last part): together they get the
  // same bound as a case file.
  if (auto deep = find_deep_nesting(text, depth - 1))
    throw CaseError(fmt::format("{}: {}", where, deep->description));
  toml::table* t = &doc;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    toml::node* n = t->get(parts[i]);
    if (!n) n = &t->insert_or_assign(parts[i], toml::table{}).first->second;
    t = n->as_table();
    if (!t) throw CaseError(fmt::format("{}: '{}' is not a table", where, parts[i]));
  }
  origin.overrides[path] = where;
  origin.override_order.push_back(path);
  toml::table parsed;
  bool bare = false;
  try {
    parsed = toml::parse(text);
  } catch (const toml::parse_error&) {
    bare = true;
  }
  if (element) {
    if (bare) parsed.insert_or_assign("v", value);
    if (parsed["v"].is_table() || parsed["v"].is_array())
      throw CaseError(fmt::format("{}: one element takes one value", where));
    origin.elements[path].push_back({*element, std::move(parsed), where});
    return;
  }
  origin.elements.erase(path);  // the whole key replaces any element set before it
  if (bare) {
    t->insert_or_assign(parts.back(), value);  // a bare word: a string
    return;
  }
  // A table would replace every key of the case's table, not just the one named.
  if (const toml::table* table = parsed["v"].as_table())
    throw CaseError(fmt::format("{}: --set takes one key: use --set {}", where, one_key_example(path, *table, text)));
  parsed["v"].visit([&](auto&& node) { t->insert_or_assign(parts.back(), node); });
}

}  // namespace

CaseConfig parse_case(const std::string& text, const std::string& source, const std::vector<std::string>& overrides) {
  Origin origin{source, {}, {}, {}, {}, {}};
  if (auto deep = find_deep_nesting(text)) throw CaseError(fmt::format("{}:{}: {}", source, deep->line, deep->description));
  toml::table doc;
  try {
    doc = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw CaseError(fmt::format("{}:{}:{}: syntax error: {}", source, e.source().begin.line, e.source().begin.column,
                                e.description()));
  }
  for (const auto& arg : overrides) apply_override(doc, arg, origin);

  CaseConfig c;
  c.source = source;
  c.text = text;
  c.overrides = overrides;
  const std::filesystem::path base_dir = std::filesystem::path(source).parent_path();
  Section root(&doc, "", origin);
  c.name = root.string("name").value_or(std::filesystem::path(source).stem().string());
  case_reader::read_robot(root.sub("robot"), c.robot);
  case_reader::read_model(root.sub("model"), c.model);
  case_reader::read_initial(root.sub("initial"), c.initial);
  if (std::string catalog = case_reader::name_catalog_entries(doc, origin, base_dir); !catalog.empty())
    c.files.push_back(std::move(catalog));
  case_reader::read_drive(root.sub("drive"), c.drive);
  if (c.drive.mode != DriveMode::none && doc.contains("input"))
    root.sub("input").fail("", fmt::format("the drives (drive.mode = {}) drive the arms: remove [input] or set drive.mode = \"none\"",
                                           to_string(c.drive.mode)), {"drive.mode"});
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
    root.sub("drive").sub("position_loop").fail("sample_rate", "gives more than 1e8 controller samples over simulation.duration",
                                                {"simulation.duration"});
  if (c.input.sample_rate * c.simulation.duration > 1e8)
    root.sub("input").fail("sample_rate", "gives more than 1e8 controller samples over simulation.duration",
                           {"simulation.duration"});
  case_reader::read_output(root.sub("output"), c.output, c.simulation.duration);
  root.finish();
  for (const auto& [path, elements] : origin.elements) {
    if (origin.elements_read.count(path)) continue;
    std::vector<std::string> known(origin.known.begin(), origin.known.end());
    const std::string near = nearest(path, known);
    // A key problem, as an unknown key is: every point of a study varying it would fail.
    throw UnknownCaseKey(origin.known.count(path)
                        ? fmt::format("{}: {}: takes one value, not one per chain or arm: set it without [{}]",
                                      elements.front().where, path, elements.front().index)
                        : fmt::format("{}: {}: unknown key{}", elements.front().where, path,
                                      near.empty() ? "" : fmt::format("; did you mean '{}'?", near)));
  }

  // Checks that need the model: the pose must assemble and stay clear of singularities, and so
  // must every point of a planned trajectory.
  // The pose and the path follow from several sections' values: one set by --set is reported
  // at its argument.
  if (c.trajectory.carry_payload && !(c.robot.payload_mass > 0)) {
    Section s = Section(&doc, "", origin).sub("trajectory");
    s.fail("carry_payload", "robot.payload_mass is 0: there is nothing to pick (give the payload's mass, or drop carry_payload)",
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
    const std::set<std::string> placing = {"trajectory.kind", "trajectory.waypoints", "trajectory.waypoints_phi",
                                           "trajectory.relative", "trajectory.lift", "trajectory.across",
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
