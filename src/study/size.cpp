#include "deltasim/study/size.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <optional>
#include <thread>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "deltasim/analysis/inverse_run.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/config/catalog.hpp"
#include "deltasim/config/toml_bounds.hpp"
#include "deltasim/study/design.hpp"
#include "deltasim/study/ranking.hpp"
#include "study_parts.hpp"

namespace deltasim {
namespace {

/// One combination of the search: a motor, a gearbox at one of its ratios, a --vary point.
struct Candidate {
  const CatalogEntry* motor;
  const CatalogEntry* gearbox;
  double ratio;
  std::vector<std::pair<std::string, std::string>> varied;  ///< key -> TOML literal
  std::vector<std::string> overrides() const {
    std::vector<std::string> o = motor->overrides();
    for (std::string& s : gearbox->overrides()) o.push_back(std::move(s));
    o.push_back(fmt::format("drive.gearbox.ratio={}", ratio));
    for (const auto& [key, value] : varied) o.push_back(key + "=" + value);
    return o;
  }
  std::string describe() const {
    std::string out = fmt::format("{} + {} {:g}:1", motor->name, gearbox->name, ratio);
    for (const auto& [key, value] : varied) out += fmt::format(", {}={}", key, value);
    return out;
  }
};

/// Whether the case file gives `dotted` (a catalogue name, say).
bool case_names(const std::string& case_text, const std::string& dotted) {
  try {
    const toml::table doc = toml::parse(case_text);
    return doc.at_path(dotted).node() != nullptr;
  } catch (const toml::parse_error&) {
    return false;  // (parse_case reported it already)
  }
}

Catalog read_catalog(const std::string& file, bool motors) {
  Catalog c = file.empty() ? (motors ? bundled_motor_catalog() : bundled_gearbox_catalog()) : load_catalog(file);
  if ((motors ? c.motors : c.gearboxes).empty())
    throw CatalogError(fmt::format("{}: no [[{}]] entries", c.source, motors ? "motor" : "gearbox"));
  return c;
}

/// Each entry against the base case's own ranges and rules, named by its file, line and name.
void check_entries(const std::vector<CatalogEntry>& entries, const char* kind, const Catalog& catalog,
                   const std::string& case_text, const std::string& case_name, const std::vector<std::string>& set) {
  for (const CatalogEntry& e : entries) {
    try {
      std::vector<std::string> o = set;
      for (std::string& x : e.overrides()) o.push_back(std::move(x));
      (void)parse_case(case_text, case_name, o);
    } catch (const CaseError& error) {
      // At the line of the key the case's rule names, where it names one of the entry's.
      const std::string what = error.what();
      int line = e.line;
      for (std::size_t k = 0; k < e.keys.size(); ++k)
        if (what.find("--set " + e.keys[k].first + "=") != std::string::npos) line = e.key_lines[k];
      throw CatalogError(fmt::format("{}:{}: {} '{}': {}", catalog.source, line, kind, e.name, what));
    }
  }
}

/// The keys a design sets, in order: every entry's, so that every row of the zip group has each.
/// A key some entries leave out takes the base case's value there.
std::vector<std::string> design_keys(const Catalog& motors, const Catalog& gearboxes,
                                     const std::vector<std::string>& vary) {
  std::vector<std::string> keys;
  auto add = [&](const std::string& k) {
    if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  };
  for (const CatalogEntry& e : motors.motors)
    for (const auto& [k, v] : e.keys) add(k);
  for (const CatalogEntry& e : gearboxes.gearboxes)
    for (const auto& [k, v] : e.keys) add(k);
  add("drive.gearbox.ratio");
  for (const std::string& k : vary) add(k);
  return keys;
}

/// The base case's value of one of the keys an entry may leave out, as a TOML literal.
std::string base_value(const CaseConfig& c, const std::string& key) {
  const DriveConfig& d = c.drive;
  auto per_arm = [](auto get) {
    const double a = get(0), b = get(1), x = get(2);
    return a == b && b == x ? fmt::format("{}", a) : fmt::format("[{}, {}, {}]", a, b, x);
  };
  if (key == "drive.current_loop.current_limit") return fmt::format("{}", d.current_loop.current_limit);
  if (key == "drive.motor.resistance_temperature")
    return per_arm([&](int i) { return d.motors[i].resistance_temperature; });
  if (key == "drive.gearbox.coulomb_speed") return per_arm([&](int i) { return d.gearboxes[i].coulomb_speed; });
  if (key == "drive.gearbox.power_smoothing") return per_arm([&](int i) { return d.gearboxes[i].power_smoothing; });
  throw CatalogError(fmt::format("{}: required of every catalogue entry", key));
}

std::string toml_string(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    if (ch == '\n') {
      out += "\\n";
      continue;
    }
    out += ch;
  }
  return out + "\"";
}

std::string toml_number_literal(double x) {
  if (std::isnan(x)) return "nan";
  return fmt::format("{}", x);
}

/// The smallest of a run's envelope margins, named: "shaft_speed_margin 0.83, motor 1".
std::string least_margin_text(const RunMetrics& m) {
  const std::array<std::pair<const char*, const Vec3*>, 6> margins{
      {{"rated_torque_margin", &m.rated_torque_margin},
       {"peak_torque_margin", &m.peak_torque_margin},
       {"supply_margin", &m.supply_margin},
       {"shaft_speed_margin", &m.shaft_speed_margin},
       {"gearbox_rated_torque_margin", &m.gearbox_rated_torque_margin},
       {"gearbox_peak_torque_margin", &m.gearbox_peak_torque_margin}}};
  std::string out;
  double least = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < margins.size(); ++k)
    for (int i = 0; i < 3; ++i)
      if (const double x = (*margins[k].second)[i]; std::isfinite(x) && x < least) {
        least = x;
        out = fmt::format("{} {:.3g}, {} {}", margins[k].first, x, k < 4 ? "motor" : "arm", i + 1);
      }
  return out;
}

