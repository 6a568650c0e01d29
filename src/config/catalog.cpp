#include "deltasim/config/catalog.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "bundled_catalogs.hpp"
#include "deltasim/config/toml_bounds.hpp"
#include "toml_number.hpp"

namespace deltasim {
namespace {

/// What an entry of each kind holds: its required and optional case keys (the entry's key, the
/// case key it sets), besides name, mass, price (and a gearbox's ratios).
struct EntryKeys {
  std::vector<std::pair<const char*, const char*>> required, optional;
};

const EntryKeys& motor_keys() {
  static const EntryKeys keys{{{"resistance", "drive.motor.resistance"},
                               {"inductance", "drive.motor.inductance"},
                               {"torque_constant", "drive.motor.torque_constant"},
                               {"back_emf_constant", "drive.motor.back_emf_constant"},
                               {"rotor_inertia", "drive.motor.rotor_inertia"},
                               {"rated_current", "drive.motor.rated_current"},
                               {"rated_torque", "drive.motor.rated_torque"},
                               {"peak_torque", "drive.motor.peak_torque"},
                               {"max_speed", "drive.motor.max_speed"},
                               {"winding_thermal_resistance", "drive.motor.winding_thermal_resistance"},
                               {"winding_time_constant", "drive.motor.winding_time_constant"},
                               {"housing_thermal_resistance", "drive.motor.housing_thermal_resistance"},
                               {"housing_time_constant", "drive.motor.housing_time_constant"},
                               {"max_winding_temperature", "drive.motor.max_winding_temperature"}},
                              // The amplifier that comes with the motor: its current limit.
                              {{"resistance_temperature", "drive.motor.resistance_temperature"},
                               {"current_limit", "drive.current_loop.current_limit"}}};
  return keys;
}

const EntryKeys& gearbox_keys() {
  static const EntryKeys keys{
      {{"efficiency", "drive.gearbox.efficiency"},
       {"viscous", "drive.gearbox.viscous"},
       {"coulomb", "drive.gearbox.coulomb"},
       {"inertia", "drive.gearbox.inertia"},
       {"rated_torque", "drive.gearbox.rated_torque"},
       {"peak_torque", "drive.gearbox.peak_torque"}},
      {{"coulomb_speed", "drive.gearbox.coulomb_speed"}, {"power_smoothing", "drive.gearbox.power_smoothing"}}};
  return keys;
}

class EntryReader {
 public:
  EntryReader(const toml::table& t, const std::string& source, const std::string& kind)
      : t_(t), source_(source), kind_(kind), line_(static_cast<int>(t.source().begin.line)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    const toml::node* n = key.empty() ? nullptr : t_.get(key);
    const auto line = n ? n->source().begin.line : t_.source().begin.line;
    const std::string entry = name_.empty() ? kind_ : fmt::format("{} '{}'", kind_, name_);
    throw CatalogError(fmt::format("{}:{}: {}{}{}", source_, line, entry, key.empty() ? "" : ": " + key, ": " + what));
  }
  int line() const { return line_; }
  std::string name() {
    const toml::node* n = t_.get("name");
    if (!n) fail("", "missing required key name");
    if (!n->is_string() || n->value<std::string>()->empty()) fail("name", "expected a non-empty string");
    name_ = *n->value<std::string>();
    if (std::any_of(name_.begin(), name_.end(), [](unsigned char c) { return c < 0x20 || c == 0x7f; }))
      fail("name", "a name holds no control characters (tabs, line breaks)");
    return name_;
  }
  std::optional<double> number(const std::string& key, bool required) {
    const toml::node* n = t_.get(key);
    if (!n) {
      if (required) fail("", "missing required key " + key);
      return std::nullopt;
    }
    const auto v = toml_number(*n);
    if (!v || !std::isfinite(*v)) fail(key, "expected a finite number");
    return *v;
  }
  void only(const EntryKeys& keys, std::vector<std::string> extra) const {
    for (const auto& [k, v] : keys.required) extra.emplace_back(k);
    for (const auto& [k, v] : keys.optional) extra.emplace_back(k);
    for (auto&& [k, node] : t_)
      if (std::find(extra.begin(), extra.end(), std::string(k.str())) == extra.end())
        fail(std::string(k.str()), fmt::format("unknown key (valid: {})", fmt::join(extra, ", ")));
  }
  const toml::node* get(const std::string& key) const { return t_.get(key); }
  int line_of(const std::string& key) const {
    const toml::node* n = t_.get(key);
    return static_cast<int>(n ? n->source().begin.line : t_.source().begin.line);
  }

