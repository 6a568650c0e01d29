// The TOML section reader of case files: typed getters with provenance (FILE:LINE or the --set
// argument), unknown keys with "did you mean", and the edit distance the suggestions rest on.
// It knows no key of the case format; the schema readers (case_schema_*.cpp) do.
#include "case_section.hpp"
#include "toml_number.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "deltasim/config/case_file.hpp"
#include "deltasim/config/case_validation.hpp"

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

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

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

namespace case_reader {

std::string Origin::argument_for(const std::string& path) const {
  for (std::string p = path;; p = p.substr(0, p.rfind('.'))) {
    if (auto it = overrides.find(p); it != overrides.end()) return it->second;
    if (p.find('.') == std::string::npos) break;
  }
  for (auto it = override_order.rbegin(); it != override_order.rend(); ++it)
    if (it->starts_with(path + ".")) return overrides.at(*it);
  return "";
}

std::string Origin::where(const std::string& path, const toml::source_region& src,
                          const std::vector<std::string>& depends) const {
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

void Section::fail(const std::string& key, const std::string& what, const std::vector<std::string>& depends) const {
  const toml::node* n = table_ ? table_->get(key) : nullptr;
  const std::string full = key.empty() ? path_ : join(key);
  // A message about element i begins with arm_prefix(key, i): where a --set KEY[i] set that
  // element, the error is that argument's.
  if (const auto elements = origin_.elements.find(full); elements != origin_.elements.end())
    for (auto e = elements->second.rbegin(); e != elements->second.rend(); ++e)
      if (what.starts_with(fmt::format("{} {}: ", unit_name(), e->index + 1)))
        throw CaseError(fmt::format("{}: {}: {}", e->where, full, what));
  const toml::source_region src = n ? n->source() : (table_ ? table_->source() : toml::source_region{});
  throw CaseError(fmt::format("{}: {}: {}", origin_.where(full, src, depends), full, what));
}

bool Section::given(const std::string& key) {
  const bool in_table = has(key);
  return in_table || origin_.elements.count(join(key)) > 0;
}

bool Section::has(const std::string& key) {
  known_.push_back(key);
  origin_.known.insert(join(key));
  return table_ && table_->contains(key);
}

std::optional<double> Section::number(const std::string& key) {
  if (!has(key)) return std::nullopt;
  return to_number(key, *table_->get(key));
}

double Section::required_number(const std::string& key) {
  auto v = number(key);
  if (!v) fail(key, "missing required key");
  return *v;
}

std::optional<long> Section::integer(const std::string& key) {
  if (!has(key)) return std::nullopt;
  const toml::node& n = *table_->get(key);
  if (!n.is_integer()) fail(key, fmt::format("expected an integer, got {}", describe(n)));
  return n.value<int64_t>();
}

std::optional<bool> Section::boolean(const std::string& key) {
  if (!has(key)) return std::nullopt;
  const toml::node& n = *table_->get(key);
  if (!n.is_boolean()) fail(key, fmt::format("expected true or false, got {}", describe(n)));
  return n.value<bool>();
}

std::optional<std::string> Section::string(const std::string& key) {
  if (!has(key)) return std::nullopt;
  const toml::node& n = *table_->get(key);
  if (!n.is_string()) fail(key, fmt::format("expected a string, got {}", describe(n)));
  return *n.value<std::string>();
}

std::optional<std::array<double, 3>> Section::vec3(const std::string& key) {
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

std::optional<std::vector<double>> Section::number_list(const std::string& key) {
  if (!has(key)) return std::nullopt;
  const toml::array* a = table_->get(key)->as_array();
  if (!a) fail(key, "expected an array of numbers");
  std::vector<double> out;
  for (const toml::node& e : *a) out.push_back(to_number(key, e));
  return out;
}

std::optional<std::vector<std::array<double, 3>>> Section::vec3_list(const std::string& key) {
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

std::optional<std::array<double, 3>> Section::per_motor(const std::string& key,
                                                        std::optional<std::array<double, 3>> fallback) {
  std::optional<std::array<double, 3>> out;
  if (has(key)) {
    const toml::node& n = *table_->get(key);
    if (const toml::array* a = n.as_array()) {
      if (a->size() != 3)
        fail(key, fmt::format("expected a number or an array of 3 numbers (one per {}), got an array of {}",
                              unit_name(), a->size()));
      out.emplace();
      for (std::size_t i = 0; i < 3; ++i) (*out)[i] = to_number(key, *a->get(i), arm_prefix(key, static_cast<int>(i)));
    } else {
      const double x = to_number(key, n);
      out = std::array<double, 3>{x, x, x};
    }
  }
  const auto elements = origin_.elements.find(join(key));
  if (elements == origin_.elements.end()) return out;
  origin_.elements_read.insert(join(key));
  if (!out) out = fallback;
  if (!out)
    throw CaseError(fmt::format("{}: {}: has no default to change one element of: give the key's three values",
                                elements->second.front().where, join(key)));
  for (const Origin::Element& e : elements->second)
    (*out)[e.index] = to_number(key, *e.value.get("v"), fmt::format("{} {}: ", unit_name(), e.index + 1));
  return out;
}

const char* Section::unit_name() const { return path_.starts_with("robot") ? "chain" : "arm"; }

std::string Section::arm_prefix(const std::string& key, int i) const {
  const toml::node* n = table_ ? table_->get(key) : nullptr;
  const bool per_element = n && n->is_array();
  const bool element_set = origin_.elements.count(join(key)) > 0;
  return per_element || element_set ? fmt::format("{} {}: ", unit_name(), i + 1) : "";
}

std::optional<std::array<std::string, 3>> Section::per_motor_string(const std::string& key) {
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

Section Section::sub(const std::string& key) {
  if (!has(key)) return Section(nullptr, join(key), origin_);
  const toml::table* t = table_->get(key)->as_table();
  if (!t) fail(key, fmt::format("expected a table [{}], got {}", join(key), describe(*table_->get(key))));
  return Section(t, join(key), origin_);
}

void Section::check_range(const std::string& key, double x, double lo, double hi, const char* unit,
                          const std::string& which) const {
  if (!(x >= lo && x <= hi))
    fail(key, fmt::format("{}must be in [{:g}, {:g}]{}{}, got {}{}", which, lo, hi, *unit ? " " : "", unit, x,
                          unit_slip_hint(x, lo, hi, unit)));
}

void Section::check_range(const std::string& key, const std::array<double, 3>& v, double lo, double hi,
                          const char* unit) const {
  for (const double x : v) check_range(key, x, lo, hi, unit);
}

void Section::finish() const {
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

void Section::correct_below(std::string& typed, std::string& fixed, const toml::node& node) const {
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

std::string Section::describe(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return fmt::format("the string \"{}\"", *n.value<std::string>());
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    default:
      return "a date or time";
  }
}

double Section::to_number(const std::string& key, const toml::node& n, const std::string& which) const {
  if (!n.is_number()) fail(key, fmt::format("{}expected a number, got {}", which, describe(n)));
  const double x = *toml_number(n);  // (an integer above 2^53 too: toml_number.hpp)
  if (!std::isfinite(x)) fail(key, fmt::format("{}must be finite, got {}", which, x));
  return x;
}

}  // namespace case_reader
}  // namespace deltasim
