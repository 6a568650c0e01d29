#pragma once
// What moves the arms, owned by the model layer: torque inputs, drives (motor, gearbox, loops)
// and the planned trajectory, with their defaults and units.
#include <array>
#include <optional>
#include <string>
#include <vector>
#include "deltasim/enum_names.hpp"

#include "deltasim/model/robot_config.hpp"

namespace deltasim {

enum class InputKind { constant, hold, sinusoid, table, pd, tracking };
inline constexpr EnumNames<InputKind, 6> kInputKindNames{{{"constant", InputKind::constant},
                                                          {"hold", InputKind::hold},
                                                          {"sinusoid", InputKind::sinusoid},
                                                          {"table", InputKind::table},
                                                          {"pd", InputKind::pd},
                                                          {"tracking", InputKind::tracking}}};

/// One motor's torque input. Fields not used by `kind` stay at their defaults.
struct MotorInputConfig {
  InputKind kind = InputKind::hold;
  double torque = 0.0;               ///< constant: torque [N m]
  double offset = 0.0;               ///< sinusoid: offset [N m]; pd: reference offset [rad]
  double amplitude = 0.0;            ///< sinusoid [N m]; pd [rad]
  double frequency = 0.0;            ///< [Hz]
  double phase = 0.0;                ///< [rad]
  double kp = 0.0;                   ///< pd, tracking: stiffness [N m/rad]
  double kd = 0.0;                   ///< pd, tracking: damping [N m s/rad]
  bool feedforward = true;           ///< pd: static holding torque at the reference offset; tracking: inverse dynamics
  bool offset_given = false;         ///< pd: false means "reference offset = initial angle"
  std::vector<double> table_time;    ///< table: sample times [s], strictly increasing
  std::vector<double> table_torque;  ///< table: torques [N m]
};

struct InputConfig {
  std::array<MotorInputConfig, 3> motors;
  /// Sampled control of the feedback kinds (pd, tracking): the torque is computed at this rate
  /// and held between samples (zero-order hold) [Hz]; 0 is continuous-time control.
  double sample_rate = 0.0;
  std::string table_file;  ///< resolved path of the CSV table, if any
};

/// Drives in the loop (docs/drives.md). `none`: the arms take the [input] torques directly.
enum class DriveMode { none, voltage, current, position };
inline constexpr EnumNames<DriveMode, 4> kDriveModeNames{{{"none", DriveMode::none},
                                                          {"voltage", DriveMode::voltage},
                                                          {"current", DriveMode::current},
                                                          {"position", DriveMode::position}}};
/// Whether the drives carry states in the DAE (motor currents, controller integrators): the
/// voltage and position modes; current mode sets the current and has none.
inline bool drive_has_states(DriveMode mode) { return mode == DriveMode::voltage || mode == DriveMode::position; }
enum class SignalKind { constant, step, ramp, sinusoid };
inline constexpr EnumNames<SignalKind, 4> kSignalKindNames{{{"constant", SignalKind::constant},
                                                            {"step", SignalKind::step},
                                                            {"ramp", SignalKind::ramp},
                                                            {"sinusoid", SignalKind::sinusoid}}};

/// A command signal per motor for the voltage and current modes: constant `value`; a step from 0
/// to `value` at `time`; a ramp `value` + `slope` (t - `time`) after `time` (`value` before);
/// or `value` + `amplitude` sin(2 pi `frequency` t + `phase`).
struct SignalConfig {
  SignalKind kind = SignalKind::constant;
  Vec3Config value{0.0, 0.0, 0.0};
  Vec3Config slope{0.0, 0.0, 0.0};
  Vec3Config amplitude{0.0, 0.0, 0.0};
  double time = 0.0;
  double frequency = 0.0;
  double phase = 0.0;
};

/// Permanent-magnet servo motor, motor side. Defaults: a consistent 400 W, 48 V servo sized for
/// the report's robot on the pick-and-place cycle (docs/drives.md has the sizing): Kt I_rated
/// w_max = 0.08 * 12 * 420 = 403 W, and at top speed with the peak current Ke w_max + R I_max =
/// 33.6 + 7 = 40.6 V, inside the 48 V bus.
struct MotorConfig {
  double resistance = 0.35;         ///< R, phase-to-phase equivalent [ohm]
  double inductance = 0.35e-3;      ///< L [H]: electrical time constant L/R = 1 ms
  double torque_constant = 0.08;    ///< Kt [N m/A]
  double back_emf_constant = 0.08;  ///< Ke [V s/rad] (= Kt in SI units)
  double rotor_inertia = 2.0e-5;    ///< Jm [kg m^2]
  double rated_current = 12.0;      ///< continuous current [A], for margins
  double max_speed = 420.0;         ///< mechanical limit [rad/s] (4000 rpm), for margins
  /// Continuous (S1) torque [N m]; default Kt times rated_current (0.96 N m).
  std::optional<double> rated_torque;
  /// Peak (intermittent) torque [N m]; default Kt times the current loop's current_limit (1.6 N m).
  std::optional<double> peak_torque;
  // The winding's heat (docs/sizing.md): a two-node network, winding -> housing -> ambient, each
  // time constant its node's capacity times its resistance onward. The defaults put the default
  // motor's winding near max_winding_temperature at its rated current, as S1 ratings do.
  double winding_thermal_resistance = 0.5;  ///< R_wh [K/W]
  double winding_time_constant = 40.0;      ///< tau_w = C_w R_wh [s]
  double housing_thermal_resistance = 1.2;  ///< R_ha [K/W]
  double housing_time_constant = 1800.0;    ///< tau_h = C_h R_ha [s]
  double resistance_temperature = 25.0;     ///< [degC] at which `resistance` is given
  double max_winding_temperature = 155.0;   ///< [degC] insulation class F
  bool operator==(const MotorConfig&) const = default;
};

/// Gearbox between motor and arm; friction on the arm side.
struct GearboxConfig {
  double ratio = 50.0;           ///< N = motor speed / arm speed
  double efficiency = 0.9;       ///< eta: the gear passes eta of the power motoring, loses (1/eta - 1)|P| back-driven
  double power_smoothing = 1.0;  ///< [W]: the efficiency blends between the two directions over |P| of about this
  double viscous = 0.05;         ///< b [N m s/rad]
  double coulomb = 0.5;          ///< Tc [N m], smoothed: Tc tanh(phi' / coulomb_speed)
  double coulomb_speed = 0.02;   ///< [rad/s]
  double inertia = 0.0;  ///< at its input (the motor side) [kg m^2]: reflected to the arm as N^2 with the rotor's
  /// The output's continuous and peak torque ratings [N m]; unset: not judged.
  std::optional<double> rated_torque, peak_torque;
  bool operator==(const GearboxConfig&) const = default;
};

/// Current loop (PI on the current error, output voltage limited, back-calculation anti-windup).
/// Unless given, the gains follow each arm's motor: kp = L wc, ki = R wc (the PI zero cancels the
/// electrical pole, closed-loop time constant 1/wc), resolved here in the library so that any
/// motor gets the same loop (read them through the accessors). Given gains hold for every arm.
struct CurrentLoopConfig {
  double bandwidth = 3000.0;  ///< wc [rad/s]
  std::optional<double> kp;   ///< [V/A]; default L wc
  std::optional<double> ki;   ///< [V/(A s)]; default R wc
  double proportional_gain(const MotorConfig& m) const { return kp.value_or(m.inductance * bandwidth); }
  double integral_gain(const MotorConfig& m) const { return ki.value_or(m.resistance * bandwidth); }
  double voltage_limit = 48.0;       ///< Umax [V]: DC bus
  double current_limit = 20.0;       ///< Imax [A]: peak current
  bool back_emf_feedforward = true;  ///< add Ke N phi' (the measured speed) to the PI output
};

/// Position loop: torque command kp e + ki int(e) + kd (velocity_feedforward phi_ref' - phi')
/// (+ inverse-dynamics and friction feed-forward), limited to +-Imax through the current reference.
struct PositionLoopConfig {
  double kp = 800.0;                  ///< [N m/rad]
  double ki = 4000.0;                 ///< [N m/(rad s)]
  double kd = 12.0;                   ///< [N m s/rad]
  double velocity_feedforward = 1.0;  ///< share of phi_ref' in the damping term, in [0, 1]
  bool dynamics_feedforward = true;   ///< the report's inverse-dynamics torques along the trajectory
  bool friction_feedforward = true;   ///< the gearbox friction at the reference rate
  double sample_rate = 0.0;           ///< [Hz]; 0: continuous. Sampled: zero-order hold of the current reference
};

/// One arm's motor and gearbox (a copy): what the functions of drive.hpp take.
struct ArmDriveConfig {
  MotorConfig motor;
  GearboxConfig gearbox;
  bool operator==(const ArmDriveConfig&) const = default;
};

/// The drives of the three arms. Motors and gearboxes are per arm (a user may fit different
/// ones); one motor on every arm is `motors.fill(motor)`.
struct DriveConfig {
  DriveMode mode = DriveMode::none;
  std::array<MotorConfig, 3> motors;       ///< arm 1..3
  std::array<GearboxConfig, 3> gearboxes;  ///< arm 1..3
  CurrentLoopConfig current_loop;
  PositionLoopConfig position_loop;
  SignalConfig command;  ///< voltage [V] or current [A] per motor (modes voltage, current)
  /// The DC bus takes energy back (true), or it cannot (a rectifier supply): the energy the
  /// drives return is then burnt in a braking resistor, and the supply delivers only the drawn part.
  bool regenerative_supply = true;
  double ambient_temperature = 25.0;  ///< [degC]: the thermal network's ambient (and where it starts)
  /// The thermal network's temperatures as states of the DAE, the resistance R(T_w) in the motor's
  /// electrical equation (voltage and position mode): a hot winding draws more voltage.
  bool thermal = false;

