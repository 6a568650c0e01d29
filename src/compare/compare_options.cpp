// Tolerances for `compare`: the built-in defaults, the tolerance file, and the one check every
// tolerance passes, wherever it comes from.
#include "deltasim/compare/compare_options.hpp"

#include <cmath>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "../config/toml_number.hpp"

#include "deltasim/compare/run_data.hpp"
#include "deltasim/config/toml_bounds.hpp"

namespace deltasim {

CompareOptions default_compare_options() {
  CompareOptions o;
  TubeTolerance drift = o.defaults;
  drift.absolute = 1e-7;  // m^2 and m^2/s: the level of the integration error, not of the signal
  o.per_signal["diagnostics/constraint"] = drift;
  o.per_signal["diagnostics/constraint_velocity"] = drift;
  TubeTolerance energy = o.defaults;
  energy.absolute = 1e-6;  // J
  o.per_signal["diagnostics/energy"] = energy;
  return o;
}

void check_tolerance_value(const std::string& where, double value) {
  if (!(value >= 0) || !std::isfinite(value))
    throw CompareError(fmt::format("{}: expected a non-negative finite number, got {}", where, value));
}

void check_tolerance_options(const TubeTolerance& t) {
  check_tolerance_value("--relative", t.relative);
  check_tolerance_value("--range", t.range);
  check_tolerance_value("--absolute", t.absolute);
  check_tolerance_value("--time", t.time);
}

CompareOptions load_tolerance_file(const std::string& path, CompareOptions base) {
  toml::table doc;
  try {
    doc = toml::parse(read_toml_file_as<CompareError>(path, "tolerance file"), path);
  } catch (const toml::parse_error& e) {
    throw CompareError(fmt::format("{}:{}: {}", path, e.source().begin.line, e.description()));
  }
  auto read = [&](const toml::table& t, const std::string& where, TubeTolerance tol) {
    for (auto&& [k, node] : t) {
      const std::string key(k.str());
      double* field = key == "relative"   ? &tol.relative
                      : key == "range"    ? &tol.range
                      : key == "absolute" ? &tol.absolute
                      : key == "time"     ? &tol.time
                                          : nullptr;
      if (!field)
        throw CompareError(fmt::format("{}:{}: {}.{}: unknown key (relative, range, absolute, time)", path,
                                       k.source().begin.line, where, key));
      const std::string at = fmt::format("{}:{}: {}.{}", path, node.source().begin.line, where, key);
      const auto value = toml_number(node);
      if (!value) throw CompareError(at + ": expected a non-negative finite number");
      check_tolerance_value(at, *value);
      *field = *value;
    }
    return tol;
  };
  for (auto&& [k, node] : doc) {
    const std::string key(k.str());
    if (key == "default" && node.is_table()) {
      base.defaults = read(*node.as_table(), "default", base.defaults);
    } else if (key == "signal" && node.is_table()) {
      for (auto&& [name, sub] : *node.as_table()) {
        if (!sub.is_table()) throw CompareError(fmt::format("{}: signal.{}: expected a table", path, name.str()));
        base.per_signal[std::string(name.str())] =
            read(*sub.as_table(), "signal." + std::string(name.str()), base.defaults);
      }
    } else {
      throw CompareError(fmt::format("{}:{}: {}: unknown key (default, signal)", path, k.source().begin.line, key));
    }
  }
  return base;
}

}  // namespace deltasim
