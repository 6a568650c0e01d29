#include "deltasim/config/case_file.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "deltasim/config/case_validation.hpp"
#include "deltasim/config/toml_bounds.hpp"
#include "deltasim/model/model.hpp"

namespace deltasim {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

namespace {

// Physical ranges of the case's keys (docs/case-format.md): generous for any Delta robot, but
// they keep 1e308 or 5e-324 from reaching the model, where they end in misleading solver errors.
constexpr double kMinLength = 1e-3, kMaxLength = 10;  // m
constexpr double kMinMass = 1e-4, kMaxMass = 1e4;     // kg
constexpr double kMaxStiffness = 1e7;                 // N m/rad
constexpr double kMaxDamping = 1e6;                   // N m s/rad
constexpr double kMaxCurrent = 1e4;                   // A
constexpr double kMaxVoltage = 1e4;                   // V

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

/// The nearest choice, within about a third of the word; case does not count (Forearm_Length is
/// a near miss of forearm_length).
std::string nearest(const std::string& word, const std::vector<std::string>& choices) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(3, word.size() / 3) + 1;
  const std::string w = lower(word);
  for (const auto& c : choices) {
    const std::size_t d = edit_distance(w, lower(c));
    if (d < best_d) best = c, best_d = d;
  }
  return best;
}

/// How a number is checked before its range: > 0, or >= 0.
enum class Sign { positive, non_negative };

/// Where keys came from: the case file, or a --set argument.
struct Origin {
  std::string file;
  std::map<std::string, std::string> overrides;  // dotted path -> "--set path=value"
  std::vector<std::string> override_order;       // the overridden paths, as applied
  /// Every dotted key the reader has asked for so far: the vocabulary for "did you mean".
  mutable std::set<std::string> known;

  /// The --set argument that set `path`, a table above it or a key below it; empty if none.
  std::string argument_for(const std::string& path) const {
    for (std::string p = path;; p = p.substr(0, p.rfind('.'))) {
      if (auto it = overrides.find(p); it != overrides.end()) return it->second;
      if (p.find('.') == std::string::npos) break;
    }
    for (auto it = override_order.rbegin(); it != override_order.rend(); ++it)
      if (it->starts_with(path + ".")) return overrides.at(*it);
    return "";
  }

  /// `depends`: keys (or tables) whose values the check of `path` also reads. A value set by
  /// --set is reported at that argument even when the key that checks it sits in the file
  /// (--set trajectory.across=1 making the path unreachable is not the file's trajectory.kind).
  std::string where(const std::string& path, const toml::source_region& src, const std::vector<std::string>& depends = {}) const {
    for (std::string p = path;; p = p.substr(0, p.rfind('.'))) {
      if (auto it = overrides.find(p); it != overrides.end()) return it->second;
      if (p.find('.') == std::string::npos) break;
    }
    for (const std::string& d : depends)
      if (std::string a = argument_for(d); !a.empty()) return a;
    if (src.begin.line > 0) return fmt::format("{}:{}", file, src.begin.line);
    // A table that only --set created: the argument that created it.
    for (const auto& [key, argument] : overrides)
      if (key.starts_with(path + ".")) return argument;
    return file;
  }
};

/// One TOML table being read: typed getters that remember which keys they were asked for, so
/// anything left over is an unknown key (with the nearest known name suggested).
class Section {
 public:
  Section(const toml::table* table, std::string path, const Origin& origin)
      : table_(table), path_(std::move(path)), origin_(origin) {}

  /// `depends`: other keys (dotted, from the root) the check read; see Origin::where.
  [[noreturn]] void fail(const std::string& key, const std::string& what, const std::vector<std::string>& depends = {}) const {
    const toml::node* n = table_ ? table_->get(key) : nullptr;
    const std::string full = key.empty() ? path_ : join(key);
    const toml::source_region src = n ? n->source() : (table_ ? table_->source() : toml::source_region{});
    throw CaseError(fmt::format("{}: {}: {}", origin_.where(full, src, depends), full, what));
  }

  bool has(const std::string& key) {
    known_.push_back(key);
    origin_.known.insert(join(key));
    return table_ && table_->contains(key);
  }

  std::optional<double> number(const std::string& key) {
    if (!has(key)) return std::nullopt;
    return to_number(key, *table_->get(key));
  }
  double number(const std::string& key, double fallback) { return number(key).value_or(fallback); }
  double required_number(const std::string& key) {
    auto v = number(key);
    if (!v) fail(key, "missing required key");
    return *v;
  }

  std::optional<long> integer(const std::string& key) {
    if (!has(key)) return std::nullopt;
    const toml::node& n = *table_->get(key);
    if (!n.is_integer()) fail(key, fmt::format("expected an integer, got {}", describe(n)));
    return n.value<int64_t>();
  }

  std::optional<bool> boolean(const std::string& key) {
    if (!has(key)) return std::nullopt;
    const toml::node& n = *table_->get(key);
    if (!n.is_boolean()) fail(key, fmt::format("expected true or false, got {}", describe(n)));
    return n.value<bool>();
  }

  std::optional<std::string> string(const std::string& key) {
    if (!has(key)) return std::nullopt;
    const toml::node& n = *table_->get(key);
    if (!n.is_string()) fail(key, fmt::format("expected a string, got {}", describe(n)));
    return *n.value<std::string>();
  }

  template <typename Enum>
  std::optional<Enum> choice(const std::string& key, const std::vector<std::pair<std::string, Enum>>& choices) {
    auto s = string(key);
    if (!s) return std::nullopt;
    return pick(key, *s, choices);
  }

