#pragma once
// Row blocks shared by the formulations, each with its analytic derivatives:
//   dynamics              M(q) a - Q(q, v) - S tau - G^T lambda          (6)
//   position constraint   g(q)                                           (3)
//   velocity constraint   G(q) v                                         (3)
//   acceleration level    G a + (dG/dt) v + 2 alpha G v + beta^2 g       (3; Baumgarte, alpha = beta = 0: index 1)
// The Jacobian writers add into J at the given row and column offsets.
#include <Eigen/Core>

#include "deltasim/formulation/formulation.hpp"
#include "deltasim/model/actuator.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/model.hpp"

namespace deltasim {

/// Where a block's unknowns sit in y: column offsets of q, v, the multiplier and the actuator states.
struct BlockColumns {
  int q, v, multiplier, x = -1;
};

/// x: the actuator states (nullptr if it has none); chains: chain_points(model, q).
Vec6 dynamics_block(const Model& model, const ActuatorView& input, double t, const Vec6& q, const Vec6& v,
                    const Vec6& a, const Vec3& lambda, const double* x, const ChainPoints& chains);
/// d/dq, d/dv + cj d/da, d/dlambda, d/dx of dynamics_block.
void add_dynamics_jacobian(const Model& model, const ActuatorView& input, double t, const Vec6& q, const Vec6& v,
                           const Vec6& a, const Vec3& lambda, const double* x, double cj, Eigen::MatrixXd& J, int row,
                           BlockColumns c);

/// d(-G(q)^T w)/dq added into J (6 rows) for a fixed multiplier vector w.
void add_constraint_force_dq(const Model& model, const Vec6& q, const Vec3& w, Eigen::MatrixXd& J, int row, int col_q);

/// scale * (d(G v)/dq, d(G v)/dv = G).
void add_velocity_constraint_jacobian(const Model& model, const Vec6& q, const Vec6& v, Eigen::MatrixXd& J, int row,
                                      BlockColumns c, double scale = 1.0);

Vec3 acceleration_block(const Model& model, const Vec6& v, const Vec6& a, double alpha, double beta,
                        const ChainPoints& chains);
void add_acceleration_jacobian(const Model& model, const Vec6& q, const Vec6& v, const Vec6& a, double alpha,
                               double beta, double cj, Eigen::MatrixXd& J, int row, BlockColumns c);

/// Input power tau . phi' + F_p . p' [W].
double input_power(const Model& model, const ActuatorView& input, double t, const Vec6& q, const Vec6& v,
                   const double* x);

/// The state of a formulation that carries q, v and lambda itself.
MechanicalState joint_state(const ActuatorView& input, double t, const Vec6& q, const Vec6& v, const Vec3& lambda,
                            const double* x);

/// Consistent (y, y') of size n for formulations whose y starts with (q, v, lambda) at offsets
/// 0, 6, 12 (index1, baumgarte, projection, ggl) and ends with the actuator states at
/// f.actuator_offset():
/// the actuator's initial states, then the index-1 accelerations and multipliers; everything else zero.
InitialValues joint_initial_values(const Formulation& f, const Model& model, const ActuatorView& input,
                                   const MechanicalPose& pose, double t0);

/// Formulation::restart_values for the same formulations: the multipliers and accelerations
/// from q, v and the actuator states in y with the acceleration row's own stabilisation
/// (Baumgarte's alpha, beta; zero for the others; any further multiplier zero), and the actuator
/// states' rates from their own rows.
void joint_restart_values(const Formulation& f, const Model& model, const ActuatorView& input, double t,
                          Eigen::VectorXd& y, Eigen::VectorXd& yp, double alpha = 0.0, double beta = 0.0);

}  // namespace deltasim
