#pragma once
#include <string>

#include "deltasim/error.hpp"

namespace deltasim {

/// An output file cannot be created, written or put in place (exit code 2 in the CLI).
class OutputError : public Error {
 public:
  explicit OutputError(const std::string& message) : Error(message, kExitBadInput) {}
};

}  // namespace deltasim
