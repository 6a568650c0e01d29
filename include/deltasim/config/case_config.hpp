#pragma once
// Plain configuration structs: what a case file says, with every default in one place.
// Parsing fills these (config/case_file.hpp); model building reads them (model/model.hpp).
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace deltasim {

using Vec3Config = std::array<double, 3>;

/// Link masses: given directly or computed from bar geometry and density (report eq. 77).
struct LinkConfig {
  std::optional<double> upper_arm_mass;     ///< m1 [kg]
  std::optional<double> forearm_mass;       ///< m2 [kg]
  std::optional<double> width;              ///< bar width w [m] (eq. 77)
  std::optional<double> thickness;          ///< bar thickness h [m] (eq. 77)
  std::optional<double> density;            ///< material density rho [kg/m^3] (eq. 77)
  std::optional<double> upper_arm_inertia;  ///< I1 about the motor axis [kg m^2]; default m1 L1^2 / 3
};

struct RobotConfig {
  double upper_arm_length = 0.5;   ///< L1 = |A_i B_i| [m]
  double forearm_length = 0.6;     ///< L2 = |B_i D_i| [m]
  double base_radius = 0.1;        ///< rA = |O A_i| [m]
  double platform_radius = 0.05;   ///< rB = |P D_i| [m]
  double platform_mass = 0.5;      ///< mp [kg]
  double payload_mass = 0.0;       ///< added to mp [kg]
  double gravity = 9.81;           ///< along -Z [m/s^2]
  Vec3Config external_force{0.0, 0.0, 0.0};  ///< constant force on the platform [N]
  LinkConfig links;
};

enum class Variant { seed, lumped, rod };

struct ModelConfig {
  Variant variant = Variant::lumped;
  double alpha = 0.5;  ///< fraction of the forearm mass lumped at the elbow (`lumped`)
};

/// Initial pose and velocity; exactly one of each pair may be given.
struct InitialConfig {
  std::optional<Vec3Config> phi;                ///< motor angles [rad]
  std::optional<Vec3Config> position;           ///< platform position p [m]
  std::optional<Vec3Config> phi_rate;           ///< motor rates [rad/s]
  std::optional<Vec3Config> platform_velocity;  ///< platform velocity p' [m/s]
};

enum class InputKind { constant, hold, sinusoid, table, pd, tracking };

/// One motor's torque input. Fields not used by `kind` stay at their defaults.
struct MotorInputConfig {
  InputKind kind = InputKind::hold;
  double torque = 0.0;      ///< constant: torque [N m]
  double offset = 0.0;      ///< sinusoid: offset [N m]; pd: reference offset [rad]
  double amplitude = 0.0;   ///< sinusoid [N m]; pd [rad]
  double frequency = 0.0;   ///< [Hz]
  double phase = 0.0;       ///< [rad]
  double kp = 0.0;          ///< pd, tracking: stiffness [N m/rad]
  double kd = 0.0;          ///< pd, tracking: damping [N m s/rad]
  bool feedforward = true;  ///< pd: static holding torque at the reference offset; tracking: inverse dynamics
  bool offset_given = false;  ///< pd: false means "reference offset = initial angle"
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
enum class SignalKind { constant, step, ramp, sinusoid };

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

/// Permanent-magnet servo motor, motor side. Defaults: a 400 W class, 48 V servo sized for the
/// report's robot on the pick-and-place cycle (docs/drives.md has the sizing).
struct MotorConfig {
  double resistance = 0.5;        ///< R, phase-to-phase equivalent [ohm]
  double inductance = 0.5e-3;     ///< L [H]: electrical time constant L/R = 1 ms
  double torque_constant = 0.1;   ///< Kt [N m/A]
  double back_emf_constant = 0.1; ///< Ke [V s/rad] (= Kt in SI units)
  double rotor_inertia = 2.0e-5;  ///< Jm [kg m^2]
  double rated_current = 6.0;     ///< continuous current [A], for margins
  double max_speed = 420.0;       ///< mechanical limit [rad/s] (4000 rpm), for margins
};

/// Gearbox between motor and arm; friction on the arm side.
struct GearboxConfig {
  double ratio = 50.0;            ///< N = motor speed / arm speed
  double efficiency = 0.9;        ///< eta, applied to the motor torque
  double viscous = 0.05;          ///< b [N m s/rad]
  double coulomb = 0.5;           ///< Tc [N m], smoothed: Tc tanh(phi' / coulomb_speed)
  double coulomb_speed = 0.02;    ///< [rad/s]
};

/// Current loop (PI on the current error, output voltage limited, back-calculation anti-windup).
struct CurrentLoopConfig {
  double kp = 1.5;                ///< [V/A]: L * 3000 rad/s (pole-zero cancellation)
  double ki = 1500.0;             ///< [V/(A s)]: R * 3000 rad/s
  double voltage_limit = 48.0;    ///< Umax [V]: DC bus
  double current_limit = 20.0;    ///< Imax [A]: peak current
  bool back_emf_feedforward = true;  ///< add Ke N phi' (the measured speed) to the PI output
};

/// Position loop: torque command kp e + ki int(e) + kd (velocity_feedforward phi_ref' - phi')
/// (+ inverse-dynamics and friction feed-forward), limited to +-Imax through the current reference.
struct PositionLoopConfig {
  double kp = 800.0;              ///< [N m/rad]
  double ki = 4000.0;             ///< [N m/(rad s)]
  double kd = 12.0;               ///< [N m s/rad]
  double velocity_feedforward = 1.0;  ///< share of phi_ref' in the damping term, in [0, 1]
  bool dynamics_feedforward = true;   ///< the report's inverse-dynamics torques along the trajectory
  bool friction_feedforward = true;   ///< the gearbox friction at the reference rate
  double sample_rate = 0.0;       ///< [Hz]; 0: continuous. Sampled: zero-order hold of the current reference
};

struct DriveConfig {
  DriveMode mode = DriveMode::none;
  MotorConfig motor;
  GearboxConfig gearbox;
  CurrentLoopConfig current_loop;
  PositionLoopConfig position_loop;
  SignalConfig command;  ///< voltage [V] or current [A] per motor (modes voltage, current)
};

enum class LinearSolverKind { klu, dense };
enum class FormulationKind { index1, baumgarte, ggl, minimal, projection };

struct SolverConfig {
  FormulationKind formulation = FormulationKind::index1;
  LinearSolverKind linear_solver = LinearSolverKind::klu;
  double rtol = 1e-8;
  // Absolute tolerances per group. Unless set they follow rtol (SI units), here in the library,
  // so that setting rtol alone (in a case file or in code) sets the accuracy: read them through
  // the accessors below. The multipliers are out of the error test by default, so their atol
  // only sets how tightly Newton resolves them: 0.1 rtol measured fewest steps at equal accuracy
  // on report-pd (docs/solver.md).
  std::optional<double> atol_position;    ///< platform coordinates [m]; default rtol
  std::optional<double> atol_angle;       ///< motor angles [rad]; default rtol
  std::optional<double> atol_velocity;    ///< all velocities [m/s, rad/s]; default rtol
  std::optional<double> atol_multiplier;  ///< Lagrange multipliers [N/m]; default 0.1 rtol
  /// `ggl`'s lambda and mu are index-2 variables: Newton's corrections to them grow like 1/h, so
  /// their tolerance must be looser (default 1e4 rtol; 0.1 rtol makes Newton fail at once).
  std::optional<double> atol_index2_multiplier;  ///< [N/m, 1/s]
  double position_atol() const { return atol_position.value_or(rtol); }
  double angle_atol() const { return atol_angle.value_or(rtol); }
  double velocity_atol() const { return atol_velocity.value_or(rtol); }
  double multiplier_atol() const { return atol_multiplier.value_or(0.1 * rtol); }
  double index2_multiplier_atol() const { return atol_index2_multiplier.value_or(1e4 * rtol); }
  bool multipliers_in_error_test = false;
  int max_order = 5;
  /// Baumgarte stabilisation g'' + 2 alpha g' + beta^2 g = 0 [1/s] (docs/drift.md).
  double baumgarte_alpha = 100.0;
  double baumgarte_beta = 100.0;
  /// Projection: project back onto g = 0, G v = 0 when max|g| or max|G v| exceeds this
  /// [m^2, m^2/s]; default 10 rtol (tighter thresholds restart IDA so often that it crawls).
  std::optional<double> projection_threshold;
  double projection_limit() const { return projection_threshold.value_or(10.0 * rtol); }
  double max_step = 0.0;      ///< 0: no limit [s]
  double initial_step = 0.0;  ///< 0: IDA's choice [s]
  long max_steps = 2'000'000;
  /// Step-size collapse: stop when the mean step of the last `collapse_window` steps falls below
  /// `collapse_fraction` of the largest step taken (IDA would otherwise crawl for millions of steps).
  int collapse_window = 500;
  double collapse_fraction = 1e-3;
};

enum class ProfileKind { quintic, double_s };
enum class TrajectoryKind { none, waypoints, pick_and_place };

/// A planned platform trajectory (docs/case-format.md, [trajectory]).
struct TrajectoryConfig {
  TrajectoryKind kind = TrajectoryKind::none;
  ProfileKind profile = ProfileKind::quintic;
  double accel_fraction = 1.0 / 3.0;  ///< double_s: acceleration phase / segment time, in (0, 0.5]
  double jerk_fraction = 0.25;        ///< double_s: jerk phase / acceleration phase, in (0, 0.5]
  bool relative = true;               ///< waypoints relative to the initial platform position
  std::vector<Vec3Config> waypoints;      ///< Cartesian targets [m]
  std::vector<Vec3Config> waypoints_phi;  ///< or joint-space targets [rad] (converted by FK)
  std::vector<double> durations;          ///< motion time of each segment [s]
  std::vector<double> dwell;              ///< rest after each waypoint [s] (default 0)
  // pick_and_place: up `lift`, across `across` along `direction`, down, and back.
  double cycle_time = 0.6;
  double lift = 0.025;
  double across = 0.305;
  Vec3Config direction{1.0, 0.0, 0.0};
  double vertical_fraction = 0.25;  ///< share of each half cycle spent on each vertical move
  int cycles = 1;
};

struct SafetyConfig {
  double serial_margin = 1e-3;    ///< min |forearm . elbow direction| / (L1 L2) allowed
  double parallel_margin = 1e-3;  ///< min |det(forearm directions)| allowed
};

struct SimulationConfig {
  double duration = 1.0;  ///< [s]
};

struct OutputConfig {
  double interval = 1e-3;  ///< sample spacing [s]
};

struct CaseConfig {
  std::string name;       ///< case name (file stem unless given)
  std::string source;     ///< path of the case file
  std::string text;       ///< full case text, stored in the output
  std::vector<std::string> overrides;  ///< --set arguments applied, in order
  RobotConfig robot;
  ModelConfig model;
  InitialConfig initial;
  InputConfig input;
  DriveConfig drive;
  SolverConfig solver;
  SafetyConfig safety;
  TrajectoryConfig trajectory;
  SimulationConfig simulation;
  OutputConfig output;
};

const char* to_string(Variant v);
const char* to_string(InputKind k);
const char* to_string(DriveMode m);
const char* to_string(LinearSolverKind k);
const char* to_string(FormulationKind k);

}  // namespace deltasim