  template <typename Enum>
  Enum pick(const std::string& key, const std::string& s, const std::vector<std::pair<std::string, Enum>>& choices) const {
    std::vector<std::string> names;
    for (const auto& [name, value] : choices) {
      if (name == s) return value;
      names.push_back(name);
    }
    const std::string near = nearest(s, names);
    fail(key, fmt::format("unknown value \"{}\" (valid: {}){}", s, fmt::join(names, ", "),
                          near.empty() ? "" : fmt::format("; did you mean \"{}\"?", near)));
  }

  std::optional<std::array<double, 3>> vec3(const std::string& key) {
    if (!has(key)) return std::nullopt;
    const toml::array* a = table_->get(key)->as_array();
    if (!a || a->size() != 3) fail(key, "expected an array of 3 numbers");
    std::array<double, 3> out{};
    for (std::size_t i = 0; i < 3; ++i) {
      const toml::node* e = a->get(i);
      if (!e) fail(key, "expected an array of 3 numbers");
      out[i] = to_number(key, *e);
    }
    return out;
  }

  /// An array of numbers.
  std::optional<std::vector<double>> number_list(const std::string& key) {
    if (!has(key)) return std::nullopt;
    const toml::array* a = table_->get(key)->as_array();
    if (!a) fail(key, "expected an array of numbers");
    std::vector<double> out;
    for (const toml::node& e : *a) out.push_back(to_number(key, e));
    return out;
  }

  /// An array of [x, y, z] arrays.
  std::optional<std::vector<std::array<double, 3>>> vec3_list(const std::string& key) {
    if (!has(key)) return std::nullopt;
    const toml::array* a = table_->get(key)->as_array();
    if (!a) fail(key, "expected an array of [x, y, z] arrays");
    std::vector<std::array<double, 3>> out;
    for (const toml::node& e : *a) {
      const toml::array* v = e.as_array();
      if (!v || v->size() != 3) fail(key, "expected an array of [x, y, z] arrays");
      std::array<double, 3> x{};
      for (std::size_t i = 0; i < 3; ++i) x[i] = to_number(key, *v->get(i));
      out.push_back(x);
    }
    return out;
  }

  /// A number for all three arms (motors), or an array of one number per arm.
  std::optional<std::array<double, 3>> per_motor(const std::string& key) {
    if (!has(key)) return std::nullopt;
    const toml::node& n = *table_->get(key);
    const toml::array* a = n.as_array();
    if (!a) {
      const double x = to_number(key, n);
      return std::array<double, 3>{x, x, x};
    }
    if (a->size() != 3)
      fail(key, fmt::format("expected a number or an array of 3 numbers (one per arm), got an array of {}", a->size()));
    std::array<double, 3> out{};
    for (std::size_t i = 0; i < 3; ++i) out[i] = to_number(key, *a->get(i), arm_prefix(key, static_cast<int>(i)));
    return out;
  }

  /// "arm 2: " where `key` holds one value per arm, to name the arm in a message; else "".
  std::string arm_prefix(const std::string& key, int i) const {
    const toml::node* n = table_ ? table_->get(key) : nullptr;
    return n && n->is_array() ? fmt::format("arm {}: ", i + 1) : "";
  }

  std::optional<std::array<std::string, 3>> per_motor_string(const std::string& key) {
    if (!has(key)) return std::nullopt;
    const toml::node& n = *table_->get(key);
    if (n.is_string()) {
      const std::string s = *n.value<std::string>();
      return std::array<std::string, 3>{s, s, s};
    }
    const toml::array* a = n.as_array();
    if (!a || a->size() != 3) fail(key, "expected a string or an array of 3 strings");
    std::array<std::string, 3> out;
    for (std::size_t i = 0; i < 3; ++i) {
      const toml::node* e = a->get(i);
      if (!e || !e->is_string()) fail(key, "expected a string or an array of 3 strings");
      out[i] = *e->value<std::string>();
    }
    return out;
  }

  Section sub(const std::string& key) {
    if (!has(key)) return Section(nullptr, join(key), origin_);
    const toml::table* t = table_->get(key)->as_table();
    if (!t) fail(key, fmt::format("expected a table [{}], got {}", join(key), describe(*table_->get(key))));
    return Section(t, join(key), origin_);
  }

  /// A value against its physical range (docs/case-format.md lists them): far outside it the
  /// solver would fail later with a message about something else.
  /// `which` names the arm of a per-arm array ("arm 2: ").
  void check_range(const std::string& key, double x, double lo, double hi, const char* unit,
                   const std::string& which = "") const {
    if (!(x >= lo && x <= hi))
      fail(key, fmt::format("{}must be in [{:g}, {:g}]{}{}, got {}{}", which, lo, hi, *unit ? " " : "", unit, x,
                            unit_slip_hint(x, lo, hi, unit)));
  }
  void check_range(const std::string& key, const std::array<double, 3>& v, double lo, double hi, const char* unit) const {
    for (const double x : v) check_range(key, x, lo, hi, unit);
  }

  /// Reject keys nobody asked for.
  void finish() const {
    if (!table_) return;
    for (auto&& [k, node] : *table_) {
      const std::string key(k.str());
      if (std::find(known_.begin(), known_.end(), key) != known_.end()) continue;
      const std::string near = nearest(key, known_);
      const std::string where = origin_.where(join(key), k.source());
      std::string typed = join(key), hint;
      if (!near.empty()) {
        std::string fixed = join(near);
        // A --set names one key path: correct all of it. A file's misspelt [table] is named as
        // the table, its header being what to change.
        if (!origin_.argument_for(typed).empty()) correct_below(typed, fixed, node);
        hint = fmt::format("; did you mean '{}'?", fixed);
      } else if (!known_.empty() && known_.size() <= 16) {
        // Nothing close (Kt for torque_constant): the keys this table has.
        std::vector<std::string> names(known_.begin(), known_.end());
        std::sort(names.begin(), names.end());
        names.erase(std::unique(names.begin(), names.end()), names.end());
        hint = fmt::format(" ({} has: {})", path_.empty() ? "the case" : path_, fmt::join(names, ", "));
      }
      throw UnknownCaseKey(fmt::format("{}: {}: unknown key{}", where, typed, hint));
    }
  }

