#include "deltasim/simulation/robot_report.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>
#include <fmt/format.h>

#include "deltasim/formulation/initial_state.hpp"
#include "deltasim/model/drive.hpp"
#include "deltasim/model/drive_checks.hpp"
#include "deltasim/model/dynamics.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/statics.hpp"
#include "deltasim/simulation/inverse_run.hpp"

namespace deltasim {

namespace {

// Numbers for reading: six significant digits (0.15000000000000002 m is 0.15 m).
std::string num(double x) { return fmt::format("{:.6g}", x); }

/// A vector at six digits, with components that are round-off next to the largest (1e-17 beside
/// 0.8 m) shown as 0.
std::string vec(double a, double b, double c) {
  const double scale = std::max({std::abs(a), std::abs(b), std::abs(c)});
  auto clean = [scale](double x) { return std::abs(x) < 1e-12 * scale ? 0.0 : x; };
  return fmt::format("({}, {}, {})", num(clean(a)), num(clean(b)), num(clean(c)));
}

DriveMargins drive_margins_at(const CaseConfig& config, const Model& m, const Vec6& q) {
  const DriveConfig& d = config.drive;
  Vec3 torque, rate = Vec3::Zero(), current, rms, voltage;
  DriveMargins dm;
  if (config.trajectory.kind != TrajectoryKind::none) {
    const InverseSummary s = run_inverse(config, nullptr);
    torque = s.peak_torque;
    rate = s.peak_rate;
    current = s.peak_current;
    rms = s.rms_current;
    voltage = s.peak_voltage;
    dm.along_trajectory = true;
  } else {
    torque = static_equilibrium(m, q).torque.cwiseAbs();
    for (int i = 0; i < kNumChains; ++i) {
      const MotorOperatingPoint op = operating_point(d, torque[i], 0.0);
      current[i] = std::abs(op.current);
      voltage[i] = std::abs(op.voltage);
    }
    rms = current;
  }
  dm.torque = torque.maxCoeff();
  dm.speed = rate.maxCoeff() * d.gearbox.ratio;
  dm.current = current.maxCoeff();
  dm.rms_current = rms.maxCoeff();
  dm.voltage = voltage.maxCoeff();
  auto margin = [](double limit, double need) { return need > 0 ? limit / need : INFINITY; };
  dm.torque_margin = margin(torque_per_ampere(d) * d.current_loop.current_limit, dm.torque);
  dm.speed_margin = margin(d.motor.max_speed, dm.speed);
  dm.current_margin = margin(d.current_loop.current_limit, dm.current);
  dm.rms_current_margin = margin(d.motor.rated_current, dm.rms_current);
  dm.voltage_margin = margin(d.current_loop.voltage_limit, dm.voltage);
  return dm;
}

/// Motor, gearbox and what the case asks of them: the peaks along the planned trajectory (from
/// its inverse dynamics) or the holding point, against the limits, as margins (limit / need).
std::string drive_report(const CaseConfig& config, const Model& m, const Vec6& q) {
  const DriveConfig& d = config.drive;
  std::string out;
  auto line = [&out](const std::string& s) { out += s + "\n"; };
  line(fmt::format("drives      mode {}; motor R = {:g} ohm, L = {:g} mH (L/R = {:.3g} ms), Kt = {:g} N m/A, Ke = {:g} V s/rad, "
                   "Jm = {:g} kg m^2",
                   to_string(d.mode), d.motor.resistance, d.motor.inductance * 1e3,
                   d.motor.inductance / d.motor.resistance * 1e3, d.motor.torque_constant, d.motor.back_emf_constant,
                   d.motor.rotor_inertia));
  line(fmt::format("            gearbox N = {:g}, efficiency {:g}; eta N Kt = {:.4g} N m/A at the arm; reflected inertia "
                   "N^2 Jm = {:.4g} kg m^2; friction {:g} N m s/rad + {:g} N m",
                   d.gearbox.ratio, d.gearbox.efficiency, torque_per_ampere(d), reflected_inertia(d), d.gearbox.viscous,
                   d.gearbox.coulomb));
  line(fmt::format("            limits Umax = {:g} V, Imax = {:g} A (arm torque {:.4g} N m); rated current {:g} A; "
                   "max motor speed {:g} rad/s",
                   d.current_loop.voltage_limit, d.current_loop.current_limit,
                   torque_per_ampere(d) * d.current_loop.current_limit, d.motor.rated_current, d.motor.max_speed));
  const CurrentLoopConfig& c = d.current_loop;
  line(fmt::format("            current loop kp = {:.4g} V/A, ki = {:.4g} V/(A s){} (bandwidth {:g} rad/s: time constant "
                   "{:.3g} ms)",
                   c.proportional_gain(d.motor), c.integral_gain(d.motor), c.kp || c.ki ? " as given" : " = L wc, R wc",
                   c.bandwidth, 1e3 / c.bandwidth));
  for (const std::string& w : drive_warnings(d)) line("            warning: " + w);
  const DriveMargins dm = drive_margins_at(config, m, q);
  line(fmt::format("            needs ({}): |tau| {:.4g} N m, motor speed {:.4g} rad/s, |i| {:.4g} A (rms {:.4g} A), "
                   "|u| {:.4g} V",
                   dm.along_trajectory ? "peaks along the trajectory (inverse dynamics)" : "holding the initial pose",
                   dm.torque, dm.speed, dm.current, dm.rms_current, dm.voltage));
  auto margin = [](double x) { return std::isfinite(x) ? fmt::format("{:.2f}", x) : std::string("inf"); };
  line(fmt::format("            margins: torque {}, speed {}, peak current {}, rms current {}, voltage {} "
                   "(limit / need; below 1 the drive cannot follow)",
                   margin(dm.torque_margin), margin(dm.speed_margin), margin(dm.current_margin),
                   margin(dm.rms_current_margin), margin(dm.voltage_margin)));
  return out;
}

}  // namespace

DriveMargins drive_margins(const CaseConfig& config) {
  const Model m = build_model(config);
  return drive_margins_at(config, m, resolve_initial_pose(m, config.initial).q);
}

std::string robot_report(const CaseConfig& config) {
  const Model m = build_model(config);
  const MechanicalPose pose = resolve_initial_pose(m, config.initial);
  const Vec6& q = pose.q;
  std::string out;
  auto line = [&out](const std::string& s) { out += s + "\n"; };

  line(fmt::format("case        {} ({})", config.name, config.source));
  line(fmt::format("variant     {}{}", to_string(m.variant),
                   m.variant == Variant::lumped ? fmt::format(" (alpha = {})", num(m.alpha)) : ""));
  line(fmt::format("geometry    L1 = {} m, L2 = {} m, rA = {} m, rB = {} m, r = rA - rB = {} m", num(m.L1), num(m.L2),
                   num(m.rA), num(m.rB), num(m.r)));
  line(fmt::format("masses      platform mp = {:.6g} kg (payload included), upper arm m1 = {:.6g} kg, forearm m2 = {:.6g} kg",
                   m.mp, m.m1, m.m2));
  line(fmt::format("inertias    I1 = {:.6g} kg m^2 (upper arm about the motor axis), m2 L1^2 = {:.6g} kg m^2, Jr = {:.6g} kg m^2",
                   m.I1, m.m2 * m.L1 * m.L1, m.Jr));
  const Mat6 M = mass_matrix(m, q);
  line(fmt::format("mass matrix diag(M) = ({:.6g}, {:.6g}, {:.6g}; {:.6g}, {:.6g}, {:.6g})", M(0, 0), M(1, 1), M(2, 2),
                   M(3, 3), M(4, 4), M(5, 5)));
  line(fmt::format("gravity     {} m/s^2 along -Z; external platform force {} N", num(m.gravity),
                   vec(m.external_force.x(), m.external_force.y(), m.external_force.z())));
  line(fmt::format("home pose   phi = {} rad", vec(q[3], q[4], q[5])));
  line(fmt::format("            p = FK(phi) = {} m, |g| = {:.2e} m^2", vec(q[0], q[1], q[2]),
                   constraint(m, q).lpNorm<Eigen::Infinity>()));
  try {
    const StaticEquilibrium s = static_equilibrium(m, q);
    line(fmt::format("holding     tau = {} N m", vec(s.torque[0], s.torque[1], s.torque[2])));
    line(fmt::format("            lambda = {} N/m", vec(s.multiplier[0], s.multiplier[1], s.multiplier[2])));
  } catch (const std::exception& e) {
    line(std::string("holding     undefined: ") + e.what());
  }
  const Mat3 J = task_jacobian(m, q);
  line("task Jacobian J (eq. 73, p' = J phi') [m/rad]:");
  const double jmax = J.cwiseAbs().maxCoeff();
  auto entry = [jmax](double x) { return std::abs(x) < 1e-12 * jmax ? 0.0 : x; };  // round-off as 0
  for (int i = 0; i < 3; ++i)
    line(fmt::format("            [{:12.6g} {:12.6g} {:12.6g}]", entry(J(i, 0)), entry(J(i, 1)), entry(J(i, 2))));
  const Eigen::JacobiSVD<Mat3> svd(J);
  const Vec3 sv = svd.singularValues();
  line(fmt::format("            singular values {:.6g}, {:.6g}, {:.6g}; condition number {:.6g}", sv[0], sv[1], sv[2],
                   sv[2] > 0 ? sv[0] / sv[2] : INFINITY));
  const SingularityMeasures sm = singularity_measures(m, q);
  line(fmt::format("singularity serial |d.e|/(L1 L2) = ({:.4f}, {:.4f}, {:.4f}) (stop below {:.1e})", sm.serial[0],
                   sm.serial[1], sm.serial[2], config.safety.serial_margin));
  line(fmt::format("            parallel |det(d1,d2,d3)|/L2^3 = {:.4f} (stop below {:.1e})", sm.parallel,
                   config.safety.parallel_margin));
  if (config.drive.mode != DriveMode::none) {
    out += drive_report(config, m, q);
  } else if (config.trajectory.kind != TrajectoryKind::none) {
    // Torque inputs: what the planned trajectory asks of any motor, for sizing one.
    const InverseSummary s = run_inverse(config, nullptr);
    line(fmt::format("trajectory  needs (inverse dynamics): peak |tau| ({:.4g}, {:.4g}, {:.4g}) N m, rms ({:.4g}, {:.4g}, "
                     "{:.4g}) N m, peak |phi'| ({:.4g}, {:.4g}, {:.4g}) rad/s",
                     s.peak_torque[0], s.peak_torque[1], s.peak_torque[2], s.rms_torque[0], s.rms_torque[1],
                     s.rms_torque[2], s.peak_rate[0], s.peak_rate[1], s.peak_rate[2]));
  }
  return out;
}

}  // namespace deltasim
