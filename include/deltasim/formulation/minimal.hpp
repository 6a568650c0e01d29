#pragma once
// The drift-free reference: the task-space ODE in (p, p') (report eqs. 69-76). The motor angles
// come from closed-form inverse kinematics, their rates and accelerations from the velocity and
// acceleration constraints, and the dynamics are projected onto the tangent of the constraint
// manifold with T = dq/dp = [I; dphi/dp], which eliminates lambda:
//   y = (p, p')   rows: p' - y_p' = 0                                  (3)
//                       T^T (M q'' - Q - S tau) = 0                    (3)
// g = 0 and G v = 0 hold to roundoff by construction. Its Jacobian comes from Eigen's AutoDiff
// through the same model expressions (model/model_terms.hpp).
#include "deltasim/formulation/solver_config.hpp"
#include "deltasim/model/actuation_config.hpp"
#include "deltasim/formulation/formulation.hpp"
#include "deltasim/model/actuator.hpp"

namespace deltasim {

struct MinimalLayout {
  static constexpr int p = 0;      ///< (3) platform position
  static constexpr int pdot = 3;   ///< (3) platform velocity
  static constexpr int size = 6;
};

class MinimalFormulation final : public Formulation {
 public:
  MinimalFormulation(const Model& model, const Actuator& input, const SolverConfig& solver);

  int size() const override { return MinimalLayout::size; }
  Eigen::VectorXd differential_ids() const override { return Eigen::VectorXd::Ones(MinimalLayout::size); }
  Eigen::VectorXd absolute_tolerances() const override;
  std::string component_name(int k) const override;
  bool residual(double t, const double* y, const double* yp, double* r) const override;
  void jacobian(double t, const double* y, const double* yp, double cj, Eigen::MatrixXd& J) const override;
  const SparsityPattern& pattern() const override { return pattern_; }
  InitialValues initial_values(const MechanicalPose& pose, double t0) const override;
  double input_power(double t, const double* y) const override;
  MechanicalState mechanical_state(double t, const double* y, const double* yp) const override;

 private:
  const Model& model_;
  const Actuator& input_;
  SolverConfig solver_;
  SparsityPattern pattern_;
};

}  // namespace deltasim
