#include "deltasim/model/robot_config.hpp"

namespace deltasim {

const char* to_string(Variant v) {
  switch (v) {
    case Variant::seed: return "seed";
    case Variant::lumped: return "lumped";
    case Variant::rod: return "rod";
  }
  return "?";
}

}  // namespace deltasim
