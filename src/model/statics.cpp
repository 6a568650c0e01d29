#include "deltasim/model/statics.hpp"

#include <stdexcept>

#include <Eigen/LU>

#include "deltasim/model/dynamics.hpp"
#include "deltasim/model/kinematics.hpp"

namespace deltasim {

StaticEquilibrium static_equilibrium(const Model& model, const Vec6& q) {
  const Vec6 Q = passive_force(model, q, Vec6::Zero());
  const Mat36 G = constraint_jacobian(model, q);
  // Platform rows carry no torque: G_p^T lambda = -Q_p.
  const Eigen::PartialPivLU<Mat3> lu(G.leftCols<3>().transpose());
  if (!(std::abs(lu.determinant()) > 0.0))
    throw std::domain_error("static equilibrium: the pose is at a parallel singularity");
  StaticEquilibrium s;
  s.multiplier = lu.solve(-Q.segment<3>(kPlatform));
  // Arm rows: tau_i = -Q_phi_i - G(i, phi_i) lambda_i.
  for (int i = 0; i < kNumChains; ++i) s.torque[i] = -Q[kArms + i] - G(i, kArms + i) * s.multiplier[i];
  return s;
}

}  // namespace deltasim
