#pragma once
// Three drives in the loop (docs/drives.md): per motor a DC servo with gearbox, and by mode
//   voltage   u(t) commanded, limited to +-Umax              states: i
//   current   ideal current source i(t), limited to +-Imax   states: none
//   position  PID position loop (velocity, inverse-dynamics and friction feed-forward) giving a
//             current reference limited to +-Imax, PI current loop giving a voltage limited to
//             +-Umax, back-calculation anti-windup on both integrators
//                                                            states: i, z_current, z_position
// The limits switch the equations: each is a mode (free, +limit, -limit) changed by IDA root
// functions, so the residual is smooth between events and the switching times are located.
// With position_loop.sample_rate the position loop is digital: its current reference is
// computed at the samples and held; z_position is then the controller's own memory.
// The modes and the held values are the run's (ActuatorState); a DriveSystem is const once built.
//
// The implementation, one responsibility per file (src/model/):
//   drive_system.cpp     construction: the layout of x and the resolved gains; the states' names, tolerances
//   drive_signals.cpp    the command signals of voltage and current mode
//   drive_reference.cpp  the position loop's reference and feed-forward along the trajectory
//   drive_loops.cpp      the loop laws: position PID (continuous and sampled), current PI, limits
//   drive_motor.cpp      the equations the drives add: the motor's electrical one and the loops'
//                        integrators, their Jacobian, the torque on the arm, the electrical output
//   drive_thermal.cpp    the windings' two-node thermal network (drive.thermal): rows, Jacobian, R(T)
//   drive_state.cpp      the run's state: how it starts, the switching functions and the switch;
//                        consistent x and x' at t0
#include <array>
#include <memory>
#include <type_traits>

#include "deltasim/model/actuation_config.hpp"
#include "deltasim/model/actuator.hpp"
#include "deltasim/model/model.hpp"

namespace deltasim {

class Trajectory;

class DriveSystem final : public Actuator {
 public:
  /// Throws std::invalid_argument (e.g. a reference that cannot be assembled).
  DriveSystem(const Model& model, const DriveConfig& config, const TrajectoryConfig& trajectory, const Vec6& initial_q);
  ~DriveSystem() override;
  DriveSystem(const DriveSystem&) = delete;
  DriveSystem& operator=(const DriveSystem&) = delete;

  ActuatorState initial_state() const override;
  MotorTorque motor(const ActuatorState& s, int i, double t, const Vec6& q, const Vec6& v,
                    const double* x) const override;

  int state_count() const override { return state_count_; }
  /// The angles enter only through the continuous position loop's error; the rates through the
  /// back-EMF and its feed-forward, affinely.
  bool state_laws_depend_on_pose() const override { return config_.mode == DriveMode::position && z_position_ >= 0; }
  /// Motor, PI loops and anti-windup are linear in the currents and integrators; the limits
  /// enter only as switching modes.
  bool state_laws_affine_in_states() const override { return temperature_ < 0; }  // i^2 R(T) is not
  std::string state_name(int k) const override;
  double state_tolerance(int k, double angle_tolerance) const override;
  void state_residual(const ActuatorState& s, double t, const Vec6& q, const Vec6& v, const double* x, const double* xp,
                      double* r) const override;
  void add_state_jacobian(const ActuatorState& s, double t, const Vec6& q, const Vec6& v, const double* x, double cj,
                          Eigen::MatrixXd& J, int row, ActuatorColumns c) const override;
  void mark_state_structure(Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>& s, int row,
                            ActuatorColumns c) const override;
  void initial_states(const ActuatorState& s, double t0, const Vec6& q, const Vec6& v, double* x,
                      double* xp) const override;

  double sample_period() const override { return sample_period_; }
  void sample(ActuatorState& s, double t, const Vec6& q, const Vec6& v, const double* x) const override;
  std::vector<double> breakpoints() const override;

  int root_count() const override;
  void roots(const ActuatorState& s, double t, const Vec6& q, const Vec6& v, const double* x, double* g) const override;
  bool switch_modes(ActuatorState& s, double t, const Vec6& q, const Vec6& v, const double* x, const int* crossed,
                    std::vector<ActuatorEvent>& events) const override;

  double reference(const ActuatorState& s, int i, double t) const override;
  bool electrical_state(const ActuatorState& s, double t, const Vec6& q, const Vec6& v, const double* x, Vec3& current,
                        Vec3& voltage) const override;
  bool winding_temperatures(const double* x, Vec3& winding) const override;

  const DriveConfig& config() const { return config_; }

