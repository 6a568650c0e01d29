#pragma once
// A TOML number as a double. toml++'s value<double>() gives nothing for an integer that a double
// cannot hold exactly (above 2^53), and a reader that took that for a value read garbage: an
// integer is converted here as its decimal literal would be (the nearest double), and the key's
// own range then judges it. Internal to src/config and src/compare.
#include <optional>

#include <toml++/toml.h>

namespace deltasim {

inline std::optional<double> toml_number(const toml::node& n) {
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  if (const auto* f = n.as_floating_point()) return f->get();
  return std::nullopt;
}

}  // namespace deltasim
