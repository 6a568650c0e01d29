#include "deltasim/study/study_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "../config/toml_number.hpp"

#include "deltasim/config/toml_bounds.hpp"
#include "deltasim/study/design.hpp"

namespace deltasim {
namespace {

/// A dotted case key: names of letters, digits and '_' between dots, and at the end [0], [1] or
/// [2] for one chain's or arm's element. A study's keys become "KEY=VALUE" overrides, so text
/// after a key ("model.alpha=0.9 #") would set another value than the one the table records.
bool is_case_key(std::string key) {
  if (key.size() > 3 && key[key.size() - 3] == '[' && key.back() == ']' && key[key.size() - 2] >= '0' &&
      key[key.size() - 2] <= '2')
    key.resize(key.size() - 3);
  if (key.empty() || key.front() == '.' || key.back() == '.') return false;
  char previous = '.';
  for (const char c : key) {
    const bool name = std::isalnum(static_cast<unsigned char>(c)) || c == '_';
    if (!name && !(c == '.' && previous != '.')) return false;
    previous = c;
  }
  return true;
}

std::string key_problem(const std::string& key) {
  return fmt::format(
      "\"{}\" is not a case key (names of letters, digits and '_' between dots, e.g. model.alpha, or "
      "one chain's element, e.g. robot.forearm_length[2])",
      key);
}

/// A table of the study file: typed getters and a check that nothing unknown is left.
class StudyTable {
 public:
  StudyTable(const toml::table& t, std::string path, const std::string& file)
      : t_(t), path_(std::move(path)), file_(file) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    const toml::node* n = key.empty() ? nullptr : t_.get(key);
    const auto line = n ? n->source().begin.line : t_.source().begin.line;
    const std::string full = path_.empty() ? key : (key.empty() ? path_ : path_ + "." + key);
    throw StudyError(fmt::format("{}:{}: {}: {}", file_, line, full, what));
  }
  const toml::node* get(const std::string& key) const { return t_.get(key); }
  std::string string(const std::string& key, bool required) {
    const toml::node* n = get(key);
    if (!n) {
      if (required) fail(key, "missing required key");
      return {};
    }
    if (!n->is_string()) fail(key, "expected a string");
    return std::string(*n->value<std::string>());
  }
  std::optional<double> number(const std::string& key) {
    const toml::node* n = get(key);
    if (!n) return std::nullopt;
    const auto v = toml_number(*n);
    if (!v || !std::isfinite(*v)) fail(key, "expected a finite number");
    return *v;
  }
  double required_number(const std::string& key) {
    auto v = number(key);
    if (!v) fail(key, "missing required key");
    return *v;
  }
  std::optional<long> integer(const std::string& key) {
    const toml::node* n = get(key);
    if (!n) return std::nullopt;
    if (!n->is_integer()) fail(key, "expected an integer");
    return static_cast<long>(*n->value<std::int64_t>());
  }
  const toml::array* array(const std::string& key, bool required) {
    const toml::node* n = get(key);
    if (!n) {
      if (required) fail(key, "missing required key");
      return nullptr;
    }
    if (!n->is_array()) fail(key, "expected an array");
    return n->as_array();
  }
  /// Checked first, so that a misspelt key is reported as such, not as a missing one.
  void only(const std::vector<std::string>& known) const {
    for (auto&& [k, node] : t_) {
      const std::string key(k.str());
      if (std::find(known.begin(), known.end(), key) == known.end()) {
        std::string list;
        for (const auto& s : known) list += (list.empty() ? "" : ", ") + s;
        throw StudyError(fmt::format("{}:{}: {}: unknown key (valid: {})", file_, node.source().begin.line,
                                     path_.empty() ? key : path_ + "." + key, list));
      }
    }
  }