 private:
  /// A value with its partials with respect to (phi_i, phi_i', i_i, z_current_i, z_position_i),
  /// or the value alone where no Jacobian is built (the residual, the switching functions, the
  /// output), which then skips computing and copying the partials.
  struct NoPartials {};
  template <bool kPartials>
  struct Quantity {
    double value = 0;
    [[no_unique_address]] std::conditional_t<kPartials, std::array<double, 5>, NoPartials> d{};
  };
  enum Partial { kAngle = 0, kRate, kCurrent, kZCurrent, kZPosition };
  /// The loop quantities of motor i in the modes of `s`.
  template <bool kPartials>
  struct LoopQuantities {
    using Q = Quantity<kPartials>;
    Q current_command;    ///< position loop output before the limit [A]
    Q current_reference;  ///< after the limit [A]
    Q voltage_command;    ///< current loop output (or the commanded voltage) before the limit [V]
    Q voltage;            ///< after the limit [V]
    Q position_error;     ///< phi_ref - phi [rad]
  };
  using Loop = LoopQuantities<true>;
  using LoopValues = LoopQuantities<false>;
  template <bool kPartials>
  LoopQuantities<kPartials> loop_t(const ActuatorState& s, int i, double t, double angle, double rate, const double* x,
                                   const DriveReference& ref) const;
  Loop loop(const ActuatorState& s, int i, double t, double angle, double rate, const double* x,
            const DriveReference& ref) const {
    return loop_t<true>(s, i, t, angle, rate, x, ref);
  }
  LoopValues loop_values(const ActuatorState& s, int i, double t, double angle, double rate, const double* x,
                         const DriveReference& ref) const {
    return loop_t<false>(s, i, t, angle, rate, x, ref);
  }
  /// What loop_t() needs of the reference at t: all of it for the continuous position loop; nothing
  /// otherwise (a sampled loop holds its output between samples: its reference, the trajectory's
  /// inverse dynamics, is needed at the samples only).
  DriveReference loop_reference(const ActuatorState& s, double t) const {
    return config_.mode == DriveMode::position && z_position_ >= 0 ? reference_at(s, t) : DriveReference{};
  }
  /// The value of a limited quantity in switching mode `mode`.
  static double limited(int mode, double command, double limit) { return mode == 0 ? command : mode * limit; }
  double command(int i, double t) const;  ///< voltage or current command signal
  double command_rate(int i, double t) const;
  /// The position loop's reference at t, through the cache in `s`.
  DriveReference reference_at(const ActuatorState& s, double t) const;
  /// Which limits switch by root functions: the current limit unless the position loop is
  /// sampled (then it acts at the samples), the voltage limit unless the source is ideal.
  bool current_limit_has_roots() const { return config_.mode == DriveMode::current || z_position_ >= 0; }
  bool voltage_limit_has_roots() const {
    return config_.mode == DriveMode::voltage || config_.mode == DriveMode::position;
  }
  /// Ke N of arm i [V s/rad]: back-EMF per arm rate.
  double back_emf_factor(int i) const { return arms_[i].motor.back_emf_constant * arms_[i].gearbox.ratio; }
  /// The position integrator that, with the proportional and damping part `pd` and the
  /// feed-forward, gives the current holding the start at `rate` (bumpless start).
  double bumpless_integrator(int i, double rate, double pd, const DriveReference& ref) const;

  /// Motor i's winding resistance [ohm]: at its temperature state with drive.thermal, else R.
  double resistance(int i, const double* x) const;
  /// The thermal network's rows (drive_thermal.cpp): C T' = heat in - heat out, per node.
  void thermal_residual(const double* x, const double* xp, double* r) const;
  void add_thermal_jacobian(const double* x, double cj, Eigen::MatrixXd& J, int row, ActuatorColumns c) const;
  void mark_thermal_structure(Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>& s, int row, ActuatorColumns c) const;

  // Offsets of the state groups in x (-1: absent). temperature_: the three windings, then the
  // three housings [degC] (drive.thermal).
  int current_ = -1, z_current_ = -1, z_position_ = -1, temperature_ = -1, state_count_ = 0;
  std::array<double, 3> winding_capacity_{}, housing_capacity_{};  ///< C_w = tau_w / R_wh, C_h = tau_h / R_ha [J/K]

  const Model* model_;
  DriveConfig config_;
  std::array<ArmDriveConfig, 3> arms_;  ///< motor and gearbox per arm
  // Per arm:
  std::array<double, 3> k_torque_{};                   ///< eta N Kt [N m/A]
  std::array<double, 3> kp_current_{}, ki_current_{};  ///< the current loop's resolved gains [V/A, V/(A s)]
  std::array<double, 3> aw_current_{};                 ///< back-calculation gain of the current integrator [1/V]
  double aw_position_ = 0;                             ///< of the position integrator [1/(N m s)]
  std::unique_ptr<const Trajectory> trajectory_;
  Vec3 hold_angle_, hold_torque_;  ///< reference without a trajectory: stay at the initial pose
  double sample_period_ = 0;
};

}  // namespace deltasim
