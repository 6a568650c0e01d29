#pragma once
// A holonomic mechanical system in n coordinates q with m constraints:
//   M(q) q'' = f(t, q, v) - G(q)^T lambda,    g(q) = 0,    G = dg/dq,    v = q',
// where f holds the applied forces minus the velocity terms. With the acceleration term
// (dG/dt) v (so that g'' = G q'' + (dG/dt) v) and the analytic derivatives of each term, the
// formulations of formulation/system_formulation.hpp reduce it to index 1 (or stabilise it) and
// give IDA their exact Jacobian. Andrews' squeezer (andrews.hpp) is one; docs/api.md shows how to
// write your own. Sizes are dynamic: a system of 7 coordinates or 70.
#include <limits>
#include <string>

#include <Eigen/Core>

namespace deltasim {

class MechanicalSystem {
 public:
  using Vector = Eigen::VectorXd;
  using Matrix = Eigen::MatrixXd;

  virtual ~MechanicalSystem() = default;

  virtual std::string name() const = 0;
  virtual int coordinates() const = 0;  ///< n
  virtual int constraints() const = 0;  ///< m
  /// Name and unit of coordinate k ("beta", "rad"), for columns, messages and tolerances (a
  /// coordinate in "rad" takes solver.atol_angle, else solver.atol_position).
  virtual std::string coordinate_name(int k) const = 0;
  virtual std::string coordinate_unit(int k) const = 0;
  /// Unit of constraint i ("m"), for the drift diagnostics.
  virtual std::string constraint_unit(int i) const = 0;
  /// Unit of multiplier i ("N"): that of a generalised force over that of constraint i.
  virtual std::string multiplier_unit(int /*i*/) const { return ""; }

  // The equations. Outputs are pre-sized by the caller (n, m, n x n, m x n) and fully written.
  virtual void mass_matrix(const Vector& q, Matrix& M) const = 0;
  virtual void forces(double t, const Vector& q, const Vector& v, Vector& f) const = 0;
  virtual void constraint(const Vector& q, Vector& g) const = 0;
  virtual void constraint_jacobian(const Vector& q, Matrix& G) const = 0;
  /// (dG/dt) v = d(G(q) v)/dq v (m).
  virtual void constraint_bias(const Vector& q, const Vector& v, Vector& b) const = 0;

  // Their derivatives, for the formulations' Jacobian.
  /// d(M(q) a)/dq (n x n).
  virtual void mass_times_accel_dq(const Vector& q, const Vector& a, Matrix& out) const = 0;
  virtual void forces_dq(double t, const Vector& q, const Vector& v, Matrix& out) const = 0;  ///< (n x n)
  virtual void forces_dv(double t, const Vector& q, const Vector& v, Matrix& out) const = 0;  ///< (n x n)
  /// d(G(q)^T lambda)/dq (n x n).
  virtual void constraint_transpose_dq(const Vector& q, const Vector& lambda, Matrix& out) const = 0;
  /// d(G(q) w)/dq (m x n).
  virtual void constraint_jacobian_dq(const Vector& q, const Vector& w, Matrix& out) const = 0;
  /// d((dG/dt) v)/dq (m x n).
  virtual void constraint_bias_dq(const Vector& q, const Vector& v, Matrix& out) const = 0;
  /// d((dG/dt) v)/dv (m x n): (dG/dt) v is quadratic in v, so this is 2 d(G(q) v)/dq.
  virtual void constraint_bias_dv(const Vector& q, const Vector& v, Matrix& out) const {
    constraint_jacobian_dq(q, v, out);
    out *= 2.0;
  }

  /// The energy T + V that the motion conserves, where it does (every applied force derived
  /// from a potential); NaN where the system has none. The run's energy diagnostic.
  virtual double energy(const Vector& /*q*/, const Vector& /*v*/) const {
    return std::numeric_limits<double>::quiet_NaN();
  }

  /// Where a run starts: q on g(q) = 0 and v with G(q) v = 0 (a bundled system's published
  /// consistent values).
  struct State {
    Vector q, v;
  };
  virtual State initial_state() const = 0;
};

}  // namespace deltasim
