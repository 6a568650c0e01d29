#pragma once
// What `compare` checks and how tightly: tolerances (built-in, from a tolerance file, from the
// command line, all validated by one function) and the chosen signals.
#include <map>
#include <string>
#include <vector>

#include "deltasim/compare/tube.hpp"

namespace deltasim {

struct CompareOptions {
  TubeTolerance defaults;
  /// Tolerances for a dataset ("state/q") or one column ("state/q:phi1"); the most specific wins.
  std::map<std::string, TubeTolerance> per_signal;
  /// Datasets or columns to compare; empty: all except solver/*.
  std::vector<std::string> signals;
};

/// Built-in defaults: drift and energy signals are noise-sized, so they get absolute floors.
CompareOptions default_compare_options();

/// Throws CompareError "WHERE: expected a non-negative finite number, got VALUE" unless value is
/// finite and >= 0 (a NaN or infinite tolerance would pass anything).
void check_tolerance_value(const std::string& where, double value);

/// check_tolerance_value for each field, named by its command-line option (--relative, --range,
/// --absolute, --time).
void check_tolerance_options(const TubeTolerance& tolerance);

/// Reads a tolerance file (TOML: [default] and [signal."state/q"] tables with relative, range,
/// absolute, time) on top of `base`. Throws CompareError naming file, line and key.
CompareOptions load_tolerance_file(const std::string& path, CompareOptions base);

}  // namespace deltasim
