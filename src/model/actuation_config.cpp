#include "deltasim/model/actuation_config.hpp"

namespace deltasim {

const char* to_string(InputKind k) { return name_of(kInputKindNames, k); }
const char* to_string(DriveMode m) { return name_of(kDriveModeNames, m); }

}  // namespace deltasim
