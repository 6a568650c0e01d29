#pragma once
// Andrews' squeezing mechanism: seven rigid bodies in a plane, driven by a constant torque and
// pulled by a spring, closed by three planar loops (6 constraints on 7 angles): the index-3
// problem of the Test Set for IVP Solvers (Mazzia and Magherini, problem `andrews`; Hairer and
// Wanner, Solving ODEs II, section VII.7), with its published parameters, consistent initial
// values and reference solution at t = 0.03.
#include <array>

#include "deltasim/model/mechanical_system.hpp"

namespace deltasim {

/// The test set's parameters (SI units), as published.
struct AndrewsParameters {
  double m1 = .04325, m2 = .00365, m3 = .02373, m4 = .00706, m5 = .07050, m6 = .00706, m7 = .05498;  ///< [kg]
  double i1 = 2.194e-6, i2 = 4.410e-7, i3 = 5.255e-6, i4 = 5.667e-7, i5 = 1.169e-5, i6 = 5.667e-7,
         i7 = 1.912e-5;                                                                ///< [kg m^2]
  double xa = -.06934, ya = -.00227, xb = -.03635, yb = .03273, xc = .014, yc = .072;  ///< fixed points [m]
  double d = 28e-3, da = 115e-4, e = 2e-2, ea = 1421e-5, rr = 7e-3, ra = 92e-5;        ///< [m]
  double ss = 35e-3, sa = 1874e-5, sb = 1043e-5, sc = 18e-3, sd = 2e-2;                ///< [m]
  double ta = 2308e-5, tb = 916e-5, u = 4e-2, ua = 1228e-5, ub = 449e-5;               ///< [m]
  double zf = 2e-2, zt = 4e-2, fa = 1421e-5;                                           ///< [m]
  double c0 = 4530;                                                                    ///< spring stiffness [N/m]
  double l0 = 7785e-5;                                                                 ///< spring rest length [m]
  double mom = 33e-3;                                                                  ///< driving torque on beta [N m]
};

class AndrewsSqueezer final : public MechanicalSystem {
 public:
  explicit AndrewsSqueezer(const AndrewsParameters& p = {});

  std::string name() const override { return "andrews"; }
  int coordinates() const override { return 7; }
  int constraints() const override { return 6; }
  std::string coordinate_name(int k) const override;
  std::string coordinate_unit(int) const override { return "rad"; }
  std::string constraint_unit(int) const override { return "m"; }
  std::string multiplier_unit(int) const override { return "N"; }  // torques [N m] per loop length [m]

  void mass_matrix(const Vector& q, Matrix& M) const override;
  void forces(double t, const Vector& q, const Vector& v, Vector& f) const override;
  void constraint(const Vector& q, Vector& g) const override;
  void constraint_jacobian(const Vector& q, Matrix& G) const override;
  void constraint_bias(const Vector& q, const Vector& v, Vector& b) const override;
  void mass_times_accel_dq(const Vector& q, const Vector& a, Matrix& out) const override;
  void forces_dq(double t, const Vector& q, const Vector& v, Matrix& out) const override;
  void forces_dv(double t, const Vector& q, const Vector& v, Matrix& out) const override;
  void constraint_transpose_dq(const Vector& q, const Vector& lambda, Matrix& out) const override;
  void constraint_jacobian_dq(const Vector& q, const Vector& w, Matrix& out) const override;
  void constraint_bias_dq(const Vector& q, const Vector& v, Matrix& out) const override;
  /// T + V with V the spring's energy and -mom beta (the constant torque's potential).
  double energy(const Vector& q, const Vector& v) const override;
  State initial_state() const override;

  const AndrewsParameters& parameters() const { return p_; }

 private:
  AndrewsParameters p_;
};

/// The test set's consistent accelerations and multipliers at t = 0 (with v = 0).
Eigen::VectorXd andrews_initial_acceleration();
Eigen::VectorXd andrews_initial_multipliers();

/// The test set's reference solution at t = 0.03 (PSIDE, rtol = atol = 1e-14): q (7), v (7),
/// a = q'' (7), lambda (6), in that order.
const std::array<double, 27>& andrews_reference_solution();

}  // namespace deltasim
