#include "deltasim/model/actuation_config.hpp"

namespace deltasim {

const char* to_string(InputKind k) {
  switch (k) {
    case InputKind::constant: return "constant";
    case InputKind::hold: return "hold";
    case InputKind::sinusoid: return "sinusoid";
    case InputKind::table: return "table";
    case InputKind::pd: return "pd";
    case InputKind::tracking: return "tracking";
  }
  return "?";
}

const char* to_string(DriveMode m) {
  switch (m) {
    case DriveMode::none: return "none";
    case DriveMode::voltage: return "voltage";
    case DriveMode::current: return "current";
    case DriveMode::position: return "position";
  }
  return "?";
}

}  // namespace deltasim
