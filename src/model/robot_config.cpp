#include "deltasim/model/robot_config.hpp"

#include <numbers>

namespace deltasim {

PerChain default_chain_angles() {
  PerChain theta;
  for (int i = 0; i < 3; ++i) theta[i] = 2.0 * std::numbers::pi * i / 3.0;
  return theta;
}

const char* to_string(Variant v) { return name_of(kVariantNames, v); }

}  // namespace deltasim