  /// A misspelt table corrected below it too, as far as its (first) keys are near known ones,
  /// extending the typed and the fixed path alike: Robot.Forearm_Length -> robot.forearm_length;
  /// drive.motr.Kt -> drive.motor (Kt is near no key of drive.motor).
  void correct_below(std::string& typed, std::string& fixed, const toml::node& node) const {
    for (const toml::node* n = &node;;) {
      const toml::table* t = n->as_table();
      if (!t || t->empty()) return;
      const std::string key(t->begin()->first.str());
      std::vector<std::string> below;  // the known keys one level under `fixed`
      for (const std::string& k : origin_.known)
        if (k.starts_with(fixed + ".")) {
          const std::string rest = k.substr(fixed.size() + 1);
          below.push_back(rest.substr(0, rest.find('.')));
        }
      const std::string near = nearest(key, below);
      if (near.empty()) return;
      typed += "." + key;
      fixed += "." + near;
      n = &t->begin()->second;
    }
  }

  std::string join(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const std::string& path() const { return path_; }

 private:
  static std::string describe(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::string: return fmt::format("the string \"{}\"", *n.value<std::string>());
      case toml::node_type::boolean: return "a boolean";
      case toml::node_type::array: return "an array";
      case toml::node_type::table: return "a table";
      case toml::node_type::integer: return "an integer";
      case toml::node_type::floating_point: return "a number";
      default: return "a date or time";
    }
  }

  double to_number(const std::string& key, const toml::node& n, const std::string& which = "") const {
    if (!n.is_number()) fail(key, fmt::format("{}expected a number, got {}", which, describe(n)));
    const double x = *n.value<double>();
    if (!std::isfinite(x)) fail(key, fmt::format("{}must be finite, got {}", which, x));
    return x;
  }

  const toml::table* table_;
  std::string path_;
  const Origin& origin_;
  std::vector<std::string> known_;
};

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
  const std::string path = arg.substr(0, eq), value = arg.substr(eq + 1);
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
  try {
    parsed = toml::parse(text);
  } catch (const toml::parse_error&) {
    t->insert_or_assign(parts.back(), value);  // a bare word: a string
    return;
  }
  // A table would replace every key of the case's table, not just the one named.
  if (const toml::table* table = parsed["v"].as_table())
    throw CaseError(fmt::format("{}: --set takes one key: use --set {}", where, one_key_example(path, *table, text)));
  parsed["v"].visit([&](auto&& node) { t->insert_or_assign(parts.back(), node); });
}

void read_csv_table(const std::filesystem::path& file, InputConfig& input, Section& s) {
  constexpr std::uintmax_t kMaxTableBytes = 256u << 20;
  std::error_code fs_error;
  if (!std::filesystem::is_regular_file(file, fs_error))
    s.fail("file", fmt::format("torque table '{}' is not a readable regular file", file.string()));
  if (std::filesystem::file_size(file, fs_error) > kMaxTableBytes)
    s.fail("file", fmt::format("torque table '{}' is larger than 256 MB", file.string()));
  std::ifstream in(file);
  if (!in) s.fail("file", fmt::format("cannot read torque table '{}'", file.string()));
  std::vector<double> time;
  std::array<std::vector<double>, 3> torque;
  std::string line;
  for (int lineno = 1; std::getline(in, line); ++lineno) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<double> row;
    std::stringstream ls(line);
    bool numeric = true;
    for (std::string cell; std::getline(ls, cell, ',');) {
      const auto b = cell.find_first_not_of(" \t"), e = cell.find_last_not_of(" \t");
      cell = b == std::string::npos ? "" : cell.substr(b, e - b + 1);
      double x = 0;
      const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), x);
      if (ec != std::errc() || ptr != cell.data() + cell.size() || !std::isfinite(x)) {
        numeric = false;
        break;
      }
      row.push_back(x);
    }
    if (!numeric && time.empty() && lineno == 1) continue;  // header
    if (!numeric || row.size() != 4)
      throw CaseError(fmt::format("{}:{}: expected 4 numbers: time, tau1, tau2, tau3", file.string(), lineno));
    if (!time.empty() && !(row[0] > time.back()))
      throw CaseError(fmt::format("{}:{}: times must increase strictly", file.string(), lineno));
    time.push_back(row[0]);
    for (int i = 0; i < 3; ++i) torque[i].push_back(row[i + 1]);
  }
  if (time.size() < 2) s.fail("file", fmt::format("torque table '{}' needs at least two rows", file.string()));
  input.table_file = file.string();
  for (int i = 0; i < 3; ++i) {
    input.motors[i].table_time = time;
    input.motors[i].table_torque = torque[i];
  }
}