/// What the plan of one combination says before simulating: why it is ruled out (nothing: it
/// is simulated), and its smallest margin (for the nearest designs where every one is).
struct PlanVerdict {
  std::optional<std::string> reason;
  double margin = -std::numeric_limits<double>::infinity();
};

PlanVerdict plan_verdict(const std::string& case_text, const std::string& case_name,
                         const std::vector<std::string>& set, const Candidate& c) {
  try {
    std::vector<std::string> o = set;
    for (std::string& x : c.overrides()) o.push_back(std::move(x));
    const CaseConfig config = parse_case(case_text, case_name, o);
    const InverseSummary plan = run_inverse(config, nullptr);
    const RunSummary& s = plan.sizing;
    const double required = config.requirements.margin;
    RunMetrics m;
    m.rated_torque_margin = s.rated_torque_margin;
    m.peak_torque_margin = s.peak_torque_margin;
    m.supply_margin = s.supply_margin;
    m.shaft_speed_margin = s.shaft_speed_margin;
    m.gearbox_rated_torque_margin = s.gearbox_rated_torque_margin;
    m.gearbox_peak_torque_margin = s.gearbox_peak_torque_margin;
    const double least = smallest_margin(m);
    if (least < kPruneShare * required)
      return {fmt::format("{}: {} (the plan's needs, before simulating)", c.describe(), least_margin_text(m)), least};
    return {std::nullopt, least};
  } catch (const std::exception& e) {
    return {fmt::format("{}: {}", c.describe(), e.what()),
            -std::numeric_limits<double>::infinity()};  // a start it cannot hold
  }
}

}  // namespace

