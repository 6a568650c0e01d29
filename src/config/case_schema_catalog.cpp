// A case that names catalogue entries instead of giving the numbers (docs/sizing.md):
// drive.motor.catalog = "LV400" and drive.gearbox.catalog = "PG60" (or an array of one name per
// arm), from drive.catalog_file (relative to the case; default: the bundled catalogues). The
// entries' keys are written into the case before [drive] is read, as if the file gave them, so
// that the same ranges and rules judge them and the run file records the resolved numbers; a
// key the case gives as well is refused, and an error in an entry's number is reported at the
// name that brought it.
#include <algorithm>
#include <array>

#include <fmt/format.h>

#include "case_schema.hpp"
#include "deltasim/config/catalog.hpp"

namespace deltasim::case_reader {
namespace {

/// The table at `path` (dotted) in `doc`, made where missing; a value where a table belongs is
/// an error at it.
toml::table& table_at(toml::table& doc, const std::vector<std::string>& path, const Origin& origin) {
  toml::table* t = &doc;
  std::string at;
  for (const std::string& part : path) {
    if (!t->contains(part)) t->insert_or_assign(part, toml::table{});
    if (!t->get(part)->is_table())
      Section(t, at, origin).fail(part, "expected a table (a catalogue entry sets keys in it)");
    t = t->get(part)->as_table();
    at = at.empty() ? part : at + "." + part;
  }
  return *t;
}

}  // namespace

std::string name_catalog_entries(toml::table& doc, Origin& origin, const std::filesystem::path& base_dir) {
  Section drive = Section(&doc, "", origin).sub("drive");
  Section motor = drive.sub("motor"), gearbox = drive.sub("gearbox");
  const auto motors = motor.per_motor_string("catalog"), gearboxes = gearbox.per_motor_string("catalog");
  const auto file = drive.string("catalog_file");
  if (!motors && !gearboxes) {
    if (file) drive.fail("catalog_file", "names no entry: give drive.motor.catalog or drive.gearbox.catalog");
    return "";
  }
  Catalog catalog;
  std::filesystem::path p;
  try {
    if (file) {
      p = *file;
      if (p.is_relative()) p = base_dir / p;
      catalog = load_catalog(p);
    } else {
      catalog = bundled_motor_catalog();
      catalog.gearboxes = bundled_gearbox_catalog().gearboxes;
      catalog.source = "the bundled catalogues (cases/catalogs/)";
    }
  } catch (const CatalogError& e) {
    drive.fail("catalog_file", e.what());
  }
  for (const auto& [names, kind, section] :
       {std::tuple{motors, "motor", &motor}, std::tuple{gearboxes, "gearbox", &gearbox}}) {
    if (!names) continue;
    const std::vector<CatalogEntry>& entries = std::string(kind) == "motor" ? catalog.motors : catalog.gearboxes;
    std::array<const CatalogEntry*, 3> arm{};
    for (int i = 0; i < 3; ++i) {
      for (const CatalogEntry& e : entries)
        if (e.name == (*names)[static_cast<std::size_t>(i)]) arm[static_cast<std::size_t>(i)] = &e;
      if (!arm[static_cast<std::size_t>(i)]) {
        std::vector<std::string> known;
        for (const CatalogEntry& e : entries) known.push_back(e.name);
        section->fail("catalog",
                      fmt::format("{}no {} named \"{}\" in {} (entries: {})", section->arm_prefix("catalog", i), kind,
                                  (*names)[static_cast<std::size_t>(i)], catalog.source, fmt::join(known, ", ")));
      }
    }
    const std::string brought_by =
        fmt::format("drive.{}.catalog = \"{}\" ({}:{})", kind, arm[0]->name, catalog.source, arm[0]->line);
    for (const auto& entry_key : arm[0]->keys) {
      const std::string& key = entry_key.first;  // (a structured binding cannot be captured in C++20)
      // One value for every arm, or one per arm where the arms' entries differ.
      std::array<double, 3> v{};
      for (int i = 0; i < 3; ++i) {
        const auto& keys = arm[static_cast<std::size_t>(i)]->keys;
        const auto it = std::find_if(keys.begin(), keys.end(), [&](const auto& kv) { return kv.first == key; });
        if (it == keys.end())
          section->fail("catalog", fmt::format("the arms' entries do not all give {} (set it for every arm)", key));
        v[static_cast<std::size_t>(i)] = it->second;
      }
      std::vector<std::string> parts;
      for (std::size_t from = 0, dot; from <= key.size(); from = dot + 1) {
        dot = std::min(key.find('.', from), key.size());
        parts.push_back(key.substr(from, dot - from));
      }
      const std::string leaf = parts.back();
      parts.pop_back();
      toml::table& t = table_at(doc, parts, origin);
      const std::string conflict =
          fmt::format("given with drive.{}.catalog, whose entry sets it: give one of them", kind);
      if (const auto element = origin.elements.find(key); element != origin.elements.end())
        throw CaseError(fmt::format("{}: {}: {}", element->second.front().where, key, conflict));
      if (t.contains(leaf)) Section(&t, key.substr(0, key.rfind('.')), origin).fail(leaf, conflict);
      const bool alike = v[0] == v[1] && v[1] == v[2];
      if (alike) {
        t.insert_or_assign(leaf, v[0]);
      } else {
        if (key == "drive.current_loop.current_limit")
          section->fail("catalog", "the arms' entries give different current limits; the drives have one");
        t.insert_or_assign(leaf, toml::array{v[0], v[1], v[2]});
      }
      origin.overrides.emplace(key, brought_by);  // an error in it is reported at the name that brought it
    }
  }
  return p.string();
}

}  // namespace deltasim::case_reader
