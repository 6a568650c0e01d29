#include "deltasim/simulation/run_record.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "deltasim/model/drive.hpp"
#include "deltasim/simulation/run_metrics.hpp"

namespace deltasim {

RecordContext record_context(const CaseConfig& config) {
  RecordContext c;
  if (config.drive.mode != DriveMode::none) c.drive = &config.drive;
  c.requirements = config.requirements;
  const TrajectoryConfig& tr = config.trajectory;
  if (tr.kind == TrajectoryKind::pick_and_place && config.simulation.duration >= tr.cycle_time)
    c.cycle_start = config.simulation.duration - tr.cycle_time;
  return c;
}

SummaryAccumulator::SummaryAccumulator(RecordContext context) : context_(context) {}

void SummaryAccumulator::add(const Sample& s) {
  RunSummary& r = sums_;
  if (s.tracking) {
    r.tracking = true;
    const double error = (s.q.tail<3>() - s.reference.tail<3>()).lpNorm<Eigen::Infinity>();
    r.max_tracking_error = std::max(r.max_tracking_error, error);
    if (s.t >= context_.requirements.settling_time) {
      r.max_settled_tracking_error = std::max(r.max_settled_tracking_error, error);
      settled2_ += error * error;
      ++settled_;
    }
    r.max_platform_error = std::max(r.max_platform_error, (s.q.head<3>() - s.reference.head<3>()).norm());
  }
  r.peak_torque = std::max(r.peak_torque, s.tau.lpNorm<Eigen::Infinity>());
  r.max_abs_torque = r.max_abs_torque.cwiseMax(s.tau.cwiseAbs());
  tau2_ += s.tau.cwiseAbs2();
  if (s.drive && context_.drive) {
    const DriveConfig& d = *context_.drive;
    r.drive = true;
    i2_ += s.current.cwiseAbs2();
    shaft2_ += s.shaft_torque.cwiseAbs2();
    r.max_abs_current = r.max_abs_current.cwiseMax(s.current.cwiseAbs());
    r.max_abs_voltage = r.max_abs_voltage.cwiseMax(s.voltage.cwiseAbs());
    r.peak_shaft_torque = r.peak_shaft_torque.cwiseMax(s.shaft_torque.cwiseAbs());
    r.peak_shaft_speed = r.peak_shaft_speed.cwiseMax(s.shaft_speed.cwiseAbs());
    if (s.thermal) r.peak_winding_temperature = r.peak_winding_temperature.cwiseMax(s.winding_temperature);
    DrivePower power;
    for (int i = 0; i < kNumChains; ++i) {
      const MotorConfig& m = d.motors[i];
      // The steady voltage this operating point needs (inductance aside): the supply's line.
      const double resistance =
          s.thermal ? winding_resistance(m, s.winding_temperature[i]) : m.resistance;  // hot: less room
      r.peak_supply_need[i] =
          std::max(r.peak_supply_need[i], std::abs(resistance * s.current[i] + m.back_emf_constant * s.shaft_speed[i]));
      ArmDriveConfig arm = d.arm(i);
      if (s.thermal)
        arm.motor.resistance = winding_resistance(arm.motor, s.winding_temperature[i]);  // the hot copper's loss
      const DrivePower p = drive_power(arm, s.current[i], s.voltage[i], s.v[kArms + i]);
      power.electrical += p.electrical;
      power.copper += p.copper;
      power.gear += p.gear;
      power.friction += p.friction;
      power.arm += p.arm;
    }
    const Vec3 i2 = s.current.cwiseAbs2();
    if (s.t >= context_.cycle_start - 1e-12) {
      if (cycle_from_ < 0) {
        cycle_from_ = s.t;
      } else {
        cycle_i2_ += 0.5 * (s.t - cycle_to_) * (i2 + last_i2_);
      }
      cycle_to_ = s.t;
    }
    last_i2_ = i2;
    if (n_ > 0) {
      const double half_dt = 0.5 * (s.t - last_time_);
      r.electrical_energy += half_dt * (power.electrical + last_power_.electrical);
      r.regenerated_energy += half_dt * (std::max(0.0, -power.electrical) + std::max(0.0, -last_power_.electrical));
      r.copper_loss += half_dt * (power.copper + last_power_.copper);
      r.gear_loss += half_dt * (power.gear + last_power_.gear);
      r.friction_loss += half_dt * (power.friction + last_power_.friction);
      r.arm_work += half_dt * (power.arm + last_power_.arm);
    }
    r.peak_regenerative_power = std::max(r.peak_regenerative_power, -power.electrical);
    last_power_ = power;
    last_time_ = s.t;
    r.peak_current = std::max(r.peak_current, s.current.lpNorm<Eigen::Infinity>());
    r.peak_voltage = std::max(r.peak_voltage, s.voltage.lpNorm<Eigen::Infinity>());
  }
  if (n_ == 0) energy0_ = s.energy;
  r.max_constraint = std::max(r.max_constraint, s.constraint.lpNorm<Eigen::Infinity>());
  r.max_constraint_velocity = std::max(r.max_constraint_velocity, s.constraint_velocity.lpNorm<Eigen::Infinity>());
  r.max_energy_error = std::max(r.max_energy_error, std::abs(s.energy - energy0_));
  ++n_;
}

namespace {

/// limit / need, infinite where nothing is needed.
double ratio(double limit, double need) { return need > 0 ? limit / need : std::numeric_limits<double>::infinity(); }

}  // namespace

void SummaryAccumulator::finish(RunSummary& summary) const {
  const RunSummary& s = sums_;
  RunSummary& r = summary;
  r.samples = n_;
  r.tracking = s.tracking;
  r.drive = s.drive;
  r.max_tracking_error = s.max_tracking_error;
  r.max_settled_tracking_error = s.max_settled_tracking_error;
  r.rms_settled_tracking_error = settled_ > 0 ? std::sqrt(settled2_ / static_cast<double>(settled_)) : 0.0;
  r.max_platform_error = s.max_platform_error;
  r.peak_torque = s.peak_torque;
  r.max_abs_torque = s.max_abs_torque;
  const double n = static_cast<double>(std::max(1L, n_));
  r.rms_torque = (tau2_ / n).cwiseSqrt();
  r.rms_current = (i2_ / n).cwiseSqrt();
  r.max_constraint = s.max_constraint;
  r.max_constraint_velocity = s.max_constraint_velocity;
  r.max_energy_error = s.max_energy_error;
  for (double RunSummary::*f :
       {&RunSummary::peak_current, &RunSummary::peak_voltage, &RunSummary::electrical_energy,
        &RunSummary::regenerated_energy, &RunSummary::peak_regenerative_power, &RunSummary::copper_loss,
        &RunSummary::gear_loss, &RunSummary::friction_loss, &RunSummary::arm_work})
    r.*f = s.*f;
  for (Vec3 RunSummary::*f :
       {&RunSummary::max_abs_current, &RunSummary::max_abs_voltage, &RunSummary::peak_shaft_torque,
        &RunSummary::peak_shaft_speed, &RunSummary::peak_supply_need, &RunSummary::peak_winding_temperature})
    r.*f = s.*f;
  r.rms_shaft_torque = (shaft2_ / n).cwiseSqrt();
  if (context_.drive) {
    const DriveConfig& d = *context_.drive;
    r.supply_energy = d.regenerative_supply ? r.electrical_energy : r.electrical_energy + r.regenerated_energy;
    for (int i = 0; i < kNumChains; ++i) {
      r.rated_torque_margin[i] = ratio(d.rated_torque(i), r.rms_shaft_torque[i]);
      r.peak_torque_margin[i] = ratio(d.peak_torque(i), r.peak_shaft_torque[i]);
      r.supply_margin[i] = ratio(d.current_loop.voltage_limit, r.peak_supply_need[i]);
      r.shaft_speed_margin[i] = ratio(d.motors[i].max_speed, r.peak_shaft_speed[i]);
      const GearboxConfig& g = d.gearboxes[i];
      r.gearbox_rated_torque_margin[i] = g.rated_torque ? ratio(*g.rated_torque, r.rms_torque[i]) : NAN;
      r.gearbox_peak_torque_margin[i] = g.peak_torque ? ratio(*g.peak_torque, r.max_abs_torque[i]) : NAN;
      // The last cycle's mean square current (the whole run's where the cycle has one sample).
      const double span = cycle_to_ - cycle_from_;
      const double mean_i2 = span > 0 ? cycle_i2_[i] / span : r.rms_current[i] * r.rms_current[i];
      r.steady_state_winding_temperature[i] =
          steady_state_winding_temperature(d.motors[i], d.ambient_temperature, mean_i2);
    }
  }
  judge(context_, r);
}

double steady_state_winding_temperature(const MotorConfig& m, double ambient, double mean_square_current) {
  constexpr double kCopper = 0.00393;  // [1/K]
  // T - T_amb = k (1 + a (T - T_ref)), k = mean(i^2) R (R_wh + R_ha): linear in T.
  const double k = mean_square_current * m.resistance * (m.winding_thermal_resistance + m.housing_thermal_resistance);
  const double denominator = 1.0 - k * kCopper;
  if (!(denominator > 0)) return std::numeric_limits<double>::infinity();
  return (ambient + k * (1.0 - kCopper * m.resistance_temperature)) / denominator;
}

namespace {

/// One check of the verdict: `value` against `required`, passing when value >= required for a
/// margin, value <= required for an error; `severity` orders them (above 1 fails).
struct Check {
  std::string text;
  double severity;
};

}  // namespace

void judge(const RecordContext& context, RunSummary& r) {
  if (!r.complete) {
    r.feasible = false;
    r.limiting = r.failure.empty() ? "the run did not complete" : "the run did not complete: " + r.failure;
    return;
  }
  std::vector<Check> checks;
  const RequirementsConfig& q = context.requirements;
  if (r.drive) {
    const std::array<std::pair<const char*, const Vec3*>, 6> margins{{
        {"rms_torque", &r.rated_torque_margin},
        {"peak_torque", &r.peak_torque_margin},
        {"supply_voltage", &r.supply_margin},
        {"shaft_speed", &r.shaft_speed_margin},
        {"gearbox_rms_torque", &r.gearbox_rated_torque_margin},
        {"gearbox_peak_torque", &r.gearbox_peak_torque_margin},
    }};
    static constexpr std::array<const char*, 6> kLimits{"rated",     "peak rating",   "supply line",
                                                        "max speed", "gearbox rated", "gearbox peak rating"};
    for (std::size_t k = 0; k < margins.size(); ++k) {
      // The smallest finite margin: infinite where nothing is needed, NaN where nothing is rated.
      const Vec3& m = *margins[k].second;
      int motor = -1;
      for (int i = 0; i < kNumChains; ++i)
        if (std::isfinite(m[i]) && (motor < 0 || m[i] < m[motor])) motor = i;
      if (motor < 0) continue;
      const double worst = m[motor];
      checks.push_back({fmt::format("{} {:.3g} x {}, {} {}", margins[k].first, 1.0 / worst, kLimits[k],
                                    k < 4 ? "motor" : "arm", motor + 1),
                        q.margin / worst});
    }
    if (context.drive) {
      const DriveConfig& d = *context.drive;
      Vec3 rise = Vec3::Zero();  // the steady rise against the allowed one
      for (int i = 0; i < kNumChains; ++i)
        rise[i] = (r.steady_state_winding_temperature[i] - d.ambient_temperature) /
                  (d.motors[i].max_winding_temperature - d.ambient_temperature);
      Vec3::Index motor = 0;
      const double worst = rise.maxCoeff(&motor);
      checks.push_back(
          {fmt::format("winding_temperature {:.4g} degC at steady state against {:.4g} degC, motor {}",
                       r.steady_state_winding_temperature[motor], d.motors[motor].max_winding_temperature, motor + 1),
           worst});
    }
    long engaged = 0;
    const ActuatorEvent* first = nullptr;
    for (const ActuatorEvent& e : r.events)
      if (e.engaged && ++engaged == 1) first = &e;
    if (first)
      checks.push_back({fmt::format("{} limit engaged {} times, first motor {} at t = {:.4g} s",
                                    first->limit == ActuatorEvent::current ? "current" : "voltage", engaged,
                                    first->motor + 1, first->t),
                        std::numeric_limits<double>::infinity()});
  }
  if (r.tracking && q.tracking_error) {
    if (r.t_end <= q.settling_time)  // no sample after settling: nothing was shown to meet it
      checks.push_back(
          {fmt::format("tracking_error: no sample after requirements.settling_time = {:.3g} s", q.settling_time),
           std::numeric_limits<double>::infinity()});
    else
      checks.push_back({fmt::format("tracking_error {:.3g} rad against {:.3g} rad required",
                                    r.max_settled_tracking_error, *q.tracking_error),
                        r.max_settled_tracking_error / *q.tracking_error});
  }
  if (r.tracking && q.platform_error)
    checks.push_back(
        {fmt::format("platform_error {:.3g} m against {:.3g} m required", r.max_platform_error, *q.platform_error),
         r.max_platform_error / *q.platform_error});
  const auto worst = std::max_element(checks.begin(), checks.end(),
                                      [](const Check& a, const Check& b) { return a.severity < b.severity; });
  r.feasible = worst == checks.end() || worst->severity <= 1.0;
  r.limiting = worst == checks.end() ? "" : worst->text;
}

namespace {

using K = FieldKind;
using P = FieldPlace;
using W = FieldWhen;
using R = RunSummary;

template <auto Member>
FieldValue member(const R& r) {
  const auto& x = r.*Member;
  using T = std::decay_t<decltype(x)>;
  if constexpr (std::is_same_v<T, Vec3> || std::is_same_v<T, bool> || std::is_same_v<T, std::string> ||
                std::is_same_v<T, double>)
    return x;
  else
    return static_cast<long>(x);
}

template <auto Member>
constexpr SummaryField field(std::string_view name, std::string_view unit, P place, W when,
                             std::string_view description, FieldPrint print = {}, bool in_file = true) {
  using T = std::decay_t<decltype(std::declval<R>().*Member)>;
  const K kind = std::is_same_v<T, Vec3>          ? K::per_motor
                 : std::is_same_v<T, bool>        ? K::flag
                 : std::is_same_v<T, std::string> ? K::text
                 : std::is_same_v<T, double>      ? K::real
                                                  : K::count;
  return {name, unit, kind, place, when, in_file, print, description, &member<Member>};
}

template <auto Stat>
FieldValue stat(const R& r) {
  return static_cast<long>(r.stats.*Stat);
}
constexpr SummaryField solver_field(std::string_view name, FieldValue (*get)(const R&), std::string_view description,
                                    FieldPrint print = {}) {
  return {name, "1", K::count, P::solver, W::always, true, print, description, get};
}

FieldValue event_count(const R& r) { return static_cast<long>(r.events.size()); }

using L = PrintLine;
constexpr FieldPrint on(PrintLine line, std::string_view label, std::string_view unit = {}, double scale = 1,
                        bool hide_zero = false) {
  return {line, label, unit, scale, hide_zero};
}
constexpr double kRpm = 60.0 / (2.0 * 3.14159265358979323846);  // per rad/s

const std::array kFields{
    field<&R::complete>("complete", "", P::run, W::always, "the run reached simulation.duration", {}, false),
    field<&R::failure>("failure", "", P::run, W::always, "why it stopped early (empty when complete)", {}, false),
    field<&R::t_end>("t_end", "s", P::run, W::always, "time reached"),
    field<&R::samples>("samples", "1", P::run, W::always, "output samples written"),
    field<&R::feasible>("feasible", "", P::run, W::verdict, "every requirement and margin met (docs/sizing.md)",
                        on(L::verdict, "feasible")),
    field<&R::limiting>("limiting", "", P::run, W::verdict,
                        "the margin or requirement nearest to failing, or failing first", on(L::verdict, "limiting")),
    solver_field("steps", &stat<&SolverStats::steps>, "integrator steps", on(L::solver, "steps")),
    solver_field("residual_evals", &stat<&SolverStats::residual_evals>, "residual (right-hand side) evaluations",
                 on(L::solver, "residual evaluations")),
    solver_field("jacobian_evals", &stat<&SolverStats::jacobian_evals>, "Jacobian evaluations",
                 on(L::solver, "Jacobian evaluations")),
    solver_field("linear_setups", &stat<&SolverStats::linear_setups>, "linear solver set-ups (factorisations)"),
    solver_field("nonlinear_iters", &stat<&SolverStats::nonlinear_iters>, "Newton iterations"),
    solver_field("nonlinear_conv_fails", &stat<&SolverStats::nonlinear_conv_fails>, "Newton convergence failures"),
    solver_field("error_test_fails", &stat<&SolverStats::error_test_fails>, "local error test failures"),
    solver_field("root_evals", &stat<&SolverStats::root_evals>, "switching-function evaluations"),
    field<&R::projections>("projections", "1", P::solver, W::always, "restarts after projection onto the constraints",
                           on(L::solver, "projections", "", 1, true)),
    SummaryField{"switching_events", "1", K::count, P::solver, W::drive, true, on(L::solver, "limit events"),
                 "drive limits engaged or released", &event_count},
    field<&R::restarts>("restarts", "1", P::solver, W::drive, "integrator restarts after a switching event"),
    field<&R::max_constraint>("max_abs_constraint", "m^2", P::diagnostics, W::always, "max |g(q)| over the samples",
                              on(L::constraints, "max |g|")),
    field<&R::max_constraint_velocity>("max_abs_constraint_velocity", "m^2/s", P::diagnostics, W::always,
                                       "max |G(q) v| over the samples", on(L::constraints, "max |G v|")),
    field<&R::max_energy_error>("max_abs_energy_error", "J", P::diagnostics, W::always,
                                "max |E(t) - E(0)|, E = T + V - W", on(L::constraints, "max energy error")),
    field<&R::max_tracking_error>("max_tracking_error", "rad", P::diagnostics, W::tracking, "max |phi - phi_ref|",
                                  on(L::tracking, "max error at the motors", "mrad", 1e3)),
    field<&R::max_settled_tracking_error>("max_settled_tracking_error", "rad", P::diagnostics, W::tracking,
                                          "max |phi - phi_ref| from requirements.settling_time on",
                                          on(L::tracking, "after settling", "mrad", 1e3)),
    field<&R::rms_settled_tracking_error>("rms_settled_tracking_error", "rad", P::diagnostics, W::tracking,
                                          "RMS of |phi - phi_ref| from requirements.settling_time on",
                                          on(L::tracking, "rms after settling", "mrad", 1e3)),
    field<&R::max_platform_error>("max_platform_error", "m", P::diagnostics, W::tracking, "max |p - p_ref|",
                                  on(L::tracking, "max error at the platform", "mm", 1e3)),
    field<&R::peak_torque>("peak_torque", "N m", P::diagnostics, W::always, "max |tau| at the arms (after the gearbox)",
                           on(L::arms, "peak torque")),
    field<&R::max_abs_torque>("max_abs_torque", "N m", P::diagnostics, W::always, "per motor max |tau| at the arm"),
    field<&R::rms_torque>("rms_torque", "N m", P::diagnostics, W::always, "per motor RMS torque at the arm",
                          on(L::arms, "rms torque")),
    field<&R::peak_current>("peak_current", "A", P::diagnostics, W::drive, "max |i|", on(L::drive, "peak |i|")),
    field<&R::max_abs_current>("max_abs_current", "A", P::diagnostics, W::drive, "per motor max |i|"),
    field<&R::rms_current>("rms_current", "A", P::diagnostics, W::drive, "per motor RMS current",
                           on(L::drive, "rms current")),
    field<&R::peak_voltage>("peak_voltage", "V", P::diagnostics, W::drive, "max |u|", on(L::drive, "peak |u|")),
    field<&R::max_abs_voltage>("max_abs_voltage", "V", P::diagnostics, W::drive, "per motor max |u|"),
    field<&R::peak_shaft_torque>("peak_shaft_torque", "N m", P::diagnostics, W::drive,
                                 "per motor max |Kt i| at the shaft", on(L::shafts, "peak torque")),
    field<&R::rms_shaft_torque>("rms_shaft_torque", "N m", P::diagnostics, W::drive, "per motor RMS of Kt i",
                                on(L::shafts, "rms torque")),
    field<&R::peak_shaft_speed>("peak_shaft_speed", "rad/s", P::diagnostics, W::drive, "per motor max |N phi'|",
                                on(L::shafts, "peak speed", "rpm", kRpm)),
    field<&R::peak_supply_need>("peak_supply_need", "V", P::diagnostics, W::drive,
                                "per motor max |R i + Ke w_m|: the steady voltage the operating points need"),
    field<&R::rated_torque_margin>("rated_torque_margin", "1", P::diagnostics, W::drive,
                                   "rated torque / RMS shaft torque", on(L::margins, "rated torque")),
    field<&R::peak_torque_margin>("peak_torque_margin", "1", P::diagnostics, W::drive,
                                  "peak torque rating / peak shaft torque", on(L::margins, "peak torque")),
    field<&R::supply_margin>("supply_margin", "1", P::diagnostics, W::drive, "supply voltage / peak_supply_need",
                             on(L::margins, "supply line")),
    field<&R::shaft_speed_margin>("shaft_speed_margin", "1", P::diagnostics, W::drive, "max speed / peak shaft speed",
                                  on(L::margins, "speed")),
    field<&R::gearbox_rated_torque_margin>("gearbox_rated_torque_margin", "1", P::diagnostics, W::drive,
                                           "gearbox rated output torque / RMS arm torque (NaN: not rated)",
                                           on(L::margins, "gearbox rated")),
    field<&R::gearbox_peak_torque_margin>("gearbox_peak_torque_margin", "1", P::diagnostics, W::drive,
                                          "gearbox peak output torque / max |tau| at the arm (NaN: not rated)",
                                          on(L::margins, "gearbox peak")),
    field<&R::steady_state_winding_temperature>(
        "steady_state_winding_temperature", "degC", P::diagnostics, W::drive,
        "per motor: where the last cycle's mean copper loss balances the thermal network",
        on(L::winding, "at steady state (the last cycle repeated)")),
    field<&R::peak_winding_temperature>("peak_winding_temperature", "degC", P::diagnostics, W::drive,
                                        "per motor: the hottest winding over the run (drive.thermal; else 0)",
                                        on(L::winding, "peak over the run", "", 1, true)),
    field<&R::electrical_energy>("electrical_energy", "J", P::diagnostics, W::drive, "integral of sum u i"),
    field<&R::supply_energy>("supply_energy", "J", P::diagnostics, W::drive,
                             "what the supply delivers (net on a regenerative bus, else the drawn part)",
                             on(L::energy, "supply")),
    field<&R::regenerated_energy>("regenerated_energy", "J", P::diagnostics, W::drive, "integral of max(0, -sum u i)",
                                  on(L::energy, "returned")),
    field<&R::peak_regenerative_power>("peak_regenerative_power", "W", P::diagnostics, W::drive, "max of -sum u i",
                                       on(L::drive, "peak regenerative power")),
    field<&R::copper_loss>("copper_loss", "J", P::diagnostics, W::drive, "integral of sum R i^2",
                           on(L::energy, "copper")),
    field<&R::gear_loss>("gear_loss", "J", P::diagnostics, W::drive, "integral of the gear losses",
                         on(L::energy, "gear")),
    field<&R::friction_loss>("friction_loss", "J", P::diagnostics, W::drive, "integral of the gearbox friction's power",
                             on(L::energy, "friction")),
    field<&R::arm_work>("arm_work", "J", P::diagnostics, W::drive, "integral of sum tau phi'",
                        on(L::energy, "to the arms")),
    field<&R::wall_seconds>("wall_seconds", "s", P::run, W::always, "wall time of the run",
                            on(L::solver, "wall", "ms", 1e3), false),
};

}  // namespace

std::span<const SummaryField> summary_fields() { return kFields; }

const SummaryField& summary_field(std::string_view name) {
  for (const SummaryField& f : kFields)
    if (f.name == name) return f;
  throw std::out_of_range("no summary field '" + std::string(name) + "'");
}

bool field_applies(const SummaryField& f, bool tracking, bool drive, bool judged) {
  switch (f.when) {
    case FieldWhen::always:
      return true;
    case FieldWhen::tracking:
      return tracking;
    case FieldWhen::drive:
      return drive;
    case FieldWhen::verdict:
      return drive && judged;
  }
  return false;
}

namespace {

std::string_view line_title(PrintLine line, double cycles) {
  // In PrintLine's order.
  constexpr std::array<std::string_view, 11> titles{"",
                                                    "solver",
                                                    "constraints",
                                                    "tracking",
                                                    "arms",
                                                    "drive",
                                                    "energy [J]",
                                                    "motor shafts",
                                                    "margins (limit / need)",
                                                    "winding [degC]",
                                                    "verdict"};
  if (line == PrintLine::energy && cycles >= 1) return "energy [J per cycle]";
  return titles[static_cast<std::size_t>(line)];
}

/// "label value unit", or empty where the field has nothing to show.
std::string printed_field(const SummaryField& f, const RunSummary& r, double cycles) {
  const FieldPrint& p = f.print;
  // Energies per cycle on the energy line (its title carries the unit), the winding's likewise.
  const bool untitled_unit = p.line == PrintLine::energy || p.line == PrintLine::winding;
  const double scale = p.scale * (p.line == PrintLine::energy && cycles >= 1 ? 1.0 / cycles : 1.0);
  std::string_view unit = p.unit.empty() ? f.unit : p.unit;
  if (unit == "1" || untitled_unit) unit = "";
  const std::string suffix = unit.empty() ? std::string() : fmt::format(" {}", unit);
  return std::visit(
      [&](const auto& v) -> std::string {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, Vec3>) {
          if (v.array().isNaN().all() || (p.hide_zero && (v.array() == 0).all())) return "";
          const Vec3 x = v * scale;
          return fmt::format("{} ({:.4g}, {:.4g}, {:.4g}){}", p.label, x[0], x[1], x[2], suffix);
        } else if constexpr (std::is_same_v<T, double>) {
          if (p.hide_zero && v == 0) return "";
          return fmt::format("{} {:.4g}{}", p.label, v * scale, suffix);
        } else if constexpr (std::is_same_v<T, long>) {
          if (p.hide_zero && v == 0) return "";
          return fmt::format("{} {}{}", v, p.label, suffix);
        } else if constexpr (std::is_same_v<T, bool>) {
          return fmt::format("{}{}", v ? "" : "NOT ", p.label);
        } else {
          return v.empty() ? std::string() : fmt::format("{} {}", p.label, v);
        }
      },
      f.get(r));
}

}  // namespace

