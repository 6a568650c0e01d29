#include "deltasim/model/bundled_systems.hpp"

#include <stdexcept>

#include "deltasim/model/andrews.hpp"

namespace deltasim {

const std::vector<std::string>& bundled_system_names() {
  static const std::vector<std::string> names = {"andrews"};
  return names;
}

std::unique_ptr<MechanicalSystem> make_bundled_system(const std::string& name) {
  if (name == "andrews") return std::make_unique<AndrewsSqueezer>();
  throw std::invalid_argument("no bundled mechanical system \"" + name + "\"");
}

}  // namespace deltasim