 private:
  const toml::table& t_;
  std::string path_;
  const std::string& file_;
};

/// A value as the TOML text --set takes (numbers in their shortest exact form: 0.2, not 0.20000000000000001).
std::string literal(const toml::node& n) {
  if (const auto* x = n.as_floating_point()) return fmt::format("{}", x->get());
  if (const auto* a = n.as_array()) {
    std::string out = "[";
    for (const toml::node& v : *a) out += (out.size() > 1 ? ", " : "") + literal(v);
    return out + "]";
  }
  std::ostringstream out;
  n.visit([&](auto&& v) { out << v; });
  return out.str();
}

/// [set]: dotted keys (nested tables) flattened to "key=value".
void flatten(const toml::table& t, const std::string& prefix, std::vector<std::string>& out) {
  for (auto&& [k, node] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = node.as_table())
      flatten(*sub, key, out);
    else
      out.push_back(key + "=" + literal(node));
  }
}

constexpr long kMaxPoints = 10'000'000;

/// `points`: the product of the axes read before this one, so that an axis that would take the
/// study over kMaxPoints is refused before its values are made (three axes of 1e7 took 2 GB).
StudyAxis read_grid_axis(StudyTable t, double points) {
  t.only({"key", "values", "start", "stop", "num"});
  StudyAxis axis;
  axis.key = t.string("key", true);
  if (!is_case_key(axis.key)) t.fail("key", key_problem(axis.key));
  if (const toml::array* values = t.array("values", false)) {
    if (t.get("start") || t.get("stop") || t.get("num")) t.fail("values", "give values or start/stop/num, not both");
    for (const toml::node& v : *values) axis.values.push_back(literal(v));
  } else {
    const double start = t.required_number("start"), stop = t.required_number("stop");
    const long num = t.integer("num").value_or(0);
    if (num < 1 || num > kMaxPoints) t.fail("num", fmt::format("must be 1 to {}", kMaxPoints));
    if (points * static_cast<double>(num) > static_cast<double>(kMaxPoints))
      t.fail("num", fmt::format("the grid would have {:.3g} points, more than {}", points * static_cast<double>(num),
                                kMaxPoints));
    for (long k = 0; k < num; ++k) {
      // start (1 - f) + stop f: the end points exactly (start + (stop - start) f missed stop by an
      // ulp, which then failed the key's range), and no overflow of stop - start over all doubles.
      const double f = num == 1 ? 0.0 : static_cast<double>(k) / static_cast<double>(num - 1);
      const double x = k == num - 1 && num > 1 ? stop : start * (1.0 - f) + stop * f;
      axis.values.push_back(fmt::format("{}", x));  // shortest text that reads back as x
    }
  }
  if (axis.values.empty()) t.fail("values", "needs at least one value");
  return axis;
}

ZipGroup read_zip(StudyTable t) {
  t.only({"keys", "values", "name", "labels"});
  const toml::array* keys = t.array("keys", true);
  const toml::array* rows = t.array("values", true);
  ZipGroup group;
  std::vector<StudyAxis>& axes = group.axes;
  for (const toml::node& k : *keys) {
    if (!k.is_string()) t.fail("keys", "expected an array of key names");
    axes.push_back({std::string(*k.value<std::string>()), {}});
    if (!is_case_key(axes.back().key)) t.fail("keys", key_problem(axes.back().key));
  }
  if (axes.empty()) t.fail("keys", "needs at least one key");
  for (const toml::node& row : *rows) {
    const toml::array* r = row.as_array();
    if (!r || r->size() != axes.size())
      t.fail("values", fmt::format("each row needs {} values, one per key", axes.size()));
    for (std::size_t i = 0; i < axes.size(); ++i) axes[i].values.push_back(literal(*r->get(i)));
  }
  if (rows->empty()) t.fail("values", "needs at least one row");
  if (const toml::node* name = t.get("name")) {
    // One name, or several (a label of each per row).
    if (name->is_string())
      group.names.emplace_back(*name->value<std::string>());
    else if (const toml::array* names = name->as_array())
      for (const toml::node& n : *names) {
        if (!n.is_string()) t.fail("name", "expected a name or an array of names");
        group.names.emplace_back(*n.value<std::string>());
      }
    else
      t.fail("name", "expected a name or an array of names");
    const auto name_char = [](unsigned char c) { return std::isalnum(c) || c == '_'; };
    for (const std::string& n : group.names)
      if (n.empty() || !std::all_of(n.begin(), n.end(), name_char))
        t.fail("name",
               fmt::format(
                   "\"{}\": a group's name is letters, digits and underscores (it names the study file's column)", n));
    if (group.names.empty()) t.fail("name", "needs at least one name");
  }
  const std::size_t names = group.names.size();
  if (const toml::array* labels = t.array("labels", false)) {
    if (names == 0) t.fail("labels", "labels need a name for the group (name = \"motor\")");
    const std::string one_row = names == 1 ? "a string" : fmt::format("an array of {} strings (one per name)", names);
    for (const toml::node& l : *labels) {
      std::vector<std::string> row;
      if (l.is_string() && names == 1)
        row.emplace_back(*l.value<std::string>());
      else if (const toml::array* a = l.as_array(); a && a->size() == names)
        for (const toml::node& x : *a) {
          if (!x.is_string()) t.fail("labels", fmt::format("each row's label is {}", one_row));
          row.emplace_back(*x.value<std::string>());
        }
      else
        t.fail("labels", fmt::format("each row's label is {}", one_row));
      group.labels.push_back(std::move(row));
    }
    if (group.labels.size() != rows->size())
      t.fail("labels", fmt::format("needs one label per row ({}), got {}", rows->size(), group.labels.size()));
  } else if (names > 0) {
    t.fail("name", "a named group needs labels, one per row");
  }
  return group;
}

