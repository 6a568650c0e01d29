#pragma once
// From the platform's motion (p, p', p'') to the joint space: motor angles by inverse
// kinematics, rates from G v = 0, accelerations from G a + (dG/dt) v = 0, and the tangent map
// dphi/dp. Written for any scalar type (the minimal formulation differentiates through it).
#include <Eigen/Core>

#include "deltasim/model/model_terms.hpp"

namespace deltasim {

template <typename S>
struct LiftedState {
  Vec6T<S> q, v, a;                ///< joint-space position, velocity, acceleration
  Eigen::Matrix<S, 3, 3> dphi_dp;  ///< row i: dphi_i/dp = -G_p,i / G_phi,i
};

/// False if some chain cannot reach p.
template <typename S>
bool lift_platform_motion(const Model& model, const Vec3T<S>& p, const Vec3T<S>& pv, const Vec3T<S>& ap,
                          LiftedState<S>& out) {
  out.q.template head<3>() = p;
  out.v.template head<3>() = pv;
  out.a.template head<3>() = ap;
  for (int i = 0; i < kNumChains; ++i) {
    S phi;
    if (!chain_inverse_kinematics_t<S>(model, p, i, phi)) return false;
    const ChainPointT<S> cp = chain_point_t<S>(model, p, phi, i);
    const S g_phi = -2.0 * cp.d.dot(cp.e);  // G(i, phi_i)
    out.dphi_dp.row(i) = (-2.0 / g_phi) * cp.d.transpose();
    const S rate = out.dphi_dp.row(i).dot(pv);  // from G v = 0
    const Vec3T<S> w = pv - cp.e * rate;
    const S bias = 2.0 * w.squaredNorm() - 2.0 * cp.d.dot(cp.f) * rate * rate;
    out.q[kArms + i] = phi;
    out.v[kArms + i] = rate;
    out.a[kArms + i] = (2.0 * cp.d.dot(ap) + bias) / -g_phi;  // from G a + (dG/dt) v = 0
  }
  return true;
}

}  // namespace deltasim