  ArmDriveConfig arm(int i) const { return {motors[i], gearboxes[i]}; }
  /// Motor i's envelope with its defaults resolved [N m].
  double rated_torque(int i) const {
    return motors[i].rated_torque.value_or(motors[i].torque_constant * motors[i].rated_current);
  }
  double peak_torque(int i) const {
    return motors[i].peak_torque.value_or(motors[i].torque_constant * current_loop.current_limit);
  }
  /// One motor and one gearbox on all three arms.
  bool alike_on_every_arm() const { return arm(1) == arm(0) && arm(2) == arm(0); }
};

enum class ProfileKind { quintic, double_s };
inline constexpr EnumNames<ProfileKind, 2> kProfileKindNames{
    {{"quintic", ProfileKind::quintic}, {"double_s", ProfileKind::double_s}}};
enum class TrajectoryKind { none, waypoints, pick_and_place };
/// The kinds a case file names (`none` is no [trajectory] section).
inline constexpr EnumNames<TrajectoryKind, 2> kTrajectoryKindNames{
    {{"waypoints", TrajectoryKind::waypoints}, {"pick_and_place", TrajectoryKind::pick_and_place}}};

/// A planned platform trajectory (docs/case-format.md, [trajectory]).
struct TrajectoryConfig {
  TrajectoryKind kind = TrajectoryKind::none;
  ProfileKind profile = ProfileKind::quintic;
  double accel_fraction = 1.0 / 3.0;      ///< double_s: acceleration phase / segment time, in (0, 0.5]
  double jerk_fraction = 0.25;            ///< double_s: jerk phase / acceleration phase, in (0, 0.5]
  bool relative = true;                   ///< waypoints relative to the initial platform position
  std::vector<Vec3Config> waypoints;      ///< Cartesian targets [m]
  std::vector<Vec3Config> waypoints_phi;  ///< or joint-space targets [rad] (converted by FK)
  std::vector<double> durations;          ///< motion time of each segment [s]
  std::vector<double> dwell;              ///< rest after each waypoint [s] (default 0)
  // pick_and_place: a pick dwell, up `lift`, across `across` along `direction`, down, the place
  // dwell, and back; each cycle lasts cycle_time.
  double cycle_time = 0.6;
  double lift = 0.025;
  double across = 0.305;
  Vec3Config direction{1.0, 0.0, 0.0};
  double vertical_fraction = 0.25;  ///< share of each half of the cycle's motion spent on each vertical move
  int cycles = 1;
  /// Rest at the pick point before each cycle's motion and at the place point [s]; part of cycle_time.
  double dwell_pick = 0.0, dwell_place = 0.0;
  /// robot.payload_mass only from each pick to the next place (else on the platform throughout).
  bool carry_payload = false;
};

const char* to_string(InputKind k);
const char* to_string(DriveMode m);

}  // namespace deltasim
