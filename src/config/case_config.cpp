#include "deltasim/config/case_config.hpp"

namespace deltasim {

const char* to_string(Variant v) {
  switch (v) {
    case Variant::seed: return "seed";
    case Variant::lumped: return "lumped";
    case Variant::rod: return "rod";
  }
  return "?";
}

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

const char* to_string(LinearSolverKind k) { return k == LinearSolverKind::klu ? "klu" : "dense"; }
const char* to_string(FormulationKind k) {
  switch (k) {
    case FormulationKind::index1: return "index1";
    case FormulationKind::baumgarte: return "baumgarte";
    case FormulationKind::ggl: return "ggl";
    case FormulationKind::minimal: return "minimal";
    case FormulationKind::projection: return "projection";
  }
  return "?";
}

}  // namespace deltasim