void read_robot(Section s, RobotConfig& r) {
  auto positive = [&](const std::string& key, double fallback) {
    const double x = s.number(key, fallback);
    if (!(x > 0)) s.fail(key, fmt::format("must be positive, got {}", x));
    return x;
  };
  r.upper_arm_length = positive("upper_arm_length", r.upper_arm_length);
  r.forearm_length = positive("forearm_length", r.forearm_length);
  r.base_radius = positive("base_radius", r.base_radius);
  r.platform_radius = s.number("platform_radius", r.platform_radius);
  if (!(r.platform_radius >= 0)) s.fail("platform_radius", "must not be negative");
  r.platform_mass = positive("platform_mass", r.platform_mass);
  r.payload_mass = s.number("payload_mass", r.payload_mass);
  if (!(r.payload_mass >= 0)) s.fail("payload_mass", "must not be negative");
  r.gravity = s.number("gravity", r.gravity);
  if (!(r.gravity >= 0)) s.fail("gravity", "must not be negative (it acts along -Z)");
  if (auto f = s.vec3("external_force")) r.external_force = *f;
  s.check_range("upper_arm_length", r.upper_arm_length, kMinLength, kMaxLength, "m");
  s.check_range("forearm_length", r.forearm_length, kMinLength, kMaxLength, "m");
  s.check_range("base_radius", r.base_radius, kMinLength, kMaxLength, "m");
  s.check_range("platform_radius", r.platform_radius, 0, kMaxLength, "m");
  s.check_range("platform_mass", r.platform_mass, kMinMass, kMaxMass, "kg");
  s.check_range("payload_mass", r.payload_mass, 0, kMaxMass, "kg");
  s.check_range("gravity", r.gravity, 0, 100, "m/s^2");
  s.check_range("external_force", r.external_force, -1e6, 1e6, "N");

  Section l = s.sub("links");
  LinkConfig& k = r.links;
  auto optional_positive = [&](const std::string& key) {
    auto x = l.number(key);
    if (x && !(*x > 0)) l.fail(key, fmt::format("must be positive, got {}", *x));
    return x;
  };
  k.upper_arm_mass = optional_positive("upper_arm_mass");
  k.forearm_mass = optional_positive("forearm_mass");
  k.width = optional_positive("width");
  k.thickness = optional_positive("thickness");
  k.density = optional_positive("density");
  k.upper_arm_inertia = optional_positive("upper_arm_inertia");
  auto in_range = [&](const std::string& key, const std::optional<double>& x, double lo, double hi, const char* unit) {
    if (x) l.check_range(key, *x, lo, hi, unit);
  };
  in_range("upper_arm_mass", k.upper_arm_mass, kMinMass, kMaxMass, "kg");
  in_range("forearm_mass", k.forearm_mass, kMinMass, kMaxMass, "kg");
  in_range("width", k.width, 1e-4, 1, "m");
  in_range("thickness", k.thickness, 1e-4, 1, "m");
  in_range("density", k.density, 1, 1e5, "kg/m^3");
  in_range("upper_arm_inertia", k.upper_arm_inertia, 1e-10, 1e5, "kg m^2");
  const bool direct = k.upper_arm_mass || k.forearm_mass;
  const bool geometric = k.width || k.thickness || k.density;
  if (direct && geometric)
    l.fail(k.width ? "width" : (k.thickness ? "thickness" : "density"),
           "give the link masses either directly (upper_arm_mass, forearm_mass) or from width, thickness and "
           "density, not both");
  if (direct && !(k.upper_arm_mass && k.forearm_mass))
    l.fail(k.upper_arm_mass ? "forearm_mass" : "upper_arm_mass", "missing required key (both masses are needed)");
  if (geometric && !(k.width && k.thickness && k.density))
    l.fail(!k.width ? "width" : (!k.thickness ? "thickness" : "density"),
           "missing required key (masses from geometry need width, thickness and density)");
  if (!direct && !geometric) l.fail("", "give upper_arm_mass and forearm_mass, or width, thickness and density");
  if (geometric) {  // the masses of eq. 77 must be in the range given masses have
    const double section = *k.width * *k.thickness * *k.density;
    for (const double m : {section * r.upper_arm_length, section * r.forearm_length})
      if (!(m >= kMinMass && m <= kMaxMass))
        l.fail("density", fmt::format("gives a link mass of {} kg (width thickness length density), outside [{}, {}] kg", m,
                                      kMinMass, kMaxMass));
  }
  l.finish();
  s.finish();
}

void read_input(Section s, InputConfig& in, const std::filesystem::path& base_dir) {
  const std::vector<std::pair<std::string, InputKind>> kinds = name_pairs(kInputKindNames);
  const auto kind_names = s.per_motor_string("kind").value_or(std::array<std::string, 3>{"hold", "hold", "hold"});
  std::set<InputKind> used;
  for (int i = 0; i < 3; ++i) {
    in.motors[i].kind = s.pick("kind", kind_names[i], kinds);
    used.insert(in.motors[i].kind);
  }
  // Which kinds read which keys; a key given that no motor's kind reads is an error.
  const std::vector<std::pair<std::string, std::set<InputKind>>> users = {
      {"torque", {InputKind::constant}},
      {"offset", {InputKind::sinusoid, InputKind::pd}},
      {"amplitude", {InputKind::sinusoid, InputKind::pd}},
      {"frequency", {InputKind::sinusoid, InputKind::pd}},
      {"phase", {InputKind::sinusoid, InputKind::pd}},
      {"kp", {InputKind::pd, InputKind::tracking}},
      {"kd", {InputKind::pd, InputKind::tracking}},
      {"feedforward", {InputKind::pd, InputKind::tracking}},
      {"file", {InputKind::table}}};
  for (const auto& [key, readers] : users) {
    if (!s.has(key)) continue;
    bool read = false;
    for (InputKind k : readers) read = read || used.count(k);
    if (!read) s.fail(key, fmt::format("is not used by input kind {}", kind_names[0]), {"input.kind"});
  }
  auto assign = [&](const std::string& key, double MotorInputConfig::*field) {
    if (auto v = s.per_motor(key))
      for (int i = 0; i < 3; ++i) in.motors[i].*field = (*v)[i];
  };
  assign("torque", &MotorInputConfig::torque);
  assign("offset", &MotorInputConfig::offset);
  assign("amplitude", &MotorInputConfig::amplitude);
  assign("frequency", &MotorInputConfig::frequency);
  assign("phase", &MotorInputConfig::phase);
  assign("kp", &MotorInputConfig::kp);
  assign("kd", &MotorInputConfig::kd);
  if (s.has("offset"))
    for (auto& m : in.motors) m.offset_given = true;
  if (auto ff = s.boolean("feedforward"))
    for (auto& m : in.motors) m.feedforward = *ff;
  for (int i = 0; i < 3; ++i) {
    const MotorInputConfig& m = in.motors[i];
    if (m.frequency < 0) s.fail("frequency", "must not be negative");
    if ((m.kind == InputKind::pd || m.kind == InputKind::tracking) && (!(m.kp >= 0) || !(m.kd >= 0)))
      s.fail(m.kp < 0 ? "kp" : "kd", "must not be negative");
    s.check_range("torque", m.torque, -1e6, 1e6, "N m");
    s.check_range("offset", m.offset, -1e6, 1e6, "(N m or rad)");
    s.check_range("amplitude", m.amplitude, -1e6, 1e6, "(N m or rad)");
    s.check_range("frequency", m.frequency, 0, 1e5, "Hz");
    s.check_range("kp", m.kp, 0, kMaxStiffness, "N m/rad");
    s.check_range("kd", m.kd, 0, kMaxDamping, "N m s/rad");
  }
  in.sample_rate = s.number("sample_rate", in.sample_rate);
  if (!(in.sample_rate >= 0)) s.fail("sample_rate", "must not be negative (0: continuous-time control)");
  if (in.sample_rate > 0 && !used.count(InputKind::pd) && !used.count(InputKind::tracking))
    s.fail("sample_rate", "sampled control applies to the feedback kinds pd and tracking", {"input.kind"});
  if (in.sample_rate > 1e6) s.fail("sample_rate", "must be at most 1 MHz");
  if (used.count(InputKind::table)) {
    auto file = s.string("file");
    if (!file) s.fail("file", "missing required key (input kind table)", {"input.kind"});
    std::filesystem::path p(*file);
    if (p.is_relative()) p = base_dir / p;
    read_csv_table(p, in, s);
  } else {
    s.string("file");
  }
  s.finish();
}

