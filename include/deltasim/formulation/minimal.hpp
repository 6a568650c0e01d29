#pragma once
// The drift-free reference: the task-space ODE in (p, p') (report eqs. 69-76). The motor angles
// come from closed-form inverse kinematics, their rates and accelerations from the velocity and
// acceleration constraints, and the dynamics are projected onto the tangent of the constraint
// manifold with T = dq/dp = [I; dphi/dp], which eliminates lambda:
//   y = (p, p', x)   rows: p' - y_p' = 0                               (3)
//                          T^T (M q'' - Q - S tau) = 0                 (3)
//                          x' - f_x(t, q, v, x) = 0                    (actuator states)
// g = 0 and G v = 0 hold to roundoff by construction. Its Jacobian comes from Eigen's AutoDiff
// through the same model expressions (model/model_terms.hpp), chained through the lift for the
// actuator rows. It is also an explicit ODE y' = f(t, y) (T^T M T is 3 x 3 and positive
// definite), which one-step integrators (solver.integrator = arkode) take directly.
#include "deltasim/formulation/formulation.hpp"
#include "deltasim/formulation/solver_config.hpp"
#include "deltasim/model/actuation_config.hpp"
#include "deltasim/model/actuator.hpp"
#include "deltasim/model/task_space.hpp"

namespace deltasim {

struct MinimalLayout {
  static constexpr int p = 0;       ///< (3) platform position
  static constexpr int pdot = 3;    ///< (3) platform velocity
  static constexpr int states = 6;  ///< actuator states, if any
  static constexpr int mechanical_size = 6;
};

class MinimalFormulation final : public Formulation {
 public:
  MinimalFormulation(const Model& model, const ActuatorView& input, const SolverConfig& solver);

  int size() const override { return MinimalLayout::mechanical_size + input_.state_count(); }
  Eigen::VectorXd differential_ids() const override { return Eigen::VectorXd::Ones(size()); }
  Eigen::VectorXd absolute_tolerances() const override;
  std::string component_name(int k) const override;
  bool residual(double t, const double* y, const double* yp, double* r) const override;
  void jacobian(double t, const double* y, const double* yp, double cj, Eigen::MatrixXd& J) const override;
  const SparsityPattern& pattern() const override { return pattern_; }
  InitialValues initial_values(const MechanicalPose& pose, double t0) const override;
  void restart_values(double t, Eigen::VectorXd& y, Eigen::VectorXd& yp) const override;
  double input_power(double t, const double* y) const override;
  MechanicalState mechanical_state(double t, const double* y, const double* yp) const override;

  int actuator_offset() const override { return MinimalLayout::states; }
  int root_count() const override { return input_.root_count(); }
  void roots(double t, const double* y, double* g) const override;
  void mark_structure(Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>& s) const override;

  bool has_explicit_form() const override { return true; }
  bool explicit_rhs(double t, const double* y, double* ydot, RhsPart part, double* power = nullptr) const override;
  void actuator_rhs_jacobian(double t, const double* y, Eigen::MatrixXd& J) const override;
  bool actuator_rhs_is_affine() const override {
    return input_.state_count() > 0 && !input_.state_laws_depend_on_pose() && input_.state_laws_affine_in_states();
  }

 private:
  /// The actuator rows' d/dy (+ cj d/dy') times `sign` into J, from the joint-space partials
  /// chained through the lift's dq/dy and dv/dy.
  void add_state_rows(double t, const double* y, double cj, double sign, Eigen::MatrixXd& J) const;

  const Model& model_;
  ActuatorView input_;
  SolverConfig solver_;
  SparsityPattern pattern_;
  mutable Eigen::MatrixXd joint_state_jacobian_;  ///< m x (12 + m) workspace: one run, one thread
  /// The last lift at p'' = 0, by (p, p'): the right-hand sides, the power and Newton's
  /// iterations (which change only the actuator states) evaluate the same platform state often.
  struct LiftCache {
    Vec6 key = Vec6::Constant(NAN);
    bool ok = false;
    LiftedState<double> state;
  };
  mutable LiftCache lift_cache_;
  const LiftedState<double>* lift_at_rest(const double* y) const;
};

}  // namespace deltasim
