#pragma once
// Catalogues of motors and gearboxes (docs/sizing.md): TOML files of [[motor]] and [[gearbox]]
// entries, each a name, its mass (and price) and the case keys it sets. `deltasim size` searches
// them; the bundled ones (cases/catalogs/) are compiled in, so the executable needs no data files.
// Errors name the file, line and entry (CatalogError, exit 2).
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "deltasim/error.hpp"

namespace deltasim {

class CatalogError : public InputError {
 public:
  using InputError::InputError;
};

/// One motor or gearbox: what the designer picks by name.
struct CatalogEntry {
  std::string name;
  int line = 0;                 ///< in its file, for messages
  double mass = 0;              ///< [kg], one unit
  std::optional<double> price;  ///< one unit
  double rotor_inertia = 0;     ///< motors: Jm; gearboxes: the input inertia Jg [kg m^2]
  std::vector<double> ratios;   ///< gearboxes: those offered
  /// The case keys it sets ("drive.motor.resistance", ...) with their values, in file order.
  std::vector<std::pair<std::string, double>> keys;
  std::vector<int> key_lines;  ///< the line of each of keys
  /// keys as --set arguments ("drive.motor.resistance=0.29").
  std::vector<std::string> overrides() const;
};

struct Catalog {
  std::string source;  ///< the file, or "cases/catalogs/NAME (bundled)"
  std::string text;    ///< as read
  std::vector<CatalogEntry> motors, gearboxes;
  const CatalogEntry* motor(const std::string& name) const;
  const CatalogEntry* gearbox(const std::string& name) const;
};

/// Entries per kind at most: a search runs every combination, and a bigger file is a mistake.
inline constexpr std::size_t kMaxCatalogEntries = 10000;

/// Throws CatalogError naming the file, line and entry.
Catalog load_catalog(const std::filesystem::path& file);
Catalog parse_catalog(const std::string& text, const std::string& source);
/// The bundled catalogues, compiled in: servo motors of 100 W to 1 kW, planetary gearboxes.
Catalog bundled_motor_catalog();
Catalog bundled_gearbox_catalog();

}  // namespace deltasim