std::vector<std::string> summary_printout(const RunSummary& summary, const PrintoutContext& context,
                                          std::span<const PrintLine> lines) {
  std::vector<std::string> out;
  for (int k = static_cast<int>(PrintLine::solver); k <= static_cast<int>(PrintLine::verdict); ++k) {
    const auto line = static_cast<PrintLine>(k);
    if (!lines.empty() && std::find(lines.begin(), lines.end(), line) == lines.end()) continue;
    std::string text;
    for (const SummaryField& f : kFields) {
      if (f.print.line != line || !field_applies(f, context.tracking, context.drive, context.judged)) continue;
      const std::string item = printed_field(f, summary, context.cycles);
      if (!item.empty()) text = text.empty() ? item : fmt::format("{}, {}", text, item);
    }
    if (!text.empty()) out.push_back(fmt::format("  {}: {}", line_title(line, context.cycles), text));
  }
  return out;
}

PrintoutContext printout_context(const CaseConfig& config, const RunSummary& summary) {
  PrintoutContext context;
  context.tracking = case_tracks_reference(config);
  context.drive = case_has_drives(config);
  context.judged = context.drive && summary.complete;
  const TrajectoryConfig& tr = config.trajectory;
  if (tr.kind == TrajectoryKind::pick_and_place && tr.cycle_time > 0) {
    const double cycles = summary.t_end / tr.cycle_time;
    context.cycles = cycles >= 1.0 - 1e-9 ? cycles : 0.0;
  }
  return context;
}

}  // namespace deltasim
