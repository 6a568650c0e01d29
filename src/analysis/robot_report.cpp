#include "deltasim/analysis/robot_report.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include <fmt/format.h>
#include <Eigen/SVD>

#include "deltasim/analysis/inverse_run.hpp"
#include "deltasim/formulation/initial_state.hpp"
#include "deltasim/model/drive.hpp"
#include "deltasim/model/drive_checks.hpp"
#include "deltasim/model/dynamics.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/statics.hpp"
#include "deltasim/model/trajectory.hpp"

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

/// One figure of the chains at six digits: a number when they agree, else (chain 1, chain 2, chain 3).
template <typename Figure>
std::string per_chain(const Model& m, Figure figure) {
  const auto& c = m.chains;
  const double a = figure(c[0]), b = figure(c[1]), d = figure(c[2]);
  return a == b && b == d ? fmt::format("{:.6g}", a) : fmt::format("({:.6g}, {:.6g}, {:.6g})", a, b, d);
}
std::string per_chain(const Model& m, double Chain::*field) {
  return per_chain(m, [field](const Chain& c) { return c.*field; });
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
      const MotorOperatingPoint op = operating_point(d.arm(i), torque[i], 0.0);
      current[i] = std::abs(op.current);
      voltage[i] = std::abs(op.voltage);
    }
    rms = current;
  }
  Vec3 speed;
  for (int i = 0; i < kNumChains; ++i) speed[i] = rate[i] * d.gearboxes[i].ratio;
  dm.torque = torque.maxCoeff();
  dm.speed = speed.maxCoeff();
  dm.current = current.maxCoeff();
  dm.rms_current = rms.maxCoeff();
  dm.voltage = voltage.maxCoeff();
  auto margin = [](double limit, double need) { return need > 0 ? limit / need : INFINITY; };
  const CurrentLoopConfig& c = d.current_loop;
  dm.current_margin = margin(c.current_limit, dm.current);
  dm.voltage_margin = margin(c.voltage_limit, dm.voltage);
  // Each arm against its own motor and gearbox: the margin is the tightest arm's.
  dm.torque_margin = dm.speed_margin = dm.rms_current_margin = INFINITY;
  for (int i = 0; i < kNumChains; ++i) {
    const ArmDriveConfig a = d.arm(i);
    dm.torque_margin = std::min(dm.torque_margin, margin(torque_per_ampere(a) * c.current_limit, torque[i]));
    dm.speed_margin = std::min(dm.speed_margin, margin(a.motor.max_speed, speed[i]));
    dm.rms_current_margin = std::min(dm.rms_current_margin, margin(a.motor.rated_current, rms[i]));
  }
  return dm;
}

