#include "deltasim/model/inverse_dynamics.hpp"

#include <Eigen/LU>

#include "deltasim/model/dynamics.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/task_space.hpp"

namespace deltasim {

std::optional<InverseDynamicsPoint> inverse_dynamics(const Model& model, const PathPoint& path) {
  LiftedState<double> s;
  if (!lift_platform_motion<double>(model, path.p, path.v, path.a, s)) return std::nullopt;
  InverseDynamicsPoint out;
  out.q = s.q;
  out.v = s.v;
  out.a = s.a;
  const Vec6 inertial = mass_matrix(model, s.q) * s.a - passive_force(model, s.q, s.v);  // = S tau + G^T lambda
  const Mat36 G = constraint_jacobian(model, s.q);
  out.lambda = G.leftCols<3>().transpose().partialPivLu().solve(inertial.head<3>());
  out.tau = inertial.tail<3>() - G.rightCols<3>().transpose() * out.lambda;
  return out;
}

}  // namespace deltasim