std::vector<double> number_array(StudyTable& t, const std::string& key, std::size_t rows) {
  std::vector<double> out;
  const toml::array* a = t.array(key, false);
  if (!a) return out;
  for (const toml::node& n : *a) {
    const auto v = toml_number(n);
    if (!v) t.fail(key, "expected an array of numbers, one per design");
    out.push_back(*v);  // (nan: not known, e.g. a price the catalogue does not give)
  }
  if (out.size() != rows) t.fail(key, fmt::format("needs one number per design ({}), got {}", rows, out.size()));
  return out;
}

SizeSpec read_size(StudyTable t, const StudyDefinition& s) {
  t.only({"objective", "top", "mass", "price", "rotor_inertia", "candidates", "pruned", "varied"});
  if (s.zipped.empty() || !s.grid.empty() || s.samples > 0)
    t.fail("", "a sizing search is one [[zip]] group of designs (its rows), nothing else varied");
  SizeSpec z;
  const std::string objective = t.string("objective", false);
  if (!objective.empty()) z.objective = objective;
  if (std::find(kSizeObjectives.begin(), kSizeObjectives.end(), z.objective) == kSizeObjectives.end())
    t.fail("objective", fmt::format("unknown value \"{}\" (valid: {})", z.objective, fmt::join(kSizeObjectives, ", ")));
  z.top = t.integer("top").value_or(z.top);
  if (z.top < 1) t.fail("top", "must be at least 1");
  const std::size_t rows = s.zipped.front().axes.front().values.size();
  z.mass = number_array(t, "mass", rows);
  z.price = number_array(t, "price", rows);
  z.rotor_inertia = number_array(t, "rotor_inertia", rows);
  if (z.objective == "price" &&
      (z.price.empty() || std::any_of(z.price.begin(), z.price.end(), [](double p) { return std::isnan(p); })))
    t.fail("objective", "price: the catalogues do not give every design's price");
  if ((z.objective == "mass" && z.mass.empty()) || (z.objective == "rotor_inertia" && z.rotor_inertia.empty()))
    t.fail("objective", fmt::format("{}: needs {} (one per design)", z.objective, z.objective));
  z.candidates = t.integer("candidates").value_or(static_cast<long>(rows));
  for (auto [key, into] : {std::pair{"pruned", &z.pruned}, std::pair{"varied", &z.varied}})
    if (const toml::array* p = t.array(key, false))
      for (const toml::node& n : *p) {
        if (!n.is_string()) t.fail(key, "expected an array of strings");
        into->emplace_back(*n.value<std::string>());
      }
  return z;
}