void read_trajectory(Section s, TrajectoryConfig& c) {
  if (auto k = s.choice("kind", name_pairs(kTrajectoryKindNames)))
    c.kind = *k;
  if (auto p = s.choice("profile", name_pairs(kProfileKindNames)))
    c.profile = *p;
  c.accel_fraction = s.number("accel_fraction", c.accel_fraction);
  if (!(c.accel_fraction > 0 && c.accel_fraction <= 0.5)) s.fail("accel_fraction", "must be in (0, 0.5]");
  c.jerk_fraction = s.number("jerk_fraction", c.jerk_fraction);
  if (!(c.jerk_fraction > 0 && c.jerk_fraction <= 0.5)) s.fail("jerk_fraction", "must be in (0, 0.5]");
  if (auto r = s.boolean("relative")) c.relative = *r;
  if (auto w = s.vec3_list("waypoints")) c.waypoints = *w;
  if (auto w = s.vec3_list("waypoints_phi")) c.waypoints_phi = *w;
  if (auto d = s.number_list("durations")) c.durations = *d;
  if (auto d = s.number_list("dwell")) c.dwell = *d;
  c.cycle_time = s.number("cycle_time", c.cycle_time);
  c.lift = s.number("lift", c.lift);
  c.across = s.number("across", c.across);
  if (auto d = s.vec3("direction")) c.direction = *d;
  c.vertical_fraction = s.number("vertical_fraction", c.vertical_fraction);
  if (auto n = s.integer("cycles")) c.cycles = static_cast<int>(*n);
  // These checks read the kind and the waypoints too: a --set of one of them is the place.
  const std::vector<std::string> kind = {"trajectory.kind"};
  const std::vector<std::string> targets = {"trajectory.kind", "trajectory.waypoints", "trajectory.waypoints_phi"};
  if (c.kind == TrajectoryKind::waypoints) {
    if (!c.waypoints.empty() && !c.waypoints_phi.empty()) s.fail("waypoints_phi", "give waypoints or waypoints_phi, not both");
    const std::size_t n = std::max(c.waypoints.size(), c.waypoints_phi.size());
    if (n == 0) s.fail("waypoints", "missing required key (or waypoints_phi)", kind);
    if (c.durations.size() != n)
      s.fail("durations", fmt::format("needs one duration per waypoint ({}), got {}", n, c.durations.size()), targets);
    for (double d : c.durations)
      if (!(d > 0)) s.fail("durations", "every duration must be positive");
    if (!c.dwell.empty() && c.dwell.size() != n)
      s.fail("dwell", fmt::format("needs one dwell time per waypoint ({})", n), targets);
    for (double d : c.dwell)
      if (!(d >= 0)) s.fail("dwell", "dwell times must not be negative");
  }
  if (c.kind == TrajectoryKind::pick_and_place) {
    if (!(c.cycle_time > 0)) s.fail("cycle_time", "must be positive");
    if (!(c.lift >= 0) || !(c.across >= 0)) s.fail(c.lift >= 0 ? "across" : "lift", "must not be negative");
    if (!(c.vertical_fraction > 0 && c.vertical_fraction < 0.5)) s.fail("vertical_fraction", "must be in (0, 0.5)");
    if (c.cycles < 1 || c.cycles > 10000) s.fail("cycles", "must be 1 to 10000");
    if (!(to_vec3(c.direction).norm() > 0)) s.fail("direction", "must not be zero");
  }
  s.finish();
}

