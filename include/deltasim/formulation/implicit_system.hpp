#pragma once
// What an integrator needs of an implicit system F(t, y, y') = 0: its size and components, the
// residual, the analytic Jacobian dF/dy + cj dF/dy' with its sparsity, the input power for the
// work integral, switching roots, projection, and an explicit form where one exists. The Delta's
// formulations (formulation.hpp) and those of any mechanical system (system_formulation.hpp)
// are such systems.
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace deltasim {

/// Structural nonzeros of the Jacobian in compressed sparse column form, built once.
struct SparsityPattern {
  int n = 0;
  std::vector<long> column_start;  ///< (n + 1)
  std::vector<long> row_index;     ///< (nnz), ascending within each column
  long nonzeros() const { return static_cast<long>(row_index.size()); }
  static SparsityPattern from_structure(const Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>& s);
};

class ImplicitSystem {
 public:
  virtual ~ImplicitSystem() = default;

  virtual int size() const = 0;
  /// Per component: 1 differential, 0 algebraic (IDASetId).
  virtual Eigen::VectorXd differential_ids() const = 0;
  /// Absolute tolerances per component, from the per-group settings.
  virtual Eigen::VectorXd absolute_tolerances() const = 0;
  /// Name of component k of y, for messages ("v.phi2").
  virtual std::string component_name(int k) const = 0;

  /// F(t, y, y') into r. No allocation; returns false if the state is not evaluable.
  virtual bool residual(double t, const double* y, const double* yp, double* r) const = 0;
  /// dF/dy + cj dF/dy' into J (pre-sized n x n; entries outside pattern() stay zero).
  virtual void jacobian(double t, const double* y, const double* yp, double cj, Eigen::MatrixXd& J) const = 0;
  virtual const SparsityPattern& pattern() const = 0;

  /// Power delivered by the inputs [W]: integrated for the energy balance.
  virtual double input_power(double t, const double* y) const = 0;

  /// Called after each accepted step: may move (y, y') back onto the constraints and return
  /// true, after which the integrator restarts from them. Most formulations never do.
  virtual bool project(double /*t*/, Eigen::VectorXd& /*y*/, Eigen::VectorXd& /*yp*/) const { return false; }
  virtual bool may_project() const { return false; }

  /// Where the actuator's states (motor currents, controller integrators) start in y; size()
  /// when it has none.
  virtual int actuator_offset() const { return size(); }
  /// Root functions of the actuator's switching (limits), for IDA's root finding.
  virtual int root_count() const { return 0; }
  virtual void roots(double /*t*/, const double* /*y*/, double* /*g*/) const {}
  /// Structural entries beyond those seen when probing (switching modes not active then).
  virtual void mark_structure(Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>& /*s*/) const {}

  // Explicit form y' = f(t, y), for one-step integrators (ARKODE); only the task-space ODE
  // (`minimal`) has one. `part` selects the mechanical components or the actuator's (the other
  // components are set to zero): the additive split f = f_mechanics + f_actuator lets the stiff
  // current loops be implicit and the rest explicit. Where the actuator's laws do not depend on
  // the pose (Actuator::state_laws_depend_on_pose), f_actuator is the actuator's f at rest and
  // f_mechanics carries the rest of the actuator rows: the implicit part needs no kinematics.
  enum class RhsPart { all, mechanics, actuator };
  virtual bool has_explicit_form() const { return false; }
  /// False if the state is not evaluable. With `power`, the mechanical parts also give the input
  /// power there (the torques are at hand).
  virtual bool explicit_rhs(double /*t*/, const double* /*y*/, double* /*ydot*/, RhsPart /*part*/,
                            double* /*power*/ = nullptr) const {
    return false;
  }
  /// True where f_actuator is affine in y while the switching modes hold: its Jacobian is then
  /// fixed between switches and one Newton iteration solves an implicit stage.
  virtual bool actuator_rhs_is_affine() const { return false; }
  /// d f_actuator / dy into J (n x n; the mechanical rows zero).
  virtual void actuator_rhs_jacobian(double /*t*/, const double* /*y*/, Eigen::MatrixXd& /*J*/) const {}
};

/// Structural nonzeros found by evaluating the Jacobian at the given (y, y') samples with a
/// generic cj. Samples should be generic (random, nonzero multipliers).
SparsityPattern probe_pattern(const ImplicitSystem& f,
                              const std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>>& samples);

}  // namespace deltasim
