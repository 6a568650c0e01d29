#include "deltasim/model/delta_system.hpp"

#include "deltasim/model/dynamics.hpp"
#include "deltasim/model/kinematics.hpp"

namespace deltasim {

namespace {

Vec6 six(const Eigen::VectorXd& x) { return x.head<6>(); }

}  // namespace

DeltaSystem::DeltaSystem(const Model& model, const Vec3& torque, const Vec6& q0, const Vec6& v0)
    : model_(model), torque_(torque), q0_(q0), v0_(v0) {}

std::string DeltaSystem::coordinate_name(int k) const {
  static constexpr const char* names[kNumCoords] = {"Xp", "Yp", "Zp", "phi1", "phi2", "phi3"};
  return names[k];
}

void DeltaSystem::mass_matrix(const Vector& q, Matrix& M) const { M = deltasim::mass_matrix(model_, six(q)); }

void DeltaSystem::forces(double, const Vector& q, const Vector& v, Vector& f) const {
  f = passive_force(model_, six(q), six(v));
  f.segment<3>(kArms) += torque_;
}

void DeltaSystem::constraint(const Vector& q, Vector& g) const { g = deltasim::constraint(model_, six(q)); }

void DeltaSystem::constraint_jacobian(const Vector& q, Matrix& G) const {
  G = deltasim::constraint_jacobian(model_, six(q));
}

void DeltaSystem::constraint_bias(const Vector& q, const Vector& v, Vector& b) const {
  b = deltasim::constraint_bias(model_, six(q), six(v));
}

void DeltaSystem::mass_times_accel_dq(const Vector& q, const Vector& a, Matrix& out) const {
  DynamicsPartials p;
  dynamics_partials(model_, six(q), Vec6::Zero(), six(a), p);
  out = p.mass_times_accel_dq;
}

void DeltaSystem::forces_dq(double, const Vector& q, const Vector& v, Matrix& out) const {
  DynamicsPartials p;
  dynamics_partials(model_, six(q), six(v), Vec6::Zero(), p);
  out = p.passive_dq;  // the torques are constant
}

void DeltaSystem::forces_dv(double, const Vector& q, const Vector& v, Matrix& out) const {
  DynamicsPartials p;
  dynamics_partials(model_, six(q), six(v), Vec6::Zero(), p);
  out = p.passive_dv;
}

// Row i of G: 2 d_i^T in the p columns, -2 d_i . e_i in column phi_i, with d_i = p - B_i(phi_i),
// dd_i/dphi_i = -e_i, de_i/dphi_i = f_i, df_i/dphi_i = -e_i.

void DeltaSystem::constraint_transpose_dq(const Vector& q, const Vector& lambda, Matrix& out) const {
  out.setZero();
  for (int i = 0; i < kNumChains; ++i) {
    const ChainPoint cp = chain_point(model_, six(q), i);
    const int arm = kArms + i;
    out.block<3, 3>(kPlatform, kPlatform) += 2.0 * lambda[i] * Mat3::Identity();
    out.block<3, 1>(kPlatform, arm) += -2.0 * lambda[i] * cp.e;
    out.block<1, 3>(arm, kPlatform) += -2.0 * lambda[i] * cp.e.transpose();
    out(arm, arm) += 2.0 * lambda[i] * (cp.e.squaredNorm() - cp.d.dot(cp.f));
  }
}

void DeltaSystem::constraint_jacobian_dq(const Vector& q, const Vector& w, Matrix& out) const {
  out.setZero();
  const Vec3 wp = w.segment<3>(kPlatform);
  for (int i = 0; i < kNumChains; ++i) {
    const ChainPoint cp = chain_point(model_, six(q), i);
    const int arm = kArms + i;
    const double wa = w[arm];
    out.block<1, 3>(i, kPlatform) = 2.0 * (wp - wa * cp.e).transpose();
    out(i, arm) = -2.0 * cp.e.dot(wp) + 2.0 * wa * (cp.e.squaredNorm() - cp.d.dot(cp.f));
  }
}

void DeltaSystem::constraint_bias_dq(const Vector& q, const Vector& v, Matrix& out) const {
  // b_i = 2 |p' - e_i r|^2 - 2 (d_i . f_i) r^2 with r = phi_i'.
  out.setZero();
  for (int i = 0; i < kNumChains; ++i) {
    const ChainPoint cp = chain_point(model_, six(q), i);
    const int arm = kArms + i;
    const double r = v[arm];
    const Vec3 w = v.segment<3>(kPlatform) - cp.e * r;
    out.block<1, 3>(i, kPlatform) = -2.0 * r * r * cp.f.transpose();
    out(i, arm) = -4.0 * r * w.dot(cp.f) + 2.0 * r * r * (cp.e.dot(cp.f) + cp.d.dot(cp.e));
  }
}

double DeltaSystem::energy(const Vector& q, const Vector& v) const {
  // The constant torques and the constant external force have the potentials -tau . phi and -F . p.
  return kinetic_energy(model_, six(q), six(v)) + potential_energy(model_, six(q)) - torque_.dot(q.segment<3>(kArms)) -
         model_.external_force.dot(q.segment<3>(kPlatform));
}

MechanicalSystem::State DeltaSystem::initial_state() const { return {q0_, v0_}; }

}  // namespace deltasim