void read_drive(Section s, DriveConfig& d) {
  if (auto m = s.choice("mode", name_pairs(kDriveModeNames)))
    d.mode = *m;
  // Each number: its sign, then its physical range (lo, hi, unit); `which` names the arm of an
  // array.
  auto check = [](Section& t, const std::string& key, double x, Sign sign, double lo, double hi, const char* unit,
                  const std::string& which = "") {
    if (sign == Sign::positive ? !(x > 0) : !(x >= 0))
      t.fail(key, fmt::format("{}must {}, got {}", which, sign == Sign::positive ? "be positive" : "not be negative", x));
    t.check_range(key, x, lo, hi, unit, which);
  };
  auto positive = [&](Section& t, const std::string& key, double& field, double lo, double hi, const char* unit) {
    field = t.number(key, field);
    check(t, key, field, Sign::positive, lo, hi, unit);
  };
  auto non_negative = [&](Section& t, const std::string& key, double& field, double hi, const char* unit) {
    field = t.number(key, field);
    check(t, key, field, Sign::non_negative, 0, hi, unit);
  };
  // Motor and gearbox numbers: one for all three arms, or an array of one per arm.
  auto assign_per_arm = [](Section& t, const std::string& key, auto& arms, auto field) {
    if (auto v = t.per_motor(key))
      for (int i = 0; i < 3; ++i) arms[i].*field = (*v)[i];
  };
  auto per_arm = [&](Section& t, const std::string& key, auto& arms, auto field, Sign sign, double lo, double hi,
                     const char* unit) {
    assign_per_arm(t, key, arms, field);
    for (int i = 0; i < 3; ++i) check(t, key, arms[i].*field, sign, lo, hi, unit, t.arm_prefix(key, i));
  };
  const char* mode_name = to_string(d.mode);
  // A sub-table the mode does not use is an error rather than silently ignored.
  auto unused = [&](const std::string& key, bool used) {
    if (!used && s.has(key)) s.fail(key, fmt::format("is not used by drive mode {}", mode_name), {"drive.mode"});
  };
  const bool driven = d.mode != DriveMode::none;
  unused("motor", driven);
  unused("gearbox", driven);
  unused("current_loop", driven);
  unused("position_loop", d.mode == DriveMode::position);
  unused("command", d.mode == DriveMode::voltage || d.mode == DriveMode::current);
  {
    Section t = s.sub("motor");
    using M = MotorConfig;
    per_arm(t, "resistance", d.motors, &M::resistance, Sign::positive, 1e-4, 1e3, "ohm");
    per_arm(t, "inductance", d.motors, &M::inductance, Sign::positive, 1e-7, 1, "H");
    per_arm(t, "torque_constant", d.motors, &M::torque_constant, Sign::positive, 1e-4, 100, "N m/A");
    per_arm(t, "back_emf_constant", d.motors, &M::back_emf_constant, Sign::non_negative, 0, 100, "V s/rad");
    per_arm(t, "rotor_inertia", d.motors, &M::rotor_inertia, Sign::non_negative, 0, 1, "kg m^2");
    per_arm(t, "rated_current", d.motors, &M::rated_current, Sign::positive, 1e-3, kMaxCurrent, "A");
    per_arm(t, "max_speed", d.motors, &M::max_speed, Sign::positive, 1e-2, 1e5, "rad/s");
    t.finish();
  }
  {
    Section t = s.sub("gearbox");
    using G = GearboxConfig;
    per_arm(t, "ratio", d.gearboxes, &G::ratio, Sign::positive, 1e-2, 1e4, "");
    assign_per_arm(t, "efficiency", d.gearboxes, &G::efficiency);
    for (int i = 0; i < 3; ++i)
      if (const double eta = d.gearboxes[i].efficiency; !(eta >= 0.5 && eta <= 1))
        t.fail("efficiency", fmt::format("{}must be in [0.5, 1], got {} (below 0.5 a gear self-locks when back-driven, "
                                         "which this model does not describe)",
                                         t.arm_prefix("efficiency", i), eta));
    per_arm(t, "power_smoothing", d.gearboxes, &G::power_smoothing, Sign::positive, 1e-6, 1e4, "W");
    per_arm(t, "viscous", d.gearboxes, &G::viscous, Sign::non_negative, 0, 1e4, "N m s/rad");
    per_arm(t, "coulomb", d.gearboxes, &G::coulomb, Sign::non_negative, 0, 1e4, "N m");
    per_arm(t, "coulomb_speed", d.gearboxes, &G::coulomb_speed, Sign::positive, 1e-6, 1e3, "rad/s");
    t.finish();
  }
  {
    Section t = s.sub("current_loop");
    CurrentLoopConfig& c = d.current_loop;
    positive(t, "bandwidth", c.bandwidth, 1.0, 1e7, "rad/s");
    // Gains not given follow the motor and the bandwidth (CurrentLoopConfig's accessors).
    for (auto [key, field, hi, unit] : {std::tuple{"kp", &c.kp, 1e4, "V/A"}, std::tuple{"ki", &c.ki, 1e8, "V/(A s)"}}) {
      if (!t.has(key)) continue;
      double value = 0;
      non_negative(t, key, value, hi, unit);
      *field = value;
    }
    positive(t, "voltage_limit", c.voltage_limit, 1e-2, kMaxVoltage, "V");
    positive(t, "current_limit", c.current_limit, 1e-3, kMaxCurrent, "A");
    if (auto b = t.boolean("back_emf_feedforward")) c.back_emf_feedforward = *b;
    for (const MotorConfig& m : d.motors)
      if (d.mode == DriveMode::position && !(c.proportional_gain(m) > 0 || c.integral_gain(m) > 0))
        t.fail("kp", "kp or ki must be positive");
    t.finish();
  }
  {
    Section t = s.sub("position_loop");
    PositionLoopConfig& p = d.position_loop;
    non_negative(t, "kp", p.kp, kMaxStiffness, "N m/rad");
    non_negative(t, "ki", p.ki, 1e9, "N m/(rad s)");
    non_negative(t, "kd", p.kd, kMaxDamping, "N m s/rad");
    p.velocity_feedforward = t.number("velocity_feedforward", p.velocity_feedforward);
    if (!(p.velocity_feedforward >= 0 && p.velocity_feedforward <= 1))
      t.fail("velocity_feedforward", fmt::format("must be in [0, 1], got {}", p.velocity_feedforward));
    if (auto b = t.boolean("dynamics_feedforward")) p.dynamics_feedforward = *b;
    if (auto b = t.boolean("friction_feedforward")) p.friction_feedforward = *b;
    non_negative(t, "sample_rate", p.sample_rate, 1e6, "Hz");
    t.finish();
  }
  {
    Section t = s.sub("command");
    SignalConfig& c = d.command;
    if (auto k = t.choice("kind", name_pairs(kSignalKindNames)))
      c.kind = *k;
    if (auto v = t.per_motor("value")) c.value = *v;
    if (auto v = t.per_motor("slope")) c.slope = *v;
    if (auto v = t.per_motor("amplitude")) c.amplitude = *v;
    // Volts or amperes, by mode: the larger of the two ranges.
    t.check_range("value", c.value, -kMaxVoltage, kMaxVoltage, "(V or A)");
    t.check_range("slope", c.slope, -1e8, 1e8, "(V/s or A/s)");
    t.check_range("amplitude", c.amplitude, -kMaxVoltage, kMaxVoltage, "(V or A)");
    c.time = t.number("time", c.time);
    non_negative(t, "frequency", c.frequency, 1e5, "Hz");
    c.phase = t.number("phase", c.phase);
    t.finish();
  }
  unused("regenerative_supply", driven);
  if (auto r = s.boolean("regenerative_supply")) d.regenerative_supply = *r;
  s.finish();
}

