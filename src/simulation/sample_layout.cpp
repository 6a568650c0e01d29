#include "deltasim/simulation/sample_layout.hpp"

#include <algorithm>
#include <stdexcept>

namespace deltasim {
namespace {

const std::vector<std::string> kCoordinates{"Xp", "Yp", "Zp", "phi1", "phi2", "phi3"};

template <typename V>
void copy(const V& v, double* row) {
  std::copy(v.data(), v.data() + v.size(), row);
}

}  // namespace

const std::vector<DatasetLayout>& sample_layout() {
  using W = DatasetLayout::When;
  static const std::vector<DatasetLayout> layout{
      {"time", {"t"}, {"s"}, W::always},
      {"state/q", kCoordinates, {"m", "m", "m", "rad", "rad", "rad"}, W::always},
      {"state/v", kCoordinates, {"m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s"}, W::always},
      {"state/lambda", {"lambda1", "lambda2", "lambda3"}, {"N/m", "N/m", "N/m"}, W::always},
      {"input/tau", {"tau1", "tau2", "tau3"}, {"N m", "N m", "N m"}, W::always},
      {"diagnostics/constraint", {"g1", "g2", "g3"}, {"m^2", "m^2", "m^2"}, W::always},
      {"diagnostics/constraint_velocity", {"Gv1", "Gv2", "Gv3"}, {"m^2/s", "m^2/s", "m^2/s"}, W::always},
      {"diagnostics/energy", {"T + V - W"}, {"J"}, W::always},
      {"solver/order", {"order"}, {"1"}, W::always},
      {"solver/step_size", {"h"}, {"s"}, W::always},
      {"drive/current", {"i1", "i2", "i3"}, {"A", "A", "A"}, W::drive},
      {"drive/voltage", {"u1", "u2", "u3"}, {"V", "V", "V"}, W::drive},
      {"drive/shaft_torque", {"Kt i1", "Kt i2", "Kt i3"}, {"N m", "N m", "N m"}, W::drive},
      {"drive/shaft_speed", {"w_m1", "w_m2", "w_m3"}, {"rad/s", "rad/s", "rad/s"}, W::drive},
      {"drive/winding_temperature", {"T_w1", "T_w2", "T_w3"}, {"degC", "degC", "degC"}, W::thermal},
      {"reference/q", kCoordinates, {"m", "m", "m", "rad", "rad", "rad"}, W::tracking},
      {"state/a", kCoordinates, {"m/s^2", "m/s^2", "m/s^2", "rad/s^2", "rad/s^2", "rad/s^2"}, W::inverse},
  };
  return layout;
}

const DatasetLayout& sample_dataset(std::string_view path) {
  for (const DatasetLayout& d : sample_layout())
    if (d.path == path) return d;
  throw std::out_of_range("no sample dataset '" + std::string(path) + "'");
}

bool sample_has(const Sample& s, const DatasetLayout& d) {
  switch (d.when) {
    case DatasetLayout::When::always:
      return true;
    case DatasetLayout::When::drive:
      return s.drive;
    case DatasetLayout::When::tracking:
      return s.tracking;
    case DatasetLayout::When::inverse:
      return s.inverse;
    case DatasetLayout::When::thermal:
      return s.thermal;
  }
  return false;
}

void sample_row(const Sample& s, const DatasetLayout& d, double* row) {
  const std::string& p = d.path;
  if (p == "time")
    *row = s.t;
  else if (p == "state/q")
    copy(s.q, row);
  else if (p == "state/v")
    copy(s.v, row);
  else if (p == "state/lambda")
    copy(s.lambda, row);
  else if (p == "input/tau")
    copy(s.tau, row);
  else if (p == "diagnostics/constraint")
    copy(s.constraint, row);
  else if (p == "diagnostics/constraint_velocity")
    copy(s.constraint_velocity, row);
  else if (p == "diagnostics/energy")
    *row = s.energy;
  else if (p == "solver/order")
    *row = s.order;
  else if (p == "solver/step_size")
    *row = s.step;
  else if (p == "drive/current")
    copy(s.current, row);
  else if (p == "drive/voltage")
    copy(s.voltage, row);
  else if (p == "drive/shaft_torque")
    copy(s.shaft_torque, row);
  else if (p == "drive/shaft_speed")
    copy(s.shaft_speed, row);
  else if (p == "drive/winding_temperature")
    copy(s.winding_temperature, row);
  else if (p == "reference/q")
    copy(s.reference, row);
  else if (p == "state/a")
    copy(s.acceleration, row);
  else
    throw std::out_of_range("no sample dataset '" + p + "'");
}

const DatasetLayout& event_layout() {
  static const DatasetLayout events{"drive/events",
                                    {"t", "motor", "limit", "side", "engaged"},
                                    {"s", "1", "1", "1", "1"},
                                    DatasetLayout::When::drive};
  return events;
}

const DatasetLayout& payload_event_layout() {
  static const DatasetLayout events{
      "payload/events", {"t", "picked", "platform_mass", "energy"}, {"s", "1", "kg", "J"}, DatasetLayout::When::always};
  return events;
}

bool is_event_table(std::string_view path) {
  return path == event_layout().path || path == payload_event_layout().path;
}

std::vector<double> event_row(const ActuatorEvent& e) {
  return {e.t, e.motor + 1.0, static_cast<double>(e.limit), static_cast<double>(e.side), e.engaged ? 1.0 : 0.0};
}

std::vector<double> event_row(const PayloadChange& c) { return {c.t, c.picked ? 1.0 : 0.0, c.platform_mass, c.energy}; }

}  // namespace deltasim
