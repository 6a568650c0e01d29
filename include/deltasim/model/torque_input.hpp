#pragma once
// Motor torques tau(t, q, v) in torque mode: constant, holding, sinusoid, table, joint PD, or
// tracking of the planned trajectory (joint PD about its inverse kinematics, with its inverse
// dynamics as feed-forward).
#include <array>
#include <memory>
#include <vector>

#include "deltasim/model/actuation_config.hpp"
#include "deltasim/model/actuator.hpp"
#include "deltasim/model/model.hpp"

namespace deltasim {

/// Holding torques are resolved against the model up front. With sampled control the run's
/// state holds the feedback torques (zero-order hold), set by the integrator driver through
/// sample(); torque inputs have no states x (x is ignored).
class TorqueInput final : public Actuator {
 public:
  /// `initial_q` resolves "hold" and the default PD reference offset. Throws std::invalid_argument.
  TorqueInput(const Model& model, const InputConfig& config, const Vec6& initial_q);
  /// With a trajectory for `tracking` motors (it starts at the initial platform position).
  TorqueInput(const Model& model, const InputConfig& config, const TrajectoryConfig& trajectory, const Vec6& initial_q);
  ~TorqueInput() override;
  TorqueInput(const TorqueInput&) = delete;
  TorqueInput& operator=(const TorqueInput&) = delete;

  /// Holds the torques of the initial pose at rest.
  ActuatorState initial_state() const override;
  MotorTorque motor(const ActuatorState& s, int i, double t, const Vec6& q, const Vec6& v,
                    const double* x) const override;
  /// Sampled control: period [s] (0: continuous), and the controller update at a sample time,
  /// held until the next one. The driver calls it at t0 and then at every k * period.
  double sample_period() const override { return sample_period_; }
  void sample(ActuatorState& s, double t, const Vec6& q, const Vec6& v, const double* x) const override;

  /// Times where the torque is not smooth in t (trajectory kinks), for the integrator to stop at.
  std::vector<double> breakpoints() const override;
  /// PD or tracking reference angle of motor i at t (NaN for other kinds), for output and plots.
  double reference(const ActuatorState& s, int i, double t) const override;

 private:
  struct Motor {
    MotorInputConfig config;
    double hold = 0;  ///< static holding torque used by `hold` and PD feed-forward [N m]
    double offset = 0;
  };
  /// The unsampled torque; `s` (may be null) caches the sinusoid's phase.
  MotorTorque continuous(const ActuatorState* s, int i, double t, const Vec6& q, const Vec6& v) const;
  struct Phase {
    double sin, cos;
  };
  /// sin and cos of omega t + phase of motor i, through the cache in `s` when there is one.
  Phase phase_at(const ActuatorState* s, int i, double t) const;
  std::array<Motor, 3> motors_;
  double sample_period_ = 0;
  const Model* model_ = nullptr;
  std::unique_ptr<const class Trajectory> trajectory_;  ///< for `tracking`
  std::array<double, 3> initial_hold_{};                ///< the torques sampled at the initial pose at rest [N m]
};

}  // namespace deltasim
