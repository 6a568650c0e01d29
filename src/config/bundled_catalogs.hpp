#pragma once
// The bundled catalogues' text (cases/catalogs/), compiled in by CMake (cmake/bundled_catalogs.cpp.in).

namespace deltasim::bundled {

extern const char* const kMotorCatalog;    ///< cases/catalogs/servo-motors.toml
extern const char* const kGearboxCatalog;  ///< cases/catalogs/planetary-gearboxes.toml

}  // namespace deltasim::bundled
