#include "deltasim/formulation/residual_blocks.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "deltasim/formulation/initial_state.hpp"
#include "deltasim/model/dynamics.hpp"
#include "deltasim/model/kinematics.hpp"

namespace deltasim {

Vec6 dynamics_block(const Model& model, const ActuatorView& input, double t, const Vec6& q, const Vec6& v,
                    const Vec6& a, const Vec3& lambda, const double* x, const ChainPoints& chains) {
  Vec6 r = mass_matrix(model, q) * a - passive_force(model, q, v);
  for (int i = 0; i < kNumChains; ++i) {
    const ChainPoint& cp = chains[i];
    r.segment<3>(kPlatform) -= 2.0 * lambda[i] * cp.d;                                    // G_p^T lambda
    r[kArms + i] -= input.motor(i, t, q, v, x).value - 2.0 * lambda[i] * cp.d.dot(cp.e);  // tau + G_phi lambda
  }
  return r;
}

void add_constraint_force_dq(const Model& model, const Vec6& q, const Vec3& w, Eigen::MatrixXd& J, int row, int col_q) {
  // G^T w: platform rows sum_i 2 w_i d_i, arm row i -2 w_i d_i.e_i.
  for (int i = 0; i < kNumChains; ++i) {
    const ChainPoint cp = chain_point(model, q, i);
    const int arm = kArms + i;
    for (int k = 0; k < 3; ++k) J(row + kPlatform + k, col_q + kPlatform + k) -= 2.0 * w[i];
    J.block<3, 1>(row + kPlatform, col_q + arm) += 2.0 * w[i] * cp.e;
    J.block<1, 3>(row + arm, col_q + kPlatform) += 2.0 * w[i] * cp.e.transpose();
    J(row + arm, col_q + arm) -= 2.0 * w[i] * (cp.e.squaredNorm() - cp.d.dot(cp.f));
  }
}

void add_dynamics_jacobian(const Model& model, const ActuatorView& input, double t, const Vec6& q, const Vec6& v,
                           const Vec6& a, const Vec3& lambda, const double* x, double cj, Eigen::MatrixXd& J, int row,
                           BlockColumns c) {
  DynamicsPartials partials;
  dynamics_partials(model, q, v, a, partials);
  J.block<6, 6>(row, c.q) += partials.mass_times_accel_dq - partials.passive_dq;
  J.block<6, 6>(row, c.v) += cj * mass_matrix(model, q) - partials.passive_dv;
  add_constraint_force_dq(model, q, lambda, J, row, c.q);
  for (int i = 0; i < kNumChains; ++i) {
    const ChainPoint cp = chain_point(model, q, i);
    const int arm = kArms + i;
    const MotorTorque tau = input.motor(i, t, q, v, x);
    J(row + arm, c.q + arm) -= tau.d_angle;
    J(row + arm, c.v + arm) -= tau.d_rate;
    if (tau.state >= 0) J(row + arm, c.x + tau.state) -= tau.d_state;
    J.block<3, 1>(row + kPlatform, c.multiplier + i) -= 2.0 * cp.d;
    J(row + arm, c.multiplier + i) += 2.0 * cp.d.dot(cp.e);
  }
}

void add_velocity_constraint_jacobian(const Model& model, const Vec6& q, const Vec6& v, Eigen::MatrixXd& J, int row,
                                      BlockColumns c, double scale) {
  // (G v)_i = 2 d_i . w_i with w_i = p' - e_i phi_i'.
  for (int i = 0; i < kNumChains; ++i) {
    const ChainPoint cp = chain_point(model, q, i);
    const int arm = kArms + i;
    const double rate = v[arm];
    const Vec3 w = v.segment<3>(kPlatform) - cp.e * rate;
    J.block<1, 3>(row + i, c.q + kPlatform) += scale * 2.0 * w.transpose();
    J(row + i, c.q + arm) += scale * (-2.0 * cp.e.dot(w) - 2.0 * cp.d.dot(cp.f) * rate);
    J.block<1, 3>(row + i, c.v + kPlatform) += scale * 2.0 * cp.d.transpose();
    J(row + i, c.v + arm) += scale * (-2.0 * cp.d.dot(cp.e));
  }
}

Vec3 acceleration_block(const Model& model, const Vec6& v, const Vec6& a, double alpha, double beta,
                        const ChainPoints& chains) {
  Vec3 r;
  for (int i = 0; i < kNumChains; ++i) {
    const ChainPoint& cp = chains[i];
    const int arm = kArms + i;
    const double rate = v[arm];
    const Vec3 w = v.segment<3>(kPlatform) - cp.e * rate;
    const double g = cp.d.squaredNorm() - model.chains[i].L2 * model.chains[i].L2;
    const double gv = 2.0 * cp.d.dot(w);
    r[i] = 2.0 * cp.d.dot(a.segment<3>(kPlatform) - cp.e * a[arm]) + 2.0 * w.squaredNorm() -
           2.0 * cp.d.dot(cp.f) * rate * rate + 2.0 * alpha * gv + beta * beta * g;
  }
  return r;
}

void add_acceleration_jacobian(const Model& model, const Vec6& q, const Vec6& v, const Vec6& a, double alpha,
                               double beta, double cj, Eigen::MatrixXd& J, int row, BlockColumns c) {
  for (int i = 0; i < kNumChains; ++i) {
    const ChainPoint cp = chain_point(model, q, i);
    const int arm = kArms + i, r = row + i;
    const double rate = v[arm];
    const double de = cp.d.dot(cp.e), df = cp.d.dot(cp.f), ee = cp.e.squaredNorm();
    const Vec3 ap = a.segment<3>(kPlatform);
    const Vec3 w = v.segment<3>(kPlatform) - cp.e * rate;
    // g_i'' = 2 d.(a_p - e a_phi) + 2 |w|^2 - 2 (d.f) phi'^2
    J.block<1, 3>(r, c.q + kPlatform) += (2.0 * (ap - cp.e * a[arm]) - 2.0 * cp.f * rate * rate).transpose();
    J(r, c.q + arm) += -2.0 * cp.e.dot(ap) + 2.0 * (ee - df) * a[arm] - 4.0 * w.dot(cp.f) * rate +
                       2.0 * (cp.e.dot(cp.f) + de) * rate * rate;
    J.block<1, 3>(r, c.v + kPlatform) += (4.0 * w + 2.0 * cj * cp.d).transpose();
    J(r, c.v + arm) += -4.0 * w.dot(cp.e) - 4.0 * df * rate - 2.0 * cj * de;
    // Baumgarte terms: beta^2 g (dg/dq = G) and 2 alpha G v.
    if (beta != 0.0) {
      J.block<1, 3>(r, c.q + kPlatform) += beta * beta * 2.0 * cp.d.transpose();
      J(r, c.q + arm) += beta * beta * (-2.0 * de);
    }
  }
  if (alpha != 0.0) add_velocity_constraint_jacobian(model, q, v, J, row, c, 2.0 * alpha);
}

double input_power(const Model& model, const ActuatorView& input, double t, const Vec6& q, const Vec6& v,
                   const double* x) {
  return input.torques(t, q, v, x).dot(v.segment<3>(kArms)) + model.external_force.dot(v.segment<3>(kPlatform));
}

MechanicalState joint_state(const ActuatorView& input, double t, const Vec6& q, const Vec6& v, const Vec3& lambda,
                            const double* x) {
  return {q, v, lambda, input.torques(t, q, v, x)};
}

InitialValues joint_initial_values(const Formulation& f, const Model& model, const ActuatorView& input,
                                   const MechanicalPose& pose, double t0) {
  const int x_offset = f.actuator_offset();
  InitialValues iv;
  iv.y = Eigen::VectorXd::Zero(f.size());
  iv.yp = Eigen::VectorXd::Zero(f.size());
  const double* x = nullptr;
  if (input.state_count() > 0) {
    input.initial_states(t0, pose.q, pose.v, iv.y.data() + x_offset, iv.yp.data() + x_offset);
    x = iv.y.data() + x_offset;
  }
  const Vec3 tau = input.torques(t0, pose.q, pose.v, x);
  const AccelerationSolution acc = solve_accelerations(model, pose.q, pose.v, tau);
  iv.y.segment<6>(0) = pose.q;
  iv.y.segment<6>(6) = pose.v;
  iv.y.segment<3>(12) = acc.lambda;
  iv.yp.segment<6>(0) = pose.v;
  iv.yp.segment<6>(6) = acc.a;
  check_initial_values(f, model, pose, tau, t0, iv);
  return iv;
}

void joint_restart_values(const Formulation& f, const Model& model, const ActuatorView& input, double t,
                          Eigen::VectorXd& y, Eigen::VectorXd& yp, double alpha, double beta) {
  const int x_offset = f.actuator_offset(), states = f.size() - x_offset;
  const double* x = states > 0 ? y.data() + x_offset : nullptr;
  const Vec6 q = y.segment<6>(0), v = y.segment<6>(6);
  const Vec3 tau = input.torques(t, q, v, x);
  const Vec3 stabilisation = 2 * alpha * (constraint_jacobian(model, q) * v) + beta * beta * constraint(model, q);
  const AccelerationSolution acc = solve_accelerations(model, q, v, tau, stabilisation);
  y.segment(12, x_offset - 12).setZero();
  y.segment<3>(12) = acc.lambda;
  yp.head(x_offset).setZero();
  yp.segment<6>(0) = v;
  yp.segment<6>(6) = acc.a;
  if (states > 0) {
    // The actuator rows are x' - f(t, q, v, x): their residual at the old x' gives x' = f.
    Eigen::VectorXd r = Eigen::VectorXd::Zero(f.size());
    if (!f.residual(t, y.data(), yp.data(), r.data()))
      throw std::runtime_error(fmt::format("the state at t = {:.9g} s cannot be evaluated after the model changed", t));
    yp.tail(states) -= r.tail(states);
  }
}

}  // namespace deltasim
