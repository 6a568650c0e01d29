// Case files of the other mechanical systems (system_case.hpp): the TOML parsed, the --set
// arguments merged in as for a Delta case, and the sections they share with it read by the same
// schema readers.
#include "deltasim/config/system_case.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include "case_overrides.hpp"
#include "case_schema.hpp"
#include "case_section.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/config/toml_bounds.hpp"
#include "deltasim/model/bundled_systems.hpp"

namespace deltasim {

namespace {

using case_reader::Origin;
using case_reader::Section;

}  // namespace

namespace case_reader {

std::string read_system(Section& root) {
  const std::string system = root.string("system").value_or("delta");
  std::vector<std::pair<std::string, std::string>> choices;
  for (const std::string& name : system_names()) choices.emplace_back(name, name);
  return root.pick("system", system, choices);
}

}  // namespace case_reader

const std::vector<std::string>& system_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> all = {"delta"};
    for (const std::string& name : bundled_system_names()) all.push_back(name);
    return all;
  }();
  return names;
}

std::string case_system(const std::string& text, const std::string& source, const std::vector<std::string>& overrides) {
  Origin origin{source, {}, {}, {}, {}, {}};
  toml::table doc = case_reader::parse_document(text, source, overrides, origin);
  Section root(&doc, "", origin);
  return case_reader::read_system(root);
}

std::string case_system_of_file(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  return case_system(read_toml_file_as<CaseError>(file, "case file"), file.string(), overrides);
}

SystemCaseConfig parse_system_case(const std::string& text, const std::string& source,
                                   const std::vector<std::string>& overrides) {
  Origin origin{source, {}, {}, {}, {}, {}};
  toml::table doc = case_reader::parse_document(text, source, overrides, origin);
  SystemCaseConfig c;
  c.source = source;
  c.text = text;
  c.overrides = overrides;
  Section root(&doc, "", origin);
  c.name = root.string("name").value_or(std::filesystem::path(source).stem().string());
  c.system = case_reader::read_system(root);
  if (c.system == "delta") root.fail("system", "names the Delta robot: its case is read by parse_case");
  // The Delta's sections describe a robot this system is not: an unknown key here (a study
  // varying one fails every point, so it stops).
  for (const char* delta_only : {"robot", "model", "initial", "drive", "input", "trajectory", "safety", "requirements"})
    if (root.has(delta_only)) try {
        root.fail(delta_only, fmt::format("is a Delta robot key, not one of system {} (its case has name, system, "
                                          "[solver], [simulation] and [output])",
                                          c.system));
      } catch (const CaseError& e) {
        throw UnknownCaseKey(e.what());
      }
  // ARKODE first: the solver's own reader would ask for minimal, which no such system has.
  if (const toml::node* integrator = doc.at_path("solver.integrator").node();
      integrator && integrator->value<std::string>() == std::string("arkode"))
    root.sub("solver").fail("integrator",
                            fmt::format("arkode integrates the Delta's task-space ODE only; system {} runs "
                                        "on ida",
                                        c.system));
  case_reader::read_solver(root.sub("solver"), c.solver);
  if (c.solver.formulation == FormulationKind::minimal)
    root.sub("solver").fail("formulation", fmt::format("minimal is the Delta's task-space ODE; system {} has no such "
                                                       "coordinates (use index1, baumgarte, projection or ggl)",
                                                       c.system));

  case_reader::read_simulation(root.sub("simulation"), c.simulation);
  case_reader::read_output(root.sub("output"), c.output, c.simulation.duration);
  root.finish();
  case_reader::check_elements_applied(origin);
  return c;
}

SystemCaseConfig load_system_case(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  return parse_system_case(read_toml_file_as<CaseError>(file, "case file"), file.string(), overrides);
}

}  // namespace deltasim