void read_solver(Section s, SolverConfig& c) {
  if (auto i = s.choice("integrator", name_pairs(kIntegratorNames))) c.integrator = *i;
  if (auto f = s.choice("formulation", name_pairs(kFormulationNames))) {
    c.formulation = *f;
    if (c.integrator == IntegratorKind::arkode && c.formulation != FormulationKind::minimal)
      s.fail("formulation", fmt::format("solver.integrator = arkode integrates the task-space ODE: it needs minimal, not {}",
                                        to_string(c.formulation)), {"solver.integrator"});
    // A formulation named keeps IDA unless the case names arkode (auto would replace it).
    if (c.integrator == IntegratorKind::automatic) c.integrator = IntegratorKind::ida;
  } else if (c.integrator == IntegratorKind::arkode) {
    c.formulation = FormulationKind::minimal;  // the one formulation an ODE integrator takes
  }
  if (auto k = s.integer("arkode_order")) {
    if (c.integrator == IntegratorKind::ida) s.fail("arkode_order", "is not read with solver.integrator = \"ida\"");
    if (*k < 2 || *k > 8) s.fail("arkode_order", fmt::format("must be 2 to 8 (additive methods: 3 to 5), got {}", *k));
    c.arkode_order = static_cast<int>(*k);
  }
  if (auto l = s.choice("linear_solver", name_pairs(kLinearSolverNames)))
    c.linear_solver = *l;
  c.rtol = s.number("rtol", c.rtol);
  s.check_range("rtol", c.rtol, 1e-14, 0.1, "");
  // An absolute tolerance not given follows rtol; only a given one is checked, since a default
  // derived from an in-range rtol is in range (and an error there would name a key nobody set).
  // (The defaults that follow rtol are the library's: SolverConfig's accessors.)
  auto atol = [&](const std::string& key, std::optional<double>& field) {
    if (!s.has(key)) return;
    field = *s.number(key);
    if (!(*field > 0)) s.fail(key, fmt::format("must be positive, got {}", *field));
    s.check_range(key, *field, 1e-20, 1e3, "");
  };
  atol("atol_position", c.atol_position);
  atol("atol_angle", c.atol_angle);
  atol("atol_velocity", c.atol_velocity);
  atol("atol_multiplier", c.atol_multiplier);
  atol("atol_work", c.atol_work);
  atol("atol_index2_multiplier", c.atol_index2_multiplier);
  if (auto b = s.boolean("multipliers_in_error_test")) c.multipliers_in_error_test = *b;
  if (auto k = s.integer("max_order")) {
    if (*k < 1 || *k > 5) s.fail("max_order", fmt::format("must be 1 to 5, got {}", *k));
    c.max_order = static_cast<int>(*k);
  }
  c.baumgarte_alpha = s.number("baumgarte_alpha", c.baumgarte_alpha);
  if (!(c.baumgarte_alpha >= 0)) s.fail("baumgarte_alpha", "must not be negative");
  s.check_range("baumgarte_alpha", c.baumgarte_alpha, 0, 1e6, "1/s");
  c.baumgarte_beta = s.number("baumgarte_beta", c.baumgarte_beta);
  if (!(c.baumgarte_beta >= 0)) s.fail("baumgarte_beta", "must not be negative");
  s.check_range("baumgarte_beta", c.baumgarte_beta, 0, 1e6, "1/s");
  if (auto x = s.number("projection_threshold")) {  // as for the atols: only a given value is checked
    c.projection_threshold = *x;
    if (!(*x > 0)) s.fail("projection_threshold", "must be positive");
    s.check_range("projection_threshold", *x, 1e-16, 1, "");
  }
  // 0 switches these off; otherwise a step below 1e-9 s would only stall IDA.
  c.max_step = s.number("max_step", c.max_step);
  if (!(c.max_step >= 0)) s.fail("max_step", "must not be negative (0: no limit)");
  if (c.max_step != 0 && !(c.max_step >= 1e-9 && c.max_step <= 1e9))
    s.fail("max_step", fmt::format("must be 0 (no limit) or in [1e-09, 1e+09] s, got {}", c.max_step));
  c.initial_step = s.number("initial_step", c.initial_step);
  if (!(c.initial_step >= 0)) s.fail("initial_step", "must not be negative (0: IDA's choice)");
  if (c.initial_step != 0 && !(c.initial_step >= 1e-12 && c.initial_step <= 1e9))
    s.fail("initial_step", fmt::format("must be 0 (IDA's choice) or in [1e-12, 1e+09] s, got {}", c.initial_step));
  if (auto k = s.integer("max_steps")) {
    if (*k < 1) s.fail("max_steps", "must be positive");
    c.max_steps = *k;
  }
  if (auto k = s.integer("collapse_window")) {
    if (*k < 10 || *k > 10'000'000) s.fail("collapse_window", fmt::format("must be 10 to 10000000, got {}", *k));
    c.collapse_window = static_cast<int>(*k);
  }
  c.collapse_fraction = s.number("collapse_fraction", c.collapse_fraction);
  if (!(c.collapse_fraction > 0 && c.collapse_fraction < 1)) s.fail("collapse_fraction", "must be in (0, 1)");
  s.finish();
}

}  // namespace

