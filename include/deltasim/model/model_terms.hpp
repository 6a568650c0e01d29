#pragma once
// The model's core expressions written once for any scalar type: double for simulation, Eigen's
// AutoDiff scalars where a formulation differentiates through them (the `minimal` formulation).
// The double-valued API in kinematics.hpp and dynamics.hpp is built on these.
#include <cmath>

#include <Eigen/Core>

#include "deltasim/model/model.hpp"

namespace deltasim {

template <typename S>
using Vec3T = Eigen::Matrix<S, 3, 1>;
template <typename S>
using Vec6T = Eigen::Matrix<S, 6, 1>;
template <typename S>
using Mat6T = Eigen::Matrix<S, 6, 6>;

/// Chain i at platform position p and motor angle phi.
template <typename S>
struct ChainPointT {
  Vec3T<S> elbow;  ///< B_i (report eq. 5) [m]
  Vec3T<S> d;      ///< p - B_i: the forearm vector [m]
  Vec3T<S> e;      ///< dB_i/dphi_i [m/rad]
  Vec3T<S> f;      ///< d2B_i/dphi_i^2 [m/rad^2] (d3B/dphi3 = -e)
};

template <typename S>
ChainPointT<S> chain_point_t(const Model& model, const Vec3T<S>& p, const S& phi, int i) {
  using std::cos;
  using std::sin;
  const S c = cos(phi), s = sin(phi);
  const Chain& chain = model.chains[i];
  const double ct = chain.cos_theta, st = chain.sin_theta, L1 = chain.L1;
  const S radial = chain.r + L1 * c;
  ChainPointT<S> cp;
  cp.elbow << radial * ct, radial * st, -L1 * s;
  cp.d = p - cp.elbow;
  cp.e << -L1 * s * ct, -L1 * s * st, -L1 * c;
  cp.f << -L1 * c * ct, -L1 * c * st, L1 * s;
  return cp;
}

/// The value of a scalar (double or AutoDiff), for branch decisions.
inline double value_of(double x) { return x; }
template <typename S>
double value_of(const S& x) {
  return x.value();
}

/// Inverse kinematics of chain i: the motor angle that puts the forearm end at p, elbow-out
/// branch (elbow radially outermost), in (-pi, pi]. False if the chain cannot reach p.
template <typename S>
bool chain_inverse_kinematics_t(const Model& model, const Vec3T<S>& p, int i, S& phi) {
  using std::acos;
  using std::atan2;
  using std::sqrt;
  // In the chain's vertical plane: x radial from the shoulder, y tangential, z up.
  const Chain& chain = model.chains[i];
  const double ct = chain.cos_theta, st = chain.sin_theta, L1 = chain.L1, L2 = chain.L2;
  const S x = p.x() * ct + p.y() * st - chain.r;
  const S y = -p.x() * st + p.y() * ct;
  const S z = p.z();
  // |p - B|^2 = L2^2  <=>  x cos(phi) - z sin(phi) = K  <=>  R cos(phi + beta) = K.
  const S K = (x * x + y * y + z * z + L1 * L1 - L2 * L2) / (2.0 * L1);
  const S R2 = x * x + z * z;
  if (!(value_of(R2) > 0.0) || value_of(K) * value_of(K) > value_of(R2)) return false;
  const S R = sqrt(R2);
  const S beta = atan2(z, x);
  const S gamma = acos(K / R);
  // Of -beta +- gamma, the root with the larger cos(phi) has the larger radial reach:
  // cos(-beta + gamma) - cos(-beta - gamma) = 2 sin(beta) sin(gamma), and sin(gamma) >= 0, so
  // the sign of sin(beta), that of z, picks it (at z = 0 the two reach equally far).
  if (value_of(z) >= 0.0)
    phi = -beta + gamma;
  else
    phi = -beta - gamma;
  // Into (-pi, pi]: phi lies in [-2 pi, 2 pi], where one shift by 2 pi (exact) does it.
  const double pi = 3.14159265358979323846;
  if (value_of(phi) > pi)
    phi -= 2.0 * pi;
  else if (value_of(phi) <= -pi)
    phi += 2.0 * pi;
  return true;
}

/// The constant parts of each variant: platform mass, each arm's inertia (without the drives'
/// Jr), gravity weights on Zp and on each arm (Q_phi_i = arm_weight_i g L1_i cos phi_i), and the
/// p-phi coupling M(p, phi_i) = coupling_i e_i.
struct VariantConstants {
  double platform_mass;               ///< diagonal of the p block [kg]
  double platform_weight;             ///< mass whose weight acts on Zp [kg]
  std::array<double, 3> arm_inertia;  ///< diagonal of the phi block less Jr [kg m^2]
  std::array<double, 3> arm_weight;   ///< signed mass whose weight acts on arm i at L1_i [kg]
  std::array<double, 3> coupling;     ///< [kg]
};

inline VariantConstants variant_constants(const Model& m) {
  // The platform's share of the three forearms. With equal forearms it is the symmetric robot's
  // closed form (3 (1 - alpha) m2, ...), evaluated as before, so that its numbers keep their bits.
  const auto& c = m.chains;
  const bool equal = c[0].m2 == c[1].m2 && c[1].m2 == c[2].m2;
  const double m2 = c[0].m2, m2_sum = c[0].m2 + c[1].m2 + c[2].m2;
  VariantConstants k{};
  switch (m.variant) {
    case Variant::seed:
      // Report eqs. 57-62 as written: m2 at the platform and at the elbow, and the arm
      // gravity with the report's sign (it lifts the arms).
      k.platform_mass = k.platform_weight = m.mp + (equal ? 3.0 * m2 : m2_sum);
      for (int i = 0; i < 3; ++i) {
        k.arm_inertia[i] = c[i].I1 + c[i].m2 * (c[i].L1 * c[i].L1);
        k.arm_weight[i] = -(c[i].m1 / 2.0 + c[i].m2);
      }
      break;
    case Variant::lumped:
      k.platform_mass = k.platform_weight = m.mp + (equal ? 3.0 * (1.0 - m.alpha) * m2 : (1.0 - m.alpha) * m2_sum);
      for (int i = 0; i < 3; ++i) {
        k.arm_inertia[i] = c[i].I1 + m.alpha * c[i].m2 * (c[i].L1 * c[i].L1);
        k.arm_weight[i] = c[i].m1 / 2.0 + m.alpha * c[i].m2;
      }
      break;
    case Variant::rod:
      k.platform_mass = m.mp + (equal ? m2 : m2_sum / 3.0);
      k.platform_weight = m.mp + (equal ? 1.5 * m2 : 0.5 * m2_sum);
      for (int i = 0; i < 3; ++i) {
        k.arm_inertia[i] = c[i].I1 + c[i].m2 * (c[i].L1 * c[i].L1) / 3.0;
        k.arm_weight[i] = (c[i].m1 + c[i].m2) / 2.0;
        k.coupling[i] = c[i].m2 / 6.0;
      }
      break;
  }
  return k;
}

/// M(q) (6x6).
template <typename S>
Mat6T<S> mass_matrix_t(const Model& model, const Vec6T<S>& q) {
  const VariantConstants k = variant_constants(model);
  Mat6T<S> M = Mat6T<S>::Zero();
  for (int j = 0; j < 3; ++j) {
    M(kPlatform + j, kPlatform + j) = S(k.platform_mass);
    M(kArms + j, kArms + j) = S(k.arm_inertia[j] + model.Jr[j]);
  }
  const Vec3T<S> p = q.template segment<3>(kPlatform);
  for (int i = 0; i < kNumChains; ++i) {
    if (k.coupling[i] != 0.0) {
      const Vec3T<S> c = k.coupling[i] * chain_point_t<S>(model, p, q[kArms + i], i).e;
      M.template block<3, 1>(kPlatform, kArms + i) = c;
      M.template block<1, 3>(kArms + i, kPlatform) = c.transpose();
    }
  }
  return M;
}

/// Q(q, v) (6): gravity, external force, velocity terms; no torques, no constraint forces.
template <typename S>
Vec6T<S> passive_force_t(const Model& model, const Vec6T<S>& q, const Vec6T<S>& v) {
  using std::cos;
  const VariantConstants k = variant_constants(model);
  Vec6T<S> Q = Vec6T<S>::Zero();
  for (int j = 0; j < 3; ++j) Q[kPlatform + j] = S(model.external_force[j]);
  Q[kPlatform + 2] -= k.platform_weight * model.gravity;
  const Vec3T<S> p = q.template segment<3>(kPlatform);
  for (int i = 0; i < kNumChains; ++i) {
    Q[kArms + i] = k.arm_weight[i] * model.gravity * model.chains[i].L1 * cos(q[kArms + i]);
    if (k.coupling[i] != 0.0) {
      // rod: d/dt of the coupling term leaves -(m2/6) f_i phi_i'^2 in the platform rows.
      const S rate = v[kArms + i];
      Q.template segment<3>(kPlatform) -= k.coupling[i] * chain_point_t<S>(model, p, q[kArms + i], i).f * (rate * rate);
    }
  }
  return Q;
}

}  // namespace deltasim
