#include "deltasim/model/dynamics.hpp"

#include <cmath>

#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/model_terms.hpp"

namespace deltasim {
bool has_mass_coupling(const Model& model) { return model.variant == Variant::rod; }

Mat6 mass_matrix(const Model& model, const Vec6& q) { return mass_matrix_t<double>(model, q); }

Vec6 passive_force(const Model& model, const Vec6& q, const Vec6& v) { return passive_force_t<double>(model, q, v); }

void dynamics_partials(const Model& model, const Vec6& q, const Vec6& v, const Vec6& a, DynamicsPartials& out) {
  const VariantConstants k = variant_constants(model);
  out.mass_times_accel_dq.setZero();
  out.passive_dq.setZero();
  out.passive_dv.setZero();
  for (int i = 0; i < kNumChains; ++i) {
    const int col = kArms + i;
    out.passive_dq(col, col) = -k.arm_weight[i] * model.gravity * model.chains[i].L1 * std::sin(q[col]);
    if (k.coupling[i] == 0.0) continue;
    const ChainPoint cp = chain_point(model, q, i);
    const double rate = v[col];
    // d(M a)/dphi_i: the coupling vector c e_i changes with phi_i as c f_i.
    const double c = k.coupling[i];
    out.mass_times_accel_dq.block<3, 1>(kPlatform, col) = c * cp.f * a[col];
    out.mass_times_accel_dq(col, col) = c * cp.f.dot(a.segment<3>(kPlatform));
    // -(c f_i rate^2): df/dphi = -e.
    out.passive_dq.block<3, 1>(kPlatform, col) = c * cp.e * rate * rate;
    out.passive_dv.block<3, 1>(kPlatform, col) = -2.0 * c * cp.f * rate;
  }
}

double kinetic_energy(const Model& model, const Vec6& q, const Vec6& v) {
  return 0.5 * v.dot(mass_matrix(model, q) * v);
}

double potential_energy(const Model& model, const Vec6& q) {
  const VariantConstants k = variant_constants(model);
  double V = k.platform_weight * model.gravity * q[kPlatform + 2];
  for (int i = 0; i < kNumChains; ++i)
    V -= k.arm_weight[i] * model.gravity * model.chains[i].L1 * std::sin(q[kArms + i]);
  return V;
}

}  // namespace deltasim