 private:
  const toml::table& t_;
  const std::string& source_;
  std::string kind_, name_;
  int line_;
};

CatalogEntry read_entry(const toml::table& t, const std::string& source, const std::string& kind) {
  const bool gearbox = kind == "gearbox";
  const EntryKeys& keys = gearbox ? gearbox_keys() : motor_keys();
  EntryReader r(t, source, kind);
  CatalogEntry e;
  e.name = r.name();
  e.line = r.line();
  r.only(keys, gearbox ? std::vector<std::string>{"name", "mass", "price", "ratios"}
                       : std::vector<std::string>{"name", "mass", "price"});
  e.mass = *r.number("mass", true);
  if (!(e.mass >= 0 && e.mass <= 1e4)) r.fail("mass", fmt::format("must be in [0, 1e4] kg, got {}", e.mass));
  e.price = r.number("price", false);
  if (e.price && !(*e.price >= 0 && *e.price <= 1e9))
    r.fail("price", fmt::format("must be in [0, 1e9], got {}", *e.price));
  for (const auto& [key, case_key] : keys.required) {
    e.keys.emplace_back(case_key, *r.number(key, true));
    e.key_lines.push_back(r.line_of(key));
  }
  for (const auto& [key, case_key] : keys.optional)
    if (auto v = r.number(key, false)) {
      e.keys.emplace_back(case_key, *v);
      e.key_lines.push_back(r.line_of(key));
    }
  for (const auto& [key, value] : e.keys)
    if (key == (gearbox ? "drive.gearbox.inertia" : "drive.motor.rotor_inertia")) e.rotor_inertia = value;
  if (gearbox) {
    const toml::node* n = r.get("ratios");
    if (!n) r.fail("", "missing required key ratios");
    const toml::array* a = n->as_array();
    if (!a || a->empty()) r.fail("ratios", "expected a non-empty array of the ratios offered");
    for (const toml::node& x : *a) {
      const auto v = toml_number(x);
      if (!v || !(*v >= 1e-2 && *v <= 1e4)) r.fail("ratios", "each ratio is a number in [0.01, 1e4]");
      if (std::find(e.ratios.begin(), e.ratios.end(), *v) != e.ratios.end())
        r.fail("ratios", fmt::format("{} is offered twice", *v));
      e.ratios.push_back(*v);
    }
  }
  return e;
}

}  // namespace

std::vector<std::string> CatalogEntry::overrides() const {
  std::vector<std::string> out;
  for (const auto& [key, value] : keys) out.push_back(fmt::format("{}={}", key, value));
  return out;
}

const CatalogEntry* Catalog::motor(const std::string& name) const {
  for (const CatalogEntry& e : motors)
    if (e.name == name) return &e;
  return nullptr;
}

const CatalogEntry* Catalog::gearbox(const std::string& name) const {
  for (const CatalogEntry& e : gearboxes)
    if (e.name == name) return &e;
  return nullptr;
}

Catalog parse_catalog(const std::string& text, const std::string& source) {
  Catalog c;
  c.source = source;
  c.text = text;
  if (auto deep = find_deep_nesting(text))
    throw CatalogError(fmt::format("{}:{}: {}", source, deep->line, deep->description));
  toml::table doc;
  try {
    doc = toml::parse(c.text, c.source);
  } catch (const toml::parse_error& e) {
    throw CatalogError(fmt::format("{}:{}:{}: syntax error: {}", source, e.source().begin.line, e.source().begin.column,
                                   e.description()));
  }
  for (auto&& [k, node] : doc) {
    const std::string key(k.str());
    if (key != "motor" && key != "gearbox")
      throw CatalogError(fmt::format("{}:{}: {}: unknown key (a catalogue holds [[motor]] and [[gearbox]] entries)",
                                     source, node.source().begin.line, key));
    const toml::array* entries = node.as_array();
    if (!entries)
      throw CatalogError(fmt::format("{}:{}: {}: expected [[{}]] entries", source, node.source().begin.line, key, key));
    if (entries->size() > kMaxCatalogEntries)
      throw CatalogError(fmt::format("{}: {} {} entries, more than {}: a search runs every combination", source,
                                     entries->size(), key, kMaxCatalogEntries));
    std::vector<CatalogEntry>& into = key == "motor" ? c.motors : c.gearboxes;
    std::set<std::string> names;
    for (const toml::node& entry : *entries) {
      if (!entry.is_table())
        throw CatalogError(
            fmt::format("{}:{}: {}: expected [[{}]] entries", source, entry.source().begin.line, key, key));
      into.push_back(read_entry(*entry.as_table(), source, key));
      if (!names.insert(into.back().name).second)
        throw CatalogError(fmt::format("{}:{}: {} '{}': the name is taken by an earlier entry", source,
                                       into.back().line, key, into.back().name));
    }
  }
  return c;
}

Catalog load_catalog(const std::filesystem::path& file) {
  return parse_catalog(read_toml_file_as<CatalogError>(file, "catalogue"), file.string());
}

Catalog bundled_motor_catalog() {
  return parse_catalog(bundled::kMotorCatalog, "cases/catalogs/servo-motors.toml (bundled)");
}

Catalog bundled_gearbox_catalog() {
  return parse_catalog(bundled::kGearboxCatalog, "cases/catalogs/planetary-gearboxes.toml (bundled)");
}

}  // namespace deltasim
