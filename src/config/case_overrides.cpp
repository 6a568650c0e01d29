// `--set` arguments merged into a case document (case_overrides.hpp).
#include "case_overrides.hpp"

#include <optional>
#include <vector>

#include <fmt/format.h>

#include "deltasim/config/case_file.hpp"
#include "deltasim/config/toml_bounds.hpp"

namespace deltasim::case_reader {

namespace {

/// An argument as shown in messages: control characters escaped, long ones shortened.
std::string shown(const std::string& arg) {
  constexpr std::size_t kShown = 100;
  std::string out;
  for (const char c : arg.substr(0, kShown)) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n')
      out += "\\n";
    else if (c == '\t')
      out += "\\t";
    else if (u < 0x20 || u == 0x7f)
      out += fmt::format("\\x{:02x}", u);
    else
      out += c;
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

}  // namespace

void apply_override(toml::table& doc, const std::string& arg, Origin& origin) {
  const std::string where = "--set " + shown(arg);
  // A newline would let one argument set several keys (or silently drop the rest).
  for (const char c : arg)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      throw CaseError(fmt::format("{}: contains {}: give one KEY.PATH=VALUE per --set", where,
                                  c == '\n'   ? "a newline"
                                  : c == '\r' ? "a carriage return"
                                  : c == '\t' ? "a tab"
                                              : "a control character"));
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
  if (depth > kMaxTomlDepth)
    throw CaseError(fmt::format("{}: the key path has more than {} parts", where, kMaxTomlDepth));
  const std::string text = "v = " + value;
  // The value sits below the key path ("v" stands for its last part): together they get the
  // same bound as a case file.
  if (auto deep = find_deep_nesting(text, depth - 1)) throw CaseError(fmt::format("{}: {}", where, deep->description));
  toml::table* t = &doc;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    toml::node* n = t->get(parts[i]);
    if (!n) n = &t->insert_or_assign(parts[i], toml::table{}).first->second;
    t = n->as_table();
    if (!t) throw CaseError(fmt::format("{}: '{}' is not a table", where, parts[i]));
  }
  // An element is remembered under KEY[i]: a check that depends on the key's table ("robot") names
  // the argument, while an error in another element of KEY stays at the file's line.
  const std::string recorded = element ? fmt::format("{}[{}]", path, *element) : path;
  origin.overrides[recorded] = where;
  origin.override_order.push_back(recorded);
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

/// The document with the overrides applied; `origin` remembers them.
toml::table parse_document(const std::string& text, const std::string& source,
                           const std::vector<std::string>& overrides, Origin& origin) {
  if (auto deep = find_deep_nesting(text))
    throw CaseError(fmt::format("{}:{}: {}", source, deep->line, deep->description));
  toml::table doc;
  try {
    doc = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw CaseError(fmt::format("{}:{}:{}: syntax error: {}", source, e.source().begin.line, e.source().begin.column,
                                e.description()));
  }
  for (const auto& arg : overrides) apply_override(doc, arg, origin);
  return doc;
}

void check_elements_applied(const Origin& origin) {
  for (const auto& [path, elements] : origin.elements) {
    if (origin.elements_read.count(path)) continue;
    std::vector<std::string> known(origin.known.begin(), origin.known.end());
    const std::string near = nearest(path, known);
    // A key problem, as an unknown key is: every point of a study varying it would fail.
    throw UnknownCaseKey(origin.known.count(path)
                             ? fmt::format("{}: {}: [{}] sets one element of a key with one number per chain or "
                                           "arm (docs/case-format.md); give this key whole",
                                           elements.front().where, path, elements.front().index)
                             : fmt::format("{}: {}: unknown key{}", elements.front().where, path,
                                           near.empty() ? "" : fmt::format("; did you mean '{}'?", near)));
  }
}

}  // namespace deltasim::case_reader
