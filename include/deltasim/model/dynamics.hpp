#pragma once
// Equations of motion M(q) q'' = Q(q, q') + S tau + G(q)^T lambda for each model variant
// (MODEL.md; the report's sign convention: the constraint force is on the force side with +).
// S = [0; I3] puts the motor torques on the arm rows.
#include "deltasim/model/model.hpp"

namespace deltasim {

/// M(q) (6x6). Constant for `seed` and `lumped`; `rod` couples p and phi_i through dB_i/dphi_i.
Mat6 mass_matrix(const Model& model, const Vec6& q);

/// Q(q, v) (6): gravity, the external platform force and velocity terms; no torques, no constraints.
Vec6 passive_force(const Model& model, const Vec6& q, const Vec6& v);

/// Partial derivatives of the dynamics rows, for the analytic Jacobian.
struct DynamicsPartials {
  Mat6 mass_times_accel_dq;  ///< d(M(q) a)/dq
  Mat6 passive_dq;           ///< dQ/dq
  Mat6 passive_dv;           ///< dQ/dv
};
void dynamics_partials(const Model& model, const Vec6& q, const Vec6& v, const Vec6& a, DynamicsPartials& out);

/// True when M(q) has p-phi coupling (its sparsity then has off-diagonal blocks).
bool has_mass_coupling(const Model& model);

/// Kinetic energy 1/2 v^T M(q) v [J].
double kinetic_energy(const Model& model, const Vec6& q, const Vec6& v);

/// Potential energy of gravity with V = 0 at Z = 0 and phi = 0 [J], consistent with Q.
double potential_energy(const Model& model, const Vec6& q);

}  // namespace deltasim
