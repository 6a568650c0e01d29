#pragma once
// Each enum's names in one table, next to the enum: the case-file reader, to_string, list
// parsers and the CLI help all read it, so a value is named in one place.
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace deltasim {

template <typename Enum>
struct EnumName {
  const char* name;
  Enum value;
};

template <typename Enum, std::size_t N>
using EnumNames = std::array<EnumName<Enum>, N>;

template <typename Enum, std::size_t N>
const char* name_of(const EnumNames<Enum, N>& names, Enum value) {
  for (const auto& n : names)
    if (n.value == value) return n.name;
  return "?";
}

template <typename Enum, std::size_t N>
std::optional<Enum> value_of(const EnumNames<Enum, N>& names, std::string_view name) {
  for (const auto& n : names)
    if (name == n.name) return n.value;
  return std::nullopt;
}

/// "a, b, c" (or with another separator), in the table's order.
template <typename Enum, std::size_t N>
std::string name_list(const EnumNames<Enum, N>& names, std::string_view separator = ", ") {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : std::string(separator)) + n.name;
  return out;
}

/// The table as (name, value) pairs.
template <typename Enum, std::size_t N>
std::vector<std::pair<std::string, Enum>> name_pairs(const EnumNames<Enum, N>& names) {
  std::vector<std::pair<std::string, Enum>> out;
  for (const auto& n : names) out.emplace_back(n.name, n.value);
  return out;
}

}  // namespace deltasim