StudyDefinition size_study(const std::filesystem::path& case_file, const SizeOptions& options) {
  const std::string case_text = read_toml_file_as<CaseError>(case_file, "case file");
  const std::string case_name = case_file.string();
  const CaseConfig base = parse_case(case_text, case_name, options.set);
  if (base.drive.mode != DriveMode::position)
    throw StudyError(fmt::format(
        "size: {} has no drives in the loop: a search sizes drives ([drive] mode = \"position\")", case_name));
  if (base.trajectory.kind == TrajectoryKind::none)
    throw StudyError(fmt::format("size: {} plans no [trajectory]: a search sizes the drives for a cycle", case_name));
  if (std::find(kSizeObjectives.begin(), kSizeObjectives.end(), options.objective) == kSizeObjectives.end())
    throw StudyError(
        fmt::format("size: --objective {}: unknown (valid: {})", options.objective, fmt::join(kSizeObjectives, ", ")));
  if (options.top < 1) throw StudyError("size: --top must be at least 1");
  const Catalog motors = read_catalog(options.motors, true);
  const Catalog gearboxes = read_catalog(options.gearboxes, false);
  if (options.objective == "price") {
    for (const auto* list : {&motors.motors, &gearboxes.gearboxes})
      for (const CatalogEntry& e : *list)
        if (!e.price)
          throw CatalogError(fmt::format("{}:{}: '{}' has no price: --objective price needs every entry's",
                                         list == &motors.motors ? motors.source : gearboxes.source, e.line, e.name));
  }
  // The search chooses what the catalogues set: a --set or --vary of one of those keys, or a
  // case that names an entry, would be overridden by every design or override it.
  const std::vector<std::string> chosen = design_keys(motors, gearboxes, {});
  auto key_of = [](const std::string& arg) { return arg.substr(0, arg.find('=')); };
  for (const auto& [what, args] : {std::pair{"--set", &options.set}, std::pair{"--vary", &options.vary}})
    for (const std::string& a : *args)
      if (std::find(chosen.begin(), chosen.end(), key_of(a)) != chosen.end())
        throw StudyError(
            fmt::format("size: {} {}: the search sets {} for each design (from the catalogues)", what, a, key_of(a)));
  for (const char* named : {"drive.motor.catalog", "drive.gearbox.catalog"}) {
    const bool in_set =
        std::any_of(options.set.begin(), options.set.end(), [&](const std::string& a) { return key_of(a) == named; });
    if (in_set || case_names(case_text, named))
      throw StudyError(fmt::format("size: {} names {}: the search chooses the {}; remove it",
                                   in_set ? "--set" : case_name, named,
                                   std::string(named) == "drive.motor.catalog" ? "motor" : "gearbox"));
  }
  check_entries(motors.motors, "motor", motors, case_text, case_name, options.set);
  check_entries(gearboxes.gearboxes, "gearbox", gearboxes, case_text, case_name, options.set);
  for (double r : options.ratios) {
    const bool offered = std::any_of(
        gearboxes.gearboxes.begin(), gearboxes.gearboxes.end(),
        [r](const CatalogEntry& g) { return std::find(g.ratios.begin(), g.ratios.end(), r) != g.ratios.end(); });
    if (!offered)
      throw CatalogError(fmt::format("size: --ratios {:g}: no gearbox of {} offers it", r, gearboxes.source));
  }

  // The --vary points, as a sweep would expand them.
  std::vector<std::vector<std::pair<std::string, std::string>>> vary_points{{}};
  std::vector<std::string> vary_keys;
  if (!options.vary.empty()) {
    const StudyDefinition grid = study_from_arguments(case_file, options.vary);
    vary_keys = varied_keys(grid);
    vary_points.clear();
    for (const StudyPoint& p : expand_study(grid)) {
      // Each point is a case of its own: a bad value is bad input, not a design the plan rules out.
      std::vector<std::string> o = options.set;
      for (const auto& [key, value] : p.values) o.push_back(key + "=" + value);
      try {
        (void)parse_case(case_text, case_name, o);
      } catch (const CaseError& e) {
        throw StudyError(fmt::format("size: --vary: {}", e.what()));
      }
      vary_points.push_back(p.values);
    }
  }
  std::vector<Candidate> candidates;
  double count = 0;
  for (const CatalogEntry& g : gearboxes.gearboxes)
    for (double r : g.ratios)
      if (options.ratios.empty() || std::find(options.ratios.begin(), options.ratios.end(), r) != options.ratios.end())
        count += static_cast<double>(motors.motors.size() * vary_points.size());
  if (count > static_cast<double>(kMaxSizeCombinations))
    throw StudyError(fmt::format("size: {:.0f} combinations, more than {}: narrow the catalogues, --ratios or --vary",
                                 count, kMaxSizeCombinations));
  for (const CatalogEntry& m : motors.motors)
    for (const CatalogEntry& g : gearboxes.gearboxes)
      for (double r : g.ratios) {
        if (!options.ratios.empty() &&
            std::find(options.ratios.begin(), options.ratios.end(), r) == options.ratios.end())
          continue;
        for (const auto& v : vary_points) candidates.push_back({&m, &g, r, v});
      }

  // Pruning: the plan's needs of every combination (inverse dynamics, a few ms each), in threads.
  std::vector<PlanVerdict> plans(candidates.size());
  if (options.prune) {
    std::atomic<std::size_t> next{0};
    auto worker = [&] {
      for (std::size_t i; (i = next++) < candidates.size();)
        plans[i] = plan_verdict(case_text, case_name, options.set, candidates[i]);
    };
    study_parts::run_on_threads(options.threads, candidates.size(), worker);
  }
  std::vector<const Candidate*> survivors;
  std::vector<std::string> reasons;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (plans[i].reason)
      reasons.push_back(*plans[i].reason);
    else
      survivors.push_back(&candidates[i]);
  }
  if (survivors.empty()) {
    // No feasible design (exit 1): the nearest by their plan's smallest margin, and what limits each.
    std::vector<std::size_t> order(candidates.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return plans[a].margin != plans[b].margin ? plans[a].margin > plans[b].margin : a < b;
    });
    std::string shown;
    for (std::size_t i = 0; i < std::min<std::size_t>(static_cast<std::size_t>(options.top), order.size()); ++i)
      shown += "\n  " + *plans[order[i]].reason;
    throw Error(
        fmt::format("size: no design is feasible: every one of the {} combinations fails by its plan's needs, before "
                    "simulating (--no-prune runs them anyway); the nearest:{}",
                    candidates.size(), shown),
        kExitFailed);
  }

  // The study file text: one zip group whose rows are the designs.
  const std::vector<std::string> keys = design_keys(motors, gearboxes, vary_keys);
  std::string text = fmt::format("# deltasim size: {} with the motors of {} and the gearboxes of {}\n", case_name,
                                 motors.source, gearboxes.source);
  text += "case = " + toml_string(std::filesystem::absolute(case_file).lexically_normal().string()) + "\n";
  if (!options.set.empty()) {
    // As --set applies them: the last value of a key given twice.
    std::vector<std::pair<std::string, std::string>> set;
    for (const std::string& o : options.set) {
      const std::size_t eq = o.find('=');
      if (eq == std::string::npos || eq == 0) throw StudyError(fmt::format("size: --set {}: expected KEY=VALUE", o));
      const std::string key = o.substr(0, eq);
      set.erase(std::remove_if(set.begin(), set.end(), [&](const auto& kv) { return kv.first == key; }), set.end());
      set.emplace_back(key, o.substr(eq + 1));
    }
    text += "\n[set]\n";
    for (const auto& [key, value] : set) text += key + " = " + value + "\n";
  }
  text += "\n[[zip]]\n";
  text += "name = [\"motor\", \"gearbox\"]\nkeys = [";
  for (std::size_t k = 0; k < keys.size(); ++k) text += (k ? ", " : "") + toml_string(keys[k]);
  text += "]\nlabels = [\n";
  for (const Candidate* c : survivors)
    text += fmt::format("  [{}, {}],\n", toml_string(c->motor->name), toml_string(c->gearbox->name));
  text += "]\nvalues = [\n";
  for (const Candidate* c : survivors) {
    text += "  [";
    for (std::size_t k = 0; k < keys.size(); ++k) {
      std::string value;
      for (const CatalogEntry* e : {c->motor, c->gearbox})
        for (const auto& [key, x] : e->keys)
          if (key == keys[k]) value = toml_number_literal(x);
      if (keys[k] == "drive.gearbox.ratio") value = toml_number_literal(c->ratio);
      for (const auto& [key, literal] : c->varied)
        if (key == keys[k]) value = literal;
      if (value.empty()) value = base_value(base, keys[k]);
      text += (k ? ", " : "") + value;
    }
    text += "],\n";
  }
  text += "]\n\n[size]\n";
  // (--top only chooses what is printed: not part of the search, so --resume takes another.)
  text += fmt::format("objective = {}\ncandidates = {}\n", toml_string(options.objective), candidates.size());
  auto per_design = [&](const char* name, auto figure) {
    text += std::string(name) + " = [";
    for (std::size_t i = 0; i < survivors.size(); ++i)
      text += (i ? ", " : "") + toml_number_literal(figure(*survivors[i]));
    text += "]\n";
  };
  // Per design: three motors and three gearboxes.
  per_design("mass", [](const Candidate& c) { return 3 * (c.motor->mass + c.gearbox->mass); });
  per_design("price", [](const Candidate& c) {
    return c.motor->price && c.gearbox->price ? 3 * (*c.motor->price + *c.gearbox->price) : std::nan("");
  });
  per_design("rotor_inertia", [](const Candidate& c) { return c.motor->rotor_inertia; });
  text += "varied = [";
  for (std::size_t k = 0; k < vary_keys.size(); ++k) text += (k ? ", " : "") + toml_string(vary_keys[k]);
  text += "]\npruned = [\n";
  for (const std::string& r : reasons) text += "  " + toml_string(r) + ",\n";
  text += "]\n";
  StudyDefinition study = parse_study(text, case_name + " (deltasim size)");
  study.base_case_text = case_text;
  for (const std::string& f : {options.motors, options.gearboxes})
    if (!f.empty()) study.inputs.emplace_back(f);
  return study;
}

SweepSummary size_to_file(const std::filesystem::path& case_file, const SizeOptions& options, const std::string& output,
                          const SweepOptions& sweep) {
  return sweep_to_file(size_study(case_file, options), output, sweep);
}

}  // namespace deltasim
