#include "deltasim/model/dynamics.hpp"

#include <cmath>

#include "deltasim/model/kinematics.hpp"

namespace deltasim {
namespace {

/// The constant parts of each variant: platform mass, arm inertia, and the gravity weights
/// w_p (on Zp) and w_a (on each arm, Q_phi = w_a g L1 cos phi).
struct VariantConstants {
  double platform_mass;    ///< diagonal of the p block [kg]
  double arm_inertia;      ///< diagonal of the phi block [kg m^2]
  double platform_weight;  ///< mass whose weight acts on Zp [kg]
  double arm_weight;       ///< signed mass whose weight acts on the arm at L1 [kg]
  double coupling;         ///< M(p, phi_i) = coupling * dB_i/dphi_i [kg]
};

VariantConstants constants(const Model& m) {
  const double L1sq = m.L1 * m.L1;
  switch (m.variant) {
    case Variant::seed:
      // Report eqs. 57-62 as written: m2 at the platform and at the elbow, and the arm
      // gravity with the report's sign (it lifts the arms).
      return {m.mp + 3.0 * m.m2, m.I1 + m.m2 * L1sq + m.Jr, m.mp + 3.0 * m.m2, -(m.m1 / 2.0 + m.m2), 0.0};
    case Variant::lumped:
      return {m.mp + 3.0 * (1.0 - m.alpha) * m.m2, m.I1 + m.alpha * m.m2 * L1sq + m.Jr,
              m.mp + 3.0 * (1.0 - m.alpha) * m.m2, m.m1 / 2.0 + m.alpha * m.m2, 0.0};
    case Variant::rod:
      return {m.mp + m.m2, m.I1 + m.m2 * L1sq / 3.0 + m.Jr, m.mp + 1.5 * m.m2, (m.m1 + m.m2) / 2.0,
              m.m2 / 6.0};
  }
  return {};
}

}  // namespace

bool has_mass_coupling(const Model& model) { return model.variant == Variant::rod; }

Mat6 mass_matrix(const Model& model, const Vec6& q) {
  const VariantConstants k = constants(model);
  Mat6 M = Mat6::Zero();
  for (int j = 0; j < 3; ++j) {
    M(kPlatform + j, kPlatform + j) = k.platform_mass;
    M(kArms + j, kArms + j) = k.arm_inertia;
  }
  if (k.coupling != 0.0) {
    for (int i = 0; i < kNumChains; ++i) {
      const Vec3 c = k.coupling * chain_point(model, q, i).e;
      M.block<3, 1>(kPlatform, kArms + i) = c;
      M.block<1, 3>(kArms + i, kPlatform) = c.transpose();
    }
  }
  return M;
}

Vec6 passive_force(const Model& model, const Vec6& q, const Vec6& v) {
  const VariantConstants k = constants(model);
  Vec6 Q = Vec6::Zero();
  Q.segment<3>(kPlatform) = model.external_force;
  Q[kPlatform + 2] -= k.platform_weight * model.gravity;
  for (int i = 0; i < kNumChains; ++i) {
    Q[kArms + i] = k.arm_weight * model.gravity * model.L1 * std::cos(q[kArms + i]);
    if (k.coupling != 0.0) {
      // rod: d/dt of the coupling term leaves -(m2/6) f_i phi_i'^2 in the platform rows.
      const double rate = v[kArms + i];
      Q.segment<3>(kPlatform) -= k.coupling * chain_point(model, q, i).f * rate * rate;
    }
  }
  return Q;
}

void dynamics_partials(const Model& model, const Vec6& q, const Vec6& v, const Vec6& a,
                       DynamicsPartials& out) {
  const VariantConstants k = constants(model);
  out.mass_times_accel_dq.setZero();
  out.passive_dq.setZero();
  out.passive_dv.setZero();
  for (int i = 0; i < kNumChains; ++i) {
    const int col = kArms + i;
    out.passive_dq(col, col) = -k.arm_weight * model.gravity * model.L1 * std::sin(q[col]);
    if (k.coupling == 0.0) continue;
    const ChainPoint cp = chain_point(model, q, i);
    const double rate = v[col];
    // d(M a)/dphi_i: the coupling vector c e_i changes with phi_i as c f_i.
    out.mass_times_accel_dq.block<3, 1>(kPlatform, col) = k.coupling * cp.f * a[col];
    out.mass_times_accel_dq(col, col) = k.coupling * cp.f.dot(a.segment<3>(kPlatform));
    // -(c f_i rate^2): df/dphi = -e.
    out.passive_dq.block<3, 1>(kPlatform, col) = k.coupling * cp.e * rate * rate;
    out.passive_dv.block<3, 1>(kPlatform, col) = -2.0 * k.coupling * cp.f * rate;
  }
}

double kinetic_energy(const Model& model, const Vec6& q, const Vec6& v) {
  return 0.5 * v.dot(mass_matrix(model, q) * v);
}

double potential_energy(const Model& model, const Vec6& q) {
  const VariantConstants k = constants(model);
  double V = k.platform_weight * model.gravity * q[kPlatform + 2];
  for (int i = 0; i < kNumChains; ++i)
    V -= k.arm_weight * model.gravity * model.L1 * std::sin(q[kArms + i]);
  return V;
}

}  // namespace deltasim