/// Motor, gearbox and what the case asks of them: the peaks along the planned trajectory (from
/// its inverse dynamics) or the holding point, against the limits, as margins (limit / need).
/// Arms whose motors or gearboxes differ get a line each.
std::string drive_report(const CaseConfig& config, const Model& m, const Vec6& q) {
  const DriveConfig& d = config.drive;
  const CurrentLoopConfig& c = d.current_loop;
  std::string out;
  auto line = [&out](const std::string& s) { out += s + "\n"; };
  const std::string indent(12, ' ');
  // The first line of a group after `head`, any further (one per arm) indented.
  auto lines = [&](const std::string& head, const std::function<std::string(int i, const std::string& arm)>& say) {
    const std::vector<std::string> texts = said_per_arm(say);
    for (std::size_t k = 0; k < texts.size(); ++k) line((k == 0 ? head : indent) + texts[k]);
  };
  lines(fmt::format("drives      mode {}; ", to_string(d.mode)), [&](int i, const std::string& arm) {
    const MotorConfig& mo = d.motors[i];
    return fmt::format(
        "motor{} R = {:g} ohm, L = {:g} mH (L/R = {:.3g} ms), Kt = {:g} N m/A, Ke = {:g} V s/rad, "
        "Jm = {:g} kg m^2",
        arm, mo.resistance, mo.inductance * 1e3, mo.inductance / mo.resistance * 1e3, mo.torque_constant,
        mo.back_emf_constant, mo.rotor_inertia);
  });
  lines(indent, [&](int i, const std::string& arm) {
    const ArmDriveConfig a = d.arm(i);
    return fmt::format(
        "gearbox{} N = {:g}, efficiency {:g}; eta N Kt = {:.4g} N m/A at the arm; reflected inertia "
        "N^2 {} = {:.4g} kg m^2; friction {:g} N m s/rad + {:g} N m{}",
        arm, a.gearbox.ratio, a.gearbox.efficiency, torque_per_ampere(a), a.gearbox.inertia > 0 ? "(Jm + Jg)" : "Jm",
        reflected_inertia(a), a.gearbox.viscous, a.gearbox.coulomb,
        a.gearbox.rated_torque || a.gearbox.peak_torque
            ? fmt::format("; output rated {} N m, peak {} N m",
                          a.gearbox.rated_torque ? fmt::format("{:g}", *a.gearbox.rated_torque) : "-",
                          a.gearbox.peak_torque ? fmt::format("{:g}", *a.gearbox.peak_torque) : "-")
            : "");
  });
  lines(indent, [&](int i, const std::string& arm) {
    const ArmDriveConfig a = d.arm(i);
    return fmt::format(
        "limits{} Umax = {:g} V, Imax = {:g} A (arm torque {:.4g} N m); rated current {:g} A; "
        "max motor speed {:g} rad/s",
        arm, c.voltage_limit, c.current_limit, torque_per_ampere(a) * c.current_limit, a.motor.rated_current,
        a.motor.max_speed);
  });
  lines(indent, [&](int i, const std::string& arm) {
    return fmt::format(
        "current loop{} kp = {:.4g} V/A, ki = {:.4g} V/(A s){} (bandwidth {:g} rad/s: time constant "
        "{:.3g} ms)",
        arm, c.proportional_gain(d.motors[i]), c.integral_gain(d.motors[i]),
        c.kp || c.ki ? " as given" : " = L wc, R wc", c.bandwidth, 1e3 / c.bandwidth);
  });
  for (const std::string& w : drive_warnings(d)) line(indent + "warning: " + w);
  const DriveMargins dm = drive_margins_at(config, m, q);
  line(
      fmt::format("            needs ({}): |tau| {:.4g} N m, motor speed {:.4g} rad/s, |i| {:.4g} A (rms {:.4g} A), "
                  "|u| {:.4g} V",
                  dm.along_trajectory ? "peaks along the trajectory (inverse dynamics)" : "holding the initial pose",
                  dm.torque, dm.speed, dm.current, dm.rms_current, dm.voltage));
  auto margin = [](double x) { return std::isfinite(x) ? fmt::format("{:.2f}", x) : std::string("inf"); };
  line(fmt::format(
      "            margins: torque {}, speed {}, peak current {}, rms current {}, voltage {} "
      "(limit / need{}; below 1 the drive cannot follow)",
      margin(dm.torque_margin), margin(dm.speed_margin), margin(dm.current_margin), margin(dm.rms_current_margin),
      margin(dm.voltage_margin), d.alike_on_every_arm() ? "" : ", the tightest arm's"));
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
  line(fmt::format("geometry    L1 = {} m, L2 = {} m, rA = {} m, rB = {} m, r = rA - rB = {} m",
                   per_chain(m, &Chain::L1), per_chain(m, &Chain::L2), per_chain(m, &Chain::rA),
                   per_chain(m, &Chain::rB), per_chain(m, &Chain::r)));
  if (!m.symmetric) {
    constexpr double kDegree = 180.0 / 3.14159265358979323846;
    line(
        fmt::format("            chains at theta = ({:.6g}, {:.6g}, {:.6g}) deg on the base; where the chains differ,"
                    " figures are (chain 1, chain 2, chain 3)",
                    m.chains[0].theta * kDegree, m.chains[1].theta * kDegree, m.chains[2].theta * kDegree));
  }
  const bool carried = !payload_schedule(config.trajectory).always;
  line(fmt::format("masses      platform mp = {:.6g} kg ({}), upper arm m1 = {} kg, forearm m2 = {} kg", m.mp,
                   carried ? fmt::format("at the start; the payload {:.6g} kg from each pick to the next place",
                                         config.robot.payload_mass)
                           : "payload included",
                   per_chain(m, &Chain::m1), per_chain(m, &Chain::m2)));
  const bool same_jr = m.Jr[0] == m.Jr[1] && m.Jr[1] == m.Jr[2];
  line(fmt::format(
      "inertias    I1 = {} kg m^2 (upper arm about the motor axis), m2 L1^2 = {} kg m^2, Jr = {} kg m^2",
      per_chain(m, &Chain::I1), per_chain(m, [](const Chain& c) { return c.m2 * c.L1 * c.L1; }),
      same_jr ? fmt::format("{:.6g}", m.Jr[0]) : fmt::format("({:.6g}, {:.6g}, {:.6g})", m.Jr[0], m.Jr[1], m.Jr[2])));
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
    line(fmt::format(
        "trajectory  needs (inverse dynamics): peak |tau| ({:.4g}, {:.4g}, {:.4g}) N m, rms ({:.4g}, {:.4g}, "
        "{:.4g}) N m, peak |phi'| ({:.4g}, {:.4g}, {:.4g}) rad/s",
        s.peak_torque[0], s.peak_torque[1], s.peak_torque[2], s.rms_torque[0], s.rms_torque[1], s.rms_torque[2],
        s.peak_rate[0], s.peak_rate[1], s.peak_rate[2]));
  }
  return out;
}

}  // namespace deltasim