CaseConfig parse_case(const std::string& text, const std::string& source, const std::vector<std::string>& overrides) {
  Origin origin{source, {}, {}, {}};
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
  read_robot(root.sub("robot"), c.robot);
  {
    Section s = root.sub("model");
    if (auto v = s.choice("variant", name_pairs(kVariantNames)))
      c.model.variant = *v;
    c.model.alpha = s.number("alpha", c.model.alpha);
    if (!(c.model.alpha >= 0 && c.model.alpha <= 1)) s.fail("alpha", fmt::format("must be in [0, 1], got {}", c.model.alpha));
    s.finish();
  }
  {
    Section s = root.sub("initial");
    c.initial.phi = s.vec3("phi");
    c.initial.position = s.vec3("position");
    c.initial.phi_rate = s.vec3("phi_rate");
    c.initial.platform_velocity = s.vec3("platform_velocity");
    if (c.initial.phi && c.initial.position) s.fail("position", "give initial.phi or initial.position, not both");
    if (!c.initial.phi && !c.initial.position) s.fail("phi", "missing required key (or give initial.position)");
    if (c.initial.phi_rate && c.initial.platform_velocity)
      s.fail("platform_velocity", "give initial.phi_rate or initial.platform_velocity, not both");
    // The robot hangs below its base (z = 0); above it, inverse kinematics finds the mirrored
    // assembly, which forward kinematics (the lower solution) never returns to.
    if (c.initial.position && !((*c.initial.position)[2] < 0))
      s.fail("position", fmt::format("z = {} m: the platform must be below the base plane (z < 0)", (*c.initial.position)[2]));
    if (c.initial.position) s.check_range("position", *c.initial.position, -kMaxLength, kMaxLength, "m");
    if (c.initial.phi_rate) s.check_range("phi_rate", *c.initial.phi_rate, -1e4, 1e4, "rad/s");
    if (c.initial.platform_velocity) s.check_range("platform_velocity", *c.initial.platform_velocity, -1e3, 1e3, "m/s");
    s.finish();
  }
  read_drive(root.sub("drive"), c.drive);
  if (c.drive.mode != DriveMode::none && doc.contains("input"))
    root.sub("input").fail("", fmt::format("the drives (drive.mode = {}) drive the arms: remove [input] or set drive.mode = \"none\"",
                                           to_string(c.drive.mode)), {"drive.mode"});
  read_input(root.sub("input"), c.input, base_dir);
  read_solver(root.sub("solver"), c.solver);
  read_trajectory(root.sub("trajectory"), c.trajectory);
  for (const MotorInputConfig& m : c.input.motors)
    if (m.kind == InputKind::tracking && c.trajectory.kind == TrajectoryKind::none)
      root.sub("input").fail("kind", "input kind tracking follows the planned trajectory: add a [trajectory] section");
  {
    Section s = root.sub("safety");
    c.safety.serial_margin = s.number("serial_margin", c.safety.serial_margin);
    c.safety.parallel_margin = s.number("parallel_margin", c.safety.parallel_margin);
    if (!(c.safety.serial_margin >= 0 && c.safety.serial_margin < 1)) s.fail("serial_margin", "must be in [0, 1)");
    if (!(c.safety.parallel_margin >= 0 && c.safety.parallel_margin < 1)) s.fail("parallel_margin", "must be in [0, 1)");
    s.finish();
  }
  {
    Section s = root.sub("simulation");
    c.simulation.duration = s.number("duration", c.simulation.duration);
    if (!(c.simulation.duration > 0)) s.fail("duration", fmt::format("must be positive, got {}", c.simulation.duration));
    s.finish();
  }
  // Checks across sections, once the duration is known.
  if (c.drive.position_loop.sample_rate * c.simulation.duration > 1e8)
    root.sub("drive").sub("position_loop").fail("sample_rate", "gives more than 1e8 controller samples over simulation.duration",
                                                {"simulation.duration"});
  if (c.input.sample_rate * c.simulation.duration > 1e8)
    root.sub("input").fail("sample_rate", "gives more than 1e8 controller samples over simulation.duration",
                           {"simulation.duration"});
  {
    Section s = root.sub("output");
    c.output.interval = s.number("interval", c.output.interval);
    if (!(c.output.interval > 0 && c.output.interval <= c.simulation.duration))
      s.fail("interval", fmt::format("must be in (0, simulation.duration], got {}", c.output.interval), {"simulation.duration"});
    if (c.simulation.duration / c.output.interval > 1e8)
      s.fail("interval", "gives more than 1e8 samples", {"simulation.duration"});
    s.finish();
  }
  root.finish();

  // Checks that need the model: the pose must assemble and stay clear of singularities, and so
  // must every point of a planned trajectory.
  // The pose and the path follow from several sections' values: one set by --set is reported
  // at its argument.
  if (auto problem = check_initial_pose(c)) {
    Section s = Section(&doc, "", origin).sub("initial");
    s.fail(c.initial.phi ? "phi" : "position", *problem, {"robot", "model", "safety"});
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
