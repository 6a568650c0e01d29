#include "deltasim/model/robot_config.hpp"

namespace deltasim {

const char* to_string(Variant v) { return name_of(kVariantNames, v); }

}  // namespace deltasim
