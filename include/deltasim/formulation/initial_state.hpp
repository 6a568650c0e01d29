#pragma once
// Consistent initial values: q on g = 0, v on G v = 0, then v' and lambda from the index-1 system.
#include <Eigen/Core>

#include "deltasim/config/case_config.hpp"
#include "deltasim/formulation/formulation.hpp"
#include "deltasim/model/torque_input.hpp"

namespace deltasim {

struct MechanicalPose {
  Vec6 q;  ///< on g(q) = 0
  Vec6 v;  ///< on G(q) v = 0
};

/// Pose from the case's initial angles or platform position (FK or IK), velocity from the given
/// platform velocity or motor rates. Throws std::invalid_argument naming what is wrong.
MechanicalPose resolve_initial_pose(const Model& model, const InitialConfig& initial);

/// Accelerations a = q'' and multipliers lambda from [M -G^T; G 0] [a; lambda] = [Q + S tau; -(dG/dt) v].
struct AccelerationSolution {
  Vec6 a;
  Vec3 lambda;
};
AccelerationSolution solve_accelerations(const Model& model, const Vec6& q, const Vec6& v, const Vec3& tau);

struct InitialValues {
  Eigen::VectorXd y, yp;
  double residual_norm = 0;  ///< max |F(t0, y, y')| after the solve, checked against a bound
};

/// Index-1 initial values at t0. Throws std::runtime_error if they are not consistent.
InitialValues index1_initial_values(const Model& model, const Formulation& formulation,
                                    const TorqueInput& input, const MechanicalPose& pose, double t0);

}  // namespace deltasim
