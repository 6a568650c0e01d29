#pragma once
// The formulations of any MechanicalSystem (mechanical_system.hpp), with the system's sizes:
//   index1      y = (q, v, lambda)       q' - v = 0,  M v' - f + G^T lambda = 0,  G v' + (dG/dt) v = 0
//   baumgarte   the last row + 2 alpha G v + beta^2 g: the drift damped
//   projection  index1, and (q, v) projected back onto g = 0, G v = 0 (mass-weighted) when the
//               drift passes solver.projection_threshold, after which IDA restarts
//   ggl         y = (q, v, lambda, mu)   q' - v + G^T mu = 0,  M v' - f + G^T lambda = 0,
//               G v = 0,  g(q) = 0  (Gear-Gupta-Leimkuhler, index 2)
// The same rows as the Delta's formulations (formulation/index1.hpp, ggl.hpp) with the sign of
// the test set's convention (M q'' = f - G^T lambda). The Jacobian is the system's analytic
// derivatives assembled; its sparsity is probed once at random states. `minimal` (the Delta's
// task-space ODE) needs coordinates the system does not have and is not offered.
#include <memory>

#include "deltasim/formulation/implicit_system.hpp"
#include "deltasim/formulation/solver_config.hpp"
#include "deltasim/model/mechanical_system.hpp"

namespace deltasim {

class SystemFormulation final : public ImplicitSystem {
 public:
  /// Throws std::invalid_argument for `minimal`. The system must outlive the formulation.
  SystemFormulation(const MechanicalSystem& system, const SolverConfig& solver);

  int size() const override { return size_; }
  Eigen::VectorXd differential_ids() const override;
  Eigen::VectorXd absolute_tolerances() const override;
  std::string component_name(int k) const override;
  bool residual(double t, const double* y, const double* yp, double* r) const override;
  void jacobian(double t, const double* y, const double* yp, double cj, Eigen::MatrixXd& J) const override;
  const SparsityPattern& pattern() const override { return pattern_; }
  double input_power(double, const double*) const override { return 0.0; }  // in the energy: see energy()
  bool project(double t, Eigen::VectorXd& y, Eigen::VectorXd& yp) const override;
  bool may_project() const override { return kind_ == FormulationKind::projection; }

  /// Consistent (y, y') at t0 from q on g = 0 and v on G v = 0: the accelerations and
  /// multipliers from [M G^T; G 0] [a; lambda] = [f; -(dG/dt) v - 2 alpha G v - beta^2 g].
  /// Throws std::runtime_error if that matrix is singular or the result is not consistent.
  void initial_values(double t0, const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd& y,
                      Eigen::VectorXd& yp) const;

  const MechanicalSystem& system() const { return system_; }
  FormulationKind kind() const { return kind_; }
  // Where q, v and lambda sit in y.
  int q_offset() const { return 0; }
  int v_offset() const { return n_; }
  int lambda_offset() const { return 2 * n_; }

 private:
  /// q, v, lambda (and mu) from y and the accelerations from y' into the scratch vectors.
  void unpack(const double* y, const double* yp) const;
  /// Accelerations and multipliers at (t, q, v): the saddle-point solve of initial_values.
  void accelerations(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd& a,
                     Eigen::VectorXd& lambda) const;

  const MechanicalSystem& system_;
  SolverConfig solver_;
  FormulationKind kind_;
  int n_, m_, size_;
  double alpha_ = 0, beta_ = 0;  ///< Baumgarte gains [1/s]
  SparsityPattern pattern_;
  // Scratch for the residual and the Jacobian (one formulation per run: not shared by threads).
  mutable Eigen::MatrixXd M_, G_, dn_, dm_;
  mutable Eigen::VectorXd f_, g_, b_, q_, v_, a_, lambda_, mu_;
};

}  // namespace deltasim
