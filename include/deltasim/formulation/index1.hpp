#pragma once
// Acceleration-level formulations: g = 0 replaced by g'' + 2 alpha g' + beta^2 g = 0.
//   `index1`      alpha = beta = 0: G q'' + (dG/dt) q' = 0; g and G v drift.
//   `baumgarte`   alpha, beta > 0: the drift is damped (Baumgarte stabilisation).
//   `projection`  index1, and (q, v) projected back onto g = 0, G v = 0 when the drift passes a
//                 threshold (mass-weighted), after which IDA restarts.
//   y = (q, v, lambda, x)   rows: kinematics q' - v = 0                              (6)
//                                 dynamics   M v' - Q - S tau - G^T lambda = 0       (6)
//                                 constraint G v' + (dG/dt) v + 2 alpha G v + beta^2 g = 0  (3)
//                                 actuator   x' - f(t, q, v, x) = 0 (drives only)
#include "deltasim/formulation/constrained_formulation.hpp"

namespace deltasim {

/// Offsets in y of the acceleration-level formulations.
struct Index1Layout {
  static constexpr int q = 0;        ///< (6) positions and angles
  static constexpr int v = 6;        ///< (6) their rates
  static constexpr int lambda = 12;  ///< (3) multipliers
  static constexpr int size = 15;
};

class Index1Formulation final : public ConstrainedFormulation {
 public:
  /// `kind` is index1, baumgarte or projection.
  Index1Formulation(const Model& model, const ActuatorView& input, const SolverConfig& solver, FormulationKind kind);

  Eigen::VectorXd differential_ids() const override;
  Eigen::VectorXd absolute_tolerances() const override;
  std::string component_name(int k) const override;
  bool residual(double t, const double* y, const double* yp, double* r) const override;
  void jacobian(double t, const double* y, const double* yp, double cj, Eigen::MatrixXd& J) const override;
  InitialValues initial_values(const MechanicalPose& pose, double t0) const override;
  void restart_values(double t, Eigen::VectorXd& y, Eigen::VectorXd& yp) const override;
  double input_power(double t, const double* y) const override;
  MechanicalState mechanical_state(double t, const double* y, const double* yp) const override;
  bool mechanical_state_needs_rate() const override { return false; }  // lambda is in y
  bool project(double t, Eigen::VectorXd& y, Eigen::VectorXd& yp) const override;
  bool may_project() const override { return projecting_; }

 private:
  double alpha_ = 0, beta_ = 0;  ///< Baumgarte gains [1/s]
  bool projecting_ = false;
};

/// Name of coordinate j of q ("Xp", ..., "phi3").
const char* coordinate_name(int j);

}  // namespace deltasim