RandomParameter read_random_parameter(StudyTable t) {
  t.only({"key", "distribution", "low", "high", "mean", "std"});
  RandomParameter p;
  p.key = t.string("key", true);
  if (!is_case_key(p.key)) t.fail("key", key_problem(p.key));
  const std::string d = t.string("distribution", false);
  if (d.empty() || d == "uniform") {
    p.distribution = RandomParameter::Distribution::uniform;
    p.low = t.required_number("low");
    p.high = t.required_number("high");
    if (!(p.high >= p.low)) t.fail("high", "must not be below low");
  } else if (d == "normal") {
    p.distribution = RandomParameter::Distribution::normal;
    p.mean = t.required_number("mean");
    p.std = t.required_number("std");
    if (!(p.std >= 0)) t.fail("std", "must not be negative");
  } else {
    t.fail("distribution", fmt::format("unknown value \"{}\" (valid: uniform, normal)", d));
  }
  return p;
}

void check_size(const StudyDefinition& s, const std::string& where) {
  double points = 1;
  for (const auto& a : s.grid) points *= static_cast<double>(a.values.size());
  for (const auto& z : s.zipped) points *= static_cast<double>(z.axes.front().values.size());
  if (s.samples > 0) points *= static_cast<double>(s.samples);
  if (points > kMaxPoints)
    throw StudyError(fmt::format("{}: the study has {:.3g} points, more than {}", where, points, kMaxPoints));
}

}  // namespace

StudyDefinition load_study(const std::filesystem::path& file) {
  return parse_study(read_toml_file_as<StudyError>(file, "study file"), file.string());
}

StudyDefinition parse_study(const std::string& text, const std::string& source) {
  const std::filesystem::path file(source);
  StudyDefinition s;
  s.source = source;
  s.text = text;
  if (auto deep = find_deep_nesting(text))
    throw StudyError(fmt::format("{}:{}: {}", source, deep->line, deep->description));
  toml::table doc;
  try {
    doc = toml::parse(s.text, s.source);
  } catch (const toml::parse_error& e) {
    throw StudyError(fmt::format("{}:{}:{}: syntax error: {}", s.source, e.source().begin.line, e.source().begin.column,
                                 e.description()));
  }
  StudyTable root(doc, "", s.source);
  root.only({"case", "keep_runs", "set", "grid", "zip", "random", "size"});
  const std::string base = root.string("case", true);
  s.base_case = file.parent_path() / base;
  if (const toml::node* k = root.get("keep_runs")) {
    if (!k->is_boolean()) root.fail("keep_runs", "expected true or false");
    s.keep_runs = *k->value<bool>();
  }
  if (const toml::node* set = root.get("set")) {
    if (!set->is_table()) root.fail("set", "expected a table of case keys");
    flatten(*set->as_table(), "", s.fixed);
  }
  auto tables = [&](const std::string& key) {
    std::vector<const toml::table*> out;
    if (const toml::node* n = root.get(key)) {
      const toml::array* a = n->as_array();
      if (!a) root.fail(key, fmt::format("expected [[{}]] tables", key));
      for (const toml::node& t : *a) {
        if (!t.is_table()) root.fail(key, fmt::format("expected [[{}]] tables", key));
        out.push_back(t.as_table());
      }
    }
    return out;
  };
  double grid_points = 1;
  for (const toml::table* t : tables("grid")) {
    s.grid.push_back(read_grid_axis(StudyTable(*t, "grid", s.source), grid_points));
    grid_points *= static_cast<double>(s.grid.back().values.size());
  }
  for (const toml::table* t : tables("zip")) s.zipped.push_back(read_zip(StudyTable(*t, "zip", s.source)));
  if (const toml::node* r = root.get("random")) {
    if (!r->is_table()) root.fail("random", "expected a [random] table");
    StudyTable t(*r->as_table(), "random", s.source);
    t.only({"method", "samples", "seed", "parameter"});
    const std::string method = t.string("method", false);
    if (method == "latin_hypercube")
      s.latin_hypercube = true;
    else if (!method.empty() && method != "monte_carlo")
      t.fail("method", fmt::format("unknown value \"{}\" (valid: monte_carlo, latin_hypercube)", method));
    s.samples = t.integer("samples").value_or(0);
    if (s.samples < 1 || s.samples > kMaxPoints) t.fail("samples", fmt::format("must be 1 to {}", kMaxPoints));
    if (auto seed = t.integer("seed")) s.seed = static_cast<std::uint64_t>(*seed);
    const toml::array* params = t.array("parameter", true);
    for (const toml::node& p : *params) {
      if (!p.is_table()) t.fail("parameter", "expected [[random.parameter]] tables");
      s.random.push_back(read_random_parameter(StudyTable(*p.as_table(), "random.parameter", s.source)));
    }
    if (s.random.empty()) t.fail("parameter", "needs at least one [[random.parameter]]");
  }
  if (const toml::node* z = root.get("size")) {
    if (!z->is_table()) root.fail("size", "expected a [size] table");
    s.size = read_size(StudyTable(*z->as_table(), "size", s.source), s);
  }
  std::set<std::string> keys;
  for (const std::string& k : varied_keys(s))
    if (!keys.insert(k).second) throw StudyError(fmt::format("{}: {} is varied twice", s.source, k));
  for (const std::string& n : label_names(s))
    if (!keys.insert(n).second) throw StudyError(fmt::format("{}: {} names two columns of the study", s.source, n));
  if (keys.empty()) throw StudyError(fmt::format("{}: nothing varies: add [[grid]], [[zip]] or [random]", s.source));
  check_size(s, s.source);
  return s;
}

