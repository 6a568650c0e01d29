#pragma once
// A formulation turns the index-3 Delta DAE into an implicit system F(t, y, y') = 0 that IDA can
// integrate, with its analytic Jacobian dF/dy + cj dF/dy', the sparsity of that Jacobian, and
// consistent initial values.
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "deltasim/formulation/implicit_system.hpp"
#include "deltasim/model/model.hpp"

namespace deltasim {

struct MechanicalPose;

/// What a formulation reports about the mechanical state at (t, y, y').
struct MechanicalState {
  Vec6 q, v;
  Vec3 lambda;
  Vec3 tau;
};

struct InitialValues {
  Eigen::VectorXd y, yp;
  double residual_norm = 0;  ///< max |F(t0, y, y')|, checked against a bound
};

/// One of the Delta's formulations: an implicit system in the Delta's unknowns, with what the
/// run's driver needs beyond integrating it (initial and restart values, the mechanical state).
class Formulation : public ImplicitSystem {
 public:
  /// Consistent y, y' at t0 from a pose on g = 0, G v = 0. Throws std::runtime_error if the
  /// result does not satisfy F = 0.
  virtual InitialValues initial_values(const MechanicalPose& pose, double t0) const = 0;

  /// The model changed at t (a payload picked or placed) while q, v and the actuator states did
  /// not: the unknowns that follow from them (multipliers, accelerations, the states' rates) in
  /// y and y' again, so that the integrator restarts from a consistent state. Throws
  /// std::runtime_error where the state is not evaluable.
  virtual void restart_values(double t, Eigen::VectorXd& y, Eigen::VectorXd& yp) const = 0;
  virtual MechanicalState mechanical_state(double t, const double* y, const double* yp) const = 0;
  /// Whether mechanical_state() needs y' for the multipliers; a formulation that reads y alone
  /// says so, and a sample then interpolates y only.
  virtual bool mechanical_state_needs_rate() const { return true; }
};

}  // namespace deltasim
