#include "deltasim/formulation/minimal.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/LU>
#include <unsupported/Eigen/AutoDiff>

#include "deltasim/formulation/initial_state.hpp"
#include "deltasim/formulation/residual_blocks.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/model_terms.hpp"
#include "deltasim/model/task_space.hpp"

namespace deltasim {
namespace {

using L = MinimalLayout;
using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, 6, 1>>;

template <typename S>
using Lifted = LiftedState<S>;

template <typename S>
bool lift(const Model& model, const Vec3T<S>& p, const Vec3T<S>& pv, const Vec3T<S>& ap, Lifted<S>& out) {
  return lift_platform_motion<S>(model, p, pv, ap, out);
}

/// Torques as the affine functions of (phi, phi') they are, so they carry derivatives too.
template <typename S>
Vec3T<S> torques(const Actuator& input, double t, const Vec6T<S>& q, const Vec6T<S>& v) {
  Vec6 qd, vd;
  for (int j = 0; j < 6; ++j) qd[j] = value_of(q[j]), vd[j] = value_of(v[j]);
  Vec3T<S> tau;
  for (int i = 0; i < kNumChains; ++i) {
    const MotorTorque m = input.motor(i, t, qd, vd, nullptr);
    tau[i] = m.value + m.d_angle * (q[kArms + i] - qd[kArms + i]) + m.d_rate * (v[kArms + i] - vd[kArms + i]);
  }
  return tau;
}

/// M q'' - Q - S tau at the lifted state (6): lambda times G^T when the dynamics hold.
template <typename S>
Vec6T<S> joint_residual(const Model& model, const Actuator& input, double t, const Lifted<S>& s) {
  Vec6T<S> r = mass_matrix_t<S>(model, s.q) * s.a - passive_force_t<S>(model, s.q, s.v);
  r.template tail<3>() -= torques<S>(input, t, s.q, s.v);
  return r;
}

template <typename S>
bool minimal_residual(const Model& model, const Actuator& input, double t, const Vec6T<S>& y, const Vec6T<S>& yp,
                      Vec6T<S>& r) {
  Lifted<S> s;
  if (!lift<S>(model, y.template head<3>(), y.template tail<3>(), yp.template tail<3>(), s)) return false;
  const Vec6T<S> joint = joint_residual<S>(model, input, t, s);
  r.template head<3>() = yp.template head<3>() - y.template tail<3>();
  r.template tail<3>() = joint.template head<3>() + s.dphi_dp.transpose() * joint.template tail<3>();  // T^T (...)
  return true;
}

}  // namespace

MinimalFormulation::MinimalFormulation(const Model& model, const Actuator& input, const SolverConfig& solver)
    : model_(model), input_(input), solver_(solver) {
  if (input.state_count() > 0)
    throw std::invalid_argument("solver.formulation = minimal does not carry drive states: use index1, baumgarte, "
                                "projection or ggl with drives");
  pattern_ = probe_generic_pattern(*this, model, [](const GenericSample& s, Eigen::VectorXd& y, Eigen::VectorXd& yp) {
    y << s.q.head<3>(), s.v.head<3>();
    yp << s.v.head<3>(), s.a.head<3>();
  });
}

Eigen::VectorXd MinimalFormulation::absolute_tolerances() const {
  Eigen::VectorXd a(L::size);
  a.head<3>().setConstant(solver_.position_atol());
  a.tail<3>().setConstant(solver_.velocity_atol());
  return a;
}

std::string MinimalFormulation::component_name(int k) const {
  static constexpr const char* names[L::size] = {"p.Xp", "p.Yp", "p.Zp", "v.Xp", "v.Yp", "v.Zp"};
  return names[k];
}

bool MinimalFormulation::residual(double t, const double* y, const double* yp, double* r) const {
  Vec6 out;
  if (!minimal_residual<double>(model_, input_, t, Eigen::Map<const Vec6>(y), Eigen::Map<const Vec6>(yp), out))
    return false;
  Eigen::Map<Vec6> result(r);
  result = out;
  return out.allFinite();
}

void MinimalFormulation::jacobian(double t, const double* y, const double* yp, double cj, Eigen::MatrixXd& J) const {
  // One forward-mode pass: direction k perturbs y_k by 1 and y'_k by cj.
  Vec6T<AD> ya, ypa, r;
  for (int k = 0; k < L::size; ++k) {
    ya[k] = AD(y[k], Eigen::Matrix<double, 6, 1>::Unit(k));
    ypa[k] = AD(yp[k], cj * Eigen::Matrix<double, 6, 1>::Unit(k));
  }
  J.setZero();
  if (!minimal_residual<AD>(model_, input_, t, ya, ypa, r)) {
    J.setConstant(NAN);  // the integrator treats a non-finite Jacobian as a recoverable failure
    return;
  }
  for (int j = 0; j < L::size; ++j) J.row(j) = r[j].derivatives().transpose();
}

InitialValues MinimalFormulation::initial_values(const MechanicalPose& pose, double t0) const {
  const Vec3 tau = input_.torques(t0, pose.q, pose.v, nullptr);
  const AccelerationSolution acc = solve_accelerations(model_, pose.q, pose.v, tau);
  InitialValues iv;
  iv.y = Eigen::VectorXd(L::size);
  iv.yp = Eigen::VectorXd(L::size);
  iv.y << pose.q.head<3>(), pose.v.head<3>();
  iv.yp << pose.v.head<3>(), acc.a.head<3>();
  check_initial_values(*this, model_, pose, tau, t0, iv);
  return iv;
}

double MinimalFormulation::input_power(double t, const double* y) const {
  const MechanicalState s = mechanical_state(t, y, nullptr);
  return deltasim::input_power(model_, input_, t, s.q, s.v, nullptr);
}

MechanicalState MinimalFormulation::mechanical_state(double t, const double* y, const double* yp) const {
  const Eigen::Map<const Vec3> p(y + L::p), pv(y + L::pdot);
  const Vec3 ap = yp ? Vec3(Eigen::Map<const Vec3>(yp + L::pdot)) : Vec3::Zero();
  Lifted<double> s;
  MechanicalState out;
  if (!lift<double>(model_, Vec3(p), Vec3(pv), ap, s)) {
    out.q.setConstant(NAN);
    out.v.setConstant(NAN);
    out.lambda.setConstant(NAN);
    out.tau.setConstant(NAN);
    return out;
  }
  out.q = s.q;
  out.v = s.v;
  out.tau = input_.torques(t, s.q, s.v, nullptr);
  out.lambda.setConstant(NAN);
  if (yp) {
    // G^T lambda = M q'' - Q - S tau; its platform rows give lambda.
    const Vec6 joint = joint_residual<double>(model_, input_, t, s);
    out.lambda = constraint_jacobian(model_, s.q).leftCols<3>().transpose().partialPivLu().solve(joint.head<3>());
  }
  return out;
}

}  // namespace deltasim
