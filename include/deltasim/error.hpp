#pragma once
// One error hierarchy for the library: every error deltasim throws on purpose is a
// deltasim::Error, which carries the exit code the CLI gives it and, where known, the place
// (file, line, key, or the --set argument). A consumer catches one type; the CLI has one catch.
#include <stdexcept>
#include <string>

namespace deltasim {

/// Exit codes of the CLI, also carried by the errors.
/// kExitInfeasible: the run succeeded but its design does not meet the requirements
/// (`run --require-feasible`).
enum ExitCode : int { kExitOk = 0, kExitFailed = 1, kExitBadInput = 2, kExitInfeasible = 3 };

/// Where an input error is: what is known of it (empty fields are unknown).
struct ErrorPlace {
  std::string file;      ///< the case or tolerance file
  int line = 0;          ///< 1-based; 0 unknown
  std::string key;       ///< dotted key, e.g. "solver.rtol"
  std::string argument;  ///< the command-line argument, e.g. "--set solver.rtol=abc"
};

class Error : public std::runtime_error {
 public:
  Error(const std::string& message, int exit_code, ErrorPlace place = {})
      : std::runtime_error(message), exit_code_(exit_code), place_(std::move(place)) {}
  int exit_code() const { return exit_code_; }
  const ErrorPlace& place() const { return place_; }

 private:
  int exit_code_;
  ErrorPlace place_;
};

/// A run that cannot start (inconsistent initial values, a model that cannot be built) (exit 1).
class SimulationError : public Error {
 public:
  explicit SimulationError(const std::string& message) : Error(message, kExitFailed) {}
};

/// Bad input: a case, study or tolerance file, a --set argument, a command-line value (exit 2).
class InputError : public Error {
 public:
  explicit InputError(const std::string& message, ErrorPlace place = {})
      : Error(message, kExitBadInput, std::move(place)) {}
};

}  // namespace deltasim
