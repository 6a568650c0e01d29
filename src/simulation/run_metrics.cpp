#include "deltasim/simulation/run_metrics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <type_traits>

namespace deltasim {

RunMetrics metrics_of(const SystemRun& run) {
  RunMetrics m;
  m.status = run.complete ? 0 : 1;
  m.message = run.failure;
  m.t_end = run.t_end;
  m.steps = run.stats.steps;
  m.wall_s = run.wall_seconds;
  m.max_constraint = run.max_constraint;
  m.max_energy_error = run.max_energy_error;
  return m;
}

RunMetrics metrics_of(const RunSummary& r) {
  RunMetrics m;
  m.status = r.complete ? 0 : 1;
  m.message = r.failure;
  m.limiting = r.limiting;
  m.t_end = r.t_end;
  m.steps = r.stats.steps;
  m.wall_s = r.wall_seconds;
  m.max_abs_tau = r.max_abs_torque;
  m.rms_tau = r.rms_torque;
  m.max_constraint = r.max_constraint;
  m.max_energy_error = r.max_energy_error;
  m.tracking = r.tracking;
  m.max_tracking_error = r.max_settled_tracking_error;
  m.rms_tracking_error = r.rms_settled_tracking_error;
  m.drive = r.drive;
  m.max_abs_current = r.max_abs_current;
  m.rms_current = r.rms_current;
  m.max_abs_voltage = r.max_abs_voltage;
  m.electrical_energy = r.electrical_energy;
  m.limit_events = static_cast<long>(r.events.size());
  m.peak_shaft_torque = r.peak_shaft_torque;
  m.rms_shaft_torque = r.rms_shaft_torque;
  m.peak_shaft_speed = r.peak_shaft_speed;
  m.rated_torque_margin = r.rated_torque_margin;
  m.peak_torque_margin = r.peak_torque_margin;
  m.supply_margin = r.supply_margin;
  m.shaft_speed_margin = r.shaft_speed_margin;
  m.gearbox_rated_torque_margin = r.gearbox_rated_torque_margin;
  m.gearbox_peak_torque_margin = r.gearbox_peak_torque_margin;
  m.steady_state_winding_temperature = r.steady_state_winding_temperature;
  m.feasible = r.feasible ? 1 : 0;
  return m;
}

namespace {

template <auto Member>
void get_member(const RunMetrics& m, double* row) {
  const auto& x = m.*Member;
  if constexpr (std::is_same_v<std::decay_t<decltype(x)>, Vec3>)
    std::copy(x.data(), x.data() + 3, row);
  else
    *row = static_cast<double>(x);
}

template <auto Member>
void put_member(RunMetrics& m, const double* row) {
  auto& x = m.*Member;
  using T = std::decay_t<decltype(x)>;
  if constexpr (std::is_same_v<T, Vec3>)
    x = Vec3(row[0], row[1], row[2]);
  else if constexpr (std::is_integral_v<T>)
    x = std::isfinite(*row) ? static_cast<T>(std::llround(*row)) : T{};
  else
    x = *row;
}

template <auto Member>
constexpr MetricField field(std::string_view name, std::string_view unit, MetricGroup group) {
  using T = std::decay_t<decltype(std::declval<RunMetrics>().*Member)>;
  return {name,
          std::is_same_v<T, Vec3> ? 3u : 1u,
          unit,
          std::is_integral_v<T>,
          group,
          get_member<Member>,
          put_member<Member>};
}

using G = MetricGroup;
using M = RunMetrics;
constexpr std::array kFields{
    field<&M::status>("status", "1", G::common),
    field<&M::t_end>("t_end", "s", G::common),
    field<&M::steps>("steps", "1", G::common),
    field<&M::wall_s>("wall_s", "s", G::timing),
    field<&M::max_abs_tau>("max_abs_tau", "N m", G::arm_torques),
    field<&M::rms_tau>("rms_tau", "N m", G::arm_torques),
    field<&M::max_constraint>("max_constraint", "m^2", G::common),
    field<&M::max_energy_error>("max_energy_error", "J", G::common),
    field<&M::max_tracking_error>("max_tracking_error", "rad", G::tracking),
    field<&M::rms_tracking_error>("rms_tracking_error", "rad", G::tracking),
    field<&M::max_abs_current>("max_abs_current", "A", G::drive),
    field<&M::rms_current>("rms_current", "A", G::drive),
    field<&M::max_abs_voltage>("max_abs_voltage", "V", G::drive),
    field<&M::electrical_energy>("electrical_energy", "J", G::drive),
    field<&M::limit_events>("limit_events", "1", G::drive),
    field<&M::torque_margin>("torque_margin", "1", G::drive),
    field<&M::speed_margin>("speed_margin", "1", G::drive),
    field<&M::current_margin>("current_margin", "1", G::drive),
    field<&M::rms_current_margin>("rms_current_margin", "1", G::drive),
    field<&M::voltage_margin>("voltage_margin", "1", G::drive),
    field<&M::peak_shaft_torque>("peak_shaft_torque", "N m", G::drive),
    field<&M::rms_shaft_torque>("rms_shaft_torque", "N m", G::drive),
    field<&M::peak_shaft_speed>("peak_shaft_speed", "rad/s", G::drive),
    field<&M::rated_torque_margin>("rated_torque_margin", "1", G::drive),
    field<&M::peak_torque_margin>("peak_torque_margin", "1", G::drive),
    field<&M::supply_margin>("supply_margin", "1", G::drive),
    field<&M::shaft_speed_margin>("shaft_speed_margin", "1", G::drive),
    field<&M::gearbox_rated_torque_margin>("gearbox_rated_torque_margin", "1", G::drive),
    field<&M::gearbox_peak_torque_margin>("gearbox_peak_torque_margin", "1", G::drive),
    field<&M::steady_state_winding_temperature>("steady_state_winding_temperature", "degC", G::drive),
    field<&M::feasible>("feasible", "1", G::drive),
};

}  // namespace

std::span<const MetricField> metric_fields() { return kFields; }

void blank_figures(RunMetrics& m) {
  const int status = m.status;
  const double t_end = m.t_end;
  const std::array<double, 3> nan{NAN, NAN, NAN};
  for (const MetricField& f : kFields) f.put(m, nan.data());
  m.status = status;
  m.t_end = t_end;
}

bool case_has_drives(const CaseConfig& config) { return config.drive.mode != DriveMode::none; }

bool case_tracks_reference(const CaseConfig& config) {
  if (case_has_drives(config)) return config.drive.mode == DriveMode::position;
  return std::any_of(config.input.motors.begin(), config.input.motors.end(), [](const MotorInputConfig& m) {
    return m.kind == InputKind::pd || m.kind == InputKind::tracking;
  });
}

std::size_t packed_metrics_size() {
  std::size_t n = 2;  // the two flags
  for (const MetricField& f : kFields) n += f.cols;
  return n;
}

void pack_metrics(const RunMetrics& m, double* out) {
  for (const MetricField& f : kFields) {
    f.get(m, out);
    out += f.cols;
  }
  out[0] = m.tracking ? 1.0 : 0.0;
  out[1] = m.drive ? 1.0 : 0.0;
}

RunMetrics unpack_metrics(const double* in) {
  RunMetrics m;
  for (const MetricField& f : kFields) {
    f.put(m, in);
    in += f.cols;
  }
  m.tracking = in[0] != 0;
  m.drive = in[1] != 0;
  return m;
}

}  // namespace deltasim
