#pragma once
// Stabilised index-2 formulation (Gear-Gupta-Leimkuhler): position and velocity constraints are
// both enforced, a second multiplier mu keeps q' consistent with them.
//   y = (q, v, lambda, mu)   rows: kinematics q' - v - G^T mu = 0             (6)
//                                  dynamics   M v' - Q - S tau - G^T lambda = 0  (6)
//                                  velocity   G v = 0                          (3)
//                                  position   g(q) = 0                         (3)
// lambda and mu are algebraic (index 2); by default they stay out of IDA's error test.
#include "deltasim/formulation/constrained_formulation.hpp"

namespace deltasim {

struct GglLayout {
  static constexpr int q = 0;
  static constexpr int v = 6;
  static constexpr int lambda = 12;
  static constexpr int mu = 15;  ///< (3) velocity-correction multipliers [1/s]
  static constexpr int size = 18;
};

class GglFormulation final : public ConstrainedFormulation {
 public:
  GglFormulation(const Model& model, const ActuatorView& input, const SolverConfig& solver);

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
};

}  // namespace deltasim
