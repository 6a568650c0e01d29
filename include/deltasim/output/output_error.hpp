#pragma once
#include <stdexcept>

namespace deltasim {

/// An output file cannot be created, written or put in place (exit code 2 in the CLI).
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace deltasim