StudyDefinition study_from_arguments(const std::filesystem::path& base_case, const std::vector<std::string>& vary) {
  StudyDefinition s;
  s.base_case = base_case;
  for (const std::string& arg : vary) {
    const auto eq = arg.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == arg.size())
      throw StudyError(fmt::format("--vary {}: expected KEY=V1,V2,...", arg));
    StudyAxis axis{arg.substr(0, eq), {}};
    if (!is_case_key(axis.key)) throw StudyError(fmt::format("--vary {}: {}", arg, key_problem(axis.key)));
    std::stringstream values(arg.substr(eq + 1));
    for (std::string v; std::getline(values, v, ',');) {
      if (v.empty()) throw StudyError(fmt::format("--vary {}: empty value", arg));
      // A comment or a line break would end the value the run sees early ("0.9 #=0.5" runs 0.9).
      if (v.front() != '"' && v.front() != '\'' && v.find_first_of("#\n") != std::string::npos)
        throw StudyError(fmt::format("--vary {}: the value '{}' holds a comment or a line break", arg, v));
      axis.values.push_back(v);
    }
    s.grid.push_back(axis);
    s.text += kVaryPrefix + arg + "\n";
  }
  if (s.grid.empty()) throw StudyError("sweep: give a study file, or --case with at least one --vary");
  std::set<std::string> keys;
  for (const auto& a : s.grid)
    if (!keys.insert(a.key).second) throw StudyError(fmt::format("--vary {}: the key is varied twice", a.key));
  check_size(s, "--vary");
  return s;
}

StudyDefinition study_from_text(const std::string& text, const std::string& source,
                                const std::filesystem::path& base_case) {
  if (!text.starts_with(kVaryPrefix)) {
    StudyDefinition s = parse_study(text, source);
    s.base_case = base_case;  // as the study resolved it where it ran
    return s;
  }
  std::vector<std::string> vary;
  std::stringstream lines(text);
  for (std::string line; std::getline(lines, line);)
    if (line.starts_with(kVaryPrefix)) vary.push_back(line.substr(kVaryPrefix.size()));
  return study_from_arguments(base_case, vary);
}

StudyShard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  StudyShard shard;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("");
    std::size_t used = 0;
    shard.index = std::stol(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("");
    shard.count = std::stol(text.substr(slash + 1), &used);
    if (used != text.size() - slash - 1) throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw StudyError(fmt::format("--shard {}: expected I/N, e.g. 0/4", text));
  }
  if (shard.count < 1 || shard.index < 0 || shard.index >= shard.count)
    throw StudyError(fmt::format("--shard {}: needs 0 <= I < N", text));
  return shard;
}

}  // namespace deltasim
