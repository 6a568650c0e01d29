#pragma once
// The Delta as a MechanicalSystem: its model (any variant, each chain its own geometry) with
// constant motor torques tau, so that the generic formulations, drift study and run file of the
// mechanical-system core apply to it. The multipliers follow the core's sign (M q'' = f - G^T
// lambda): they are the Delta formulations' lambda negated. Runs with drives, trajectories and
// the singularity checks stay on the Delta's own fixed-size path (simulate.hpp); this one is for
// studies of the mechanics and checks one path against the other
// (tests/formulation/test_delta_system.cpp).
#include "deltasim/model/mechanical_system.hpp"
#include "deltasim/model/model.hpp"

namespace deltasim {

class DeltaSystem final : public MechanicalSystem {
 public:
  /// From the pose q0 with rates v0 (on g = 0, G v = 0); the model is copied.
  DeltaSystem(const Model& model, const Vec3& torque, const Vec6& q0, const Vec6& v0);

  std::string name() const override { return "delta"; }
  int coordinates() const override { return kNumCoords; }
  int constraints() const override { return kNumChains; }
  std::string coordinate_name(int k) const override;
  std::string coordinate_unit(int k) const override { return k < kArms ? "m" : "rad"; }
  std::string constraint_unit(int) const override { return "m^2"; }
  std::string multiplier_unit(int) const override { return "N/m"; }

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
  /// T + V - tau . phi - F . p (the constant torques' and external force's potentials).
  double energy(const Vector& q, const Vector& v) const override;
  State initial_state() const override;

 private:
  Model model_;
  Vec3 torque_;
  Vec6 q0_, v0_;
};

}  // namespace deltasim
