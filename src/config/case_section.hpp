#pragma once
// Reading one TOML table of a case, for the schema readers (case_schema.hpp): typed getters that
// remember the keys asked for, so that a key left over is refused with the nearest known name
// ("did you mean"), and errors that name where a value came from (FILE:LINE, or the --set
// argument that set it). Internal to src/config.
#include <array>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "deltasim/config/case_file.hpp"  // nearest(): the rule for every suggestion

namespace deltasim::case_reader {

/// Where keys came from: the case file, or a --set argument.
struct Origin {
  std::string file;
  std::map<std::string, std::string> overrides;  // dotted path -> "--set path=value"
  std::vector<std::string> override_order;       // the overridden paths, as applied
  /// Every dotted key the reader has asked for so far: the vocabulary for "did you mean".
  mutable std::set<std::string> known;

  /// `--set KEY[i]=VALUE`: element i of a key that takes one value per chain or arm, applied by
  /// the reader over the file's value (or the default), so that a key absent from the file works.
  struct Element {
    int index;
    toml::table value;  ///< "v = VALUE"
    std::string where;  ///< the --set argument
  };
  std::map<std::string, std::vector<Element>> elements;  // dotted path -> in the order given
  mutable std::set<std::string> elements_read;           // the paths a reader applied

  /// The --set argument that set `path`, a table above it or a key below it; empty if none.
  std::string argument_for(const std::string& path) const;

  /// `depends`: keys (or tables) whose values the check of `path` also reads. A value set by
  /// --set is reported at that argument even when the key that checks it sits in the file
  /// (--set trajectory.across=1 making the path unreachable is not the file's trajectory.kind).
  std::string where(const std::string& path, const toml::source_region& src,
                    const std::vector<std::string>& depends = {}) const;
};

/// One TOML table being read: typed getters that remember which keys they were asked for, so
/// anything left over is an unknown key (with the nearest known name suggested).
class Section {
 public:
  Section(const toml::table* table, std::string path, const Origin& origin)
      : table_(table), path_(std::move(path)), origin_(origin) {}

  /// `depends`: other keys (dotted, from the root) the check read; see Origin::where.
  [[noreturn]] void fail(const std::string& key, const std::string& what,
                         const std::vector<std::string>& depends = {}) const;

  bool has(const std::string& key);
  /// has(key), or one of its elements set by `--set KEY[i]=VALUE`.
  bool given(const std::string& key);

  std::optional<double> number(const std::string& key);
  double number(const std::string& key, double fallback) { return number(key).value_or(fallback); }
  double required_number(const std::string& key);

  std::optional<long> integer(const std::string& key);
  std::optional<bool> boolean(const std::string& key);
  std::optional<std::string> string(const std::string& key);

  template <typename Enum>
  std::optional<Enum> choice(const std::string& key, const std::vector<std::pair<std::string, Enum>>& choices) {
    auto s = string(key);
    if (!s) return std::nullopt;
    return pick(key, *s, choices);
  }

  template <typename Enum>
  Enum pick(const std::string& key, const std::string& s,
            const std::vector<std::pair<std::string, Enum>>& choices) const {
    std::vector<std::string> names;
    for (const auto& [name, value] : choices) {
      if (name == s) return value;
      names.push_back(name);
    }
    const std::string near = nearest(s, names);
    fail(key, fmt::format("unknown value \"{}\" (valid: {}){}", s, fmt::join(names, ", "),
                          near.empty() ? "" : fmt::format("; did you mean \"{}\"?", near)));
  }

  std::optional<std::array<double, 3>> vec3(const std::string& key);

  /// An array of numbers.
  std::optional<std::vector<double>> number_list(const std::string& key);

  /// An array of [x, y, z] arrays.
  std::optional<std::vector<std::array<double, 3>>> vec3_list(const std::string& key);

  /// A number for all three arms (chains), or an array of one number per arm, with any
  /// `--set KEY[i]=VALUE` applied over it; where the key is absent, over `fallback` (the
  /// default), and with no fallback such an element is an error.
  std::optional<std::array<double, 3>> per_motor(const std::string& key,
                                                 std::optional<std::array<double, 3>> fallback = std::nullopt);

  /// "arm 2: " where `key` holds one value per arm, to name the arm in a message; else "".
  std::string arm_prefix(const std::string& key, int i) const;

  std::optional<std::array<std::string, 3>> per_motor_string(const std::string& key);

  Section sub(const std::string& key);

  /// A value against its physical range (docs/case-format.md lists them): far outside it the
  /// solver would fail later with a message about something else.
  /// `which` names the arm of a per-arm array ("arm 2: ").
  void check_range(const std::string& key, double x, double lo, double hi, const char* unit,
                   const std::string& which = "") const;
  void check_range(const std::string& key, const std::array<double, 3>& v, double lo, double hi,
                   const char* unit) const;

  /// Reject keys nobody asked for.
  void finish() const;

  /// What one of three values belongs to: "chain" in [robot], else "arm".
  const char* unit_name() const;

  std::string join(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const std::string& path() const { return path_; }

 private:
  /// A misspelt table corrected below it too, as far as its (first) keys are near known ones,
  /// extending the typed and the fixed path alike: Robot.Forearm_Length -> robot.forearm_length;
  /// drive.motr.Kt -> drive.motor (Kt is near no key of drive.motor).
  void correct_below(std::string& typed, std::string& fixed, const toml::node& node) const;

  static std::string describe(const toml::node& n);
  double to_number(const std::string& key, const toml::node& n, const std::string& which = "") const;

  const toml::table* table_;
  std::string path_;
  const Origin& origin_;
  std::vector<std::string> known_;
};

}  // namespace deltasim::case_reader
