#pragma once
// The mechanical systems deltasim carries besides the Delta, by the name a case gives them
// (`system = "andrews"`).
#include <memory>
#include <string>
#include <vector>

#include "deltasim/model/mechanical_system.hpp"

namespace deltasim {

const std::vector<std::string>& bundled_system_names();
/// Throws std::invalid_argument for a name not in bundled_system_names().
std::unique_ptr<MechanicalSystem> make_bundled_system(const std::string& name);

}  // namespace deltasim
