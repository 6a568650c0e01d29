#include "deltasim/formulation/minimal.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>
#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <unsupported/Eigen/AutoDiff>

#include "deltasim/formulation/initial_state.hpp"
#include "deltasim/formulation/residual_blocks.hpp"
#include "deltasim/model/dynamics.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/model_terms.hpp"
#include "deltasim/model/task_space.hpp"

namespace deltasim {
namespace {

using L = MinimalLayout;
using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, 6, 1>>;
constexpr int kMaxStates = 16;  // GenericSample::extra

template <typename S>
using Lifted = LiftedState<S>;

template <typename S>
bool lift(const Model& model, const Vec3T<S>& p, const Vec3T<S>& pv, const Vec3T<S>& ap, Lifted<S>& out) {
  return lift_platform_motion<S>(model, p, pv, ap, out);
}

/// Torques as the affine functions of (phi, phi') they are, so they carry derivatives too (the
/// actuator states x are held: their partials are added separately).
template <typename S>
Vec3T<S> torques(const ActuatorView& input, double t, const Vec6T<S>& q, const Vec6T<S>& v, const double* x) {
  Vec6 qd, vd;
  for (int j = 0; j < 6; ++j) qd[j] = value_of(q[j]), vd[j] = value_of(v[j]);
  Vec3T<S> tau;
  for (int i = 0; i < kNumChains; ++i) {
    const MotorTorque m = input.motor(i, t, qd, vd, x);
    tau[i] = m.value + m.d_angle * (q[kArms + i] - qd[kArms + i]) + m.d_rate * (v[kArms + i] - vd[kArms + i]);
  }
  return tau;
}

/// M q'' - Q - S tau at the lifted state (6): lambda times G^T when the dynamics hold.
template <typename S>
Vec6T<S> joint_residual(const Model& model, const ActuatorView& input, double t, const Lifted<S>& s, const double* x) {
  Vec6T<S> r = mass_matrix_t<S>(model, s.q) * s.a - passive_force_t<S>(model, s.q, s.v);
  r.template tail<3>() -= torques<S>(input, t, s.q, s.v, x);
  return r;
}

template <typename S>
bool mechanical_residual(const Model& model, const ActuatorView& input, double t, const Vec6T<S>& y, const Vec6T<S>& yp,
                         const double* x, Vec6T<S>& r, Lifted<S>& s) {
  if (!lift<S>(model, y.template head<3>(), y.template tail<3>(), yp.template tail<3>(), s)) return false;
  const Vec6T<S> joint = joint_residual<S>(model, input, t, s, x);
  r.template head<3>() = yp.template head<3>() - y.template tail<3>();
  r.template tail<3>() = joint.template head<3>() + s.dphi_dp.transpose() * joint.template tail<3>();  // T^T (...)
  return true;
}

/// The lift in AutoDiff: direction k perturbs y_k by 1 and y'_k by cj.
bool lift_with_derivatives(const Model& model, const double* y, const double* yp, double cj, Lifted<AD>& s) {
  Vec3T<AD> p, pv, ap;
  for (int k = 0; k < 3; ++k) {
    p[k] = AD(y[L::p + k], Eigen::Matrix<double, 6, 1>::Unit(L::p + k));
    pv[k] = AD(y[L::pdot + k], Eigen::Matrix<double, 6, 1>::Unit(L::pdot + k));
    ap[k] = AD(yp ? yp[L::pdot + k] : 0.0, cj * Eigen::Matrix<double, 6, 1>::Unit(L::pdot + k));
  }
  return lift<AD>(model, p, pv, ap, s);
}

const double* states_of(const ActuatorView& input, const double* y) {
  return input.state_count() > 0 ? y + L::states : nullptr;
}

}  // namespace

MinimalFormulation::MinimalFormulation(const Model& model, const ActuatorView& input, const SolverConfig& solver)
    : model_(model), input_(input), solver_(solver) {
  const int m = input.state_count();
  if (m > kMaxStates) throw std::invalid_argument("solver.formulation = minimal: too many actuator states");
  joint_state_jacobian_ = Eigen::MatrixXd::Zero(m, 12 + m);
  pattern_ = probe_generic_pattern(*this, model, [m](const GenericSample& s, Eigen::VectorXd& y, Eigen::VectorXd& yp) {
    y.head<6>() << s.q.head<3>(), s.v.head<3>();
    yp.head<6>() << s.v.head<3>(), s.a.head<3>();
    for (int k = 0; k < m; ++k) {
      y[L::states + k] = s.extra[static_cast<std::size_t>(k)];
      yp[L::states + k] = s.extra_rate[static_cast<std::size_t>(k)];
    }
  });
}

Eigen::VectorXd MinimalFormulation::absolute_tolerances() const {
  Eigen::VectorXd a(size());
  a.segment<3>(L::p).setConstant(solver_.position_atol());
  a.segment<3>(L::pdot).setConstant(solver_.velocity_atol());
  for (int k = 0; k < input_.state_count(); ++k) a[L::states + k] = input_.state_tolerance(k, solver_.angle_atol());
  return a;
}

std::string MinimalFormulation::component_name(int k) const {
  static constexpr const char* names[L::mechanical_size] = {"p.Xp", "p.Yp", "p.Zp", "v.Xp", "v.Yp", "v.Zp"};
  return k < L::mechanical_size ? names[k] : input_.state_name(k - L::states);
}

bool MinimalFormulation::residual(double t, const double* y, const double* yp, double* r) const {
  const double* x = states_of(input_, y);
  Vec6 out;
  Lifted<double> s;
  if (!mechanical_residual<double>(model_, input_, t, Eigen::Map<const Vec6>(y), Eigen::Map<const Vec6>(yp), x, out, s))
    return false;
  Eigen::Map<Vec6> head(r);
  head = out;
  if (x) input_.state_residual(t, s.q, s.v, x, yp + L::states, r + L::states);
  for (int k = 0, n = size(); k < n; ++k)
    if (!std::isfinite(r[k])) return false;
  return true;
}

void MinimalFormulation::jacobian(double t, const double* y, const double* yp, double cj, Eigen::MatrixXd& J) const {
  // One forward-mode pass over (p, p'): direction k perturbs y_k by 1 and y'_k by cj.
  Vec6T<AD> ya, ypa, r;
  for (int k = 0; k < L::mechanical_size; ++k) {
    ya[k] = AD(y[k], Eigen::Matrix<double, 6, 1>::Unit(k));
    ypa[k] = AD(yp[k], cj * Eigen::Matrix<double, 6, 1>::Unit(k));
  }
  J.setZero();
  const double* x = states_of(input_, y);
  Lifted<AD> s;
  if (!mechanical_residual<AD>(model_, input_, t, ya, ypa, x, r, s)) {
    J.setConstant(NAN);  // the integrator treats a non-finite Jacobian as a recoverable failure
    return;
  }
  for (int j = 0; j < L::mechanical_size; ++j) J.row(j).head<6>() = r[j].derivatives().transpose();
  if (!x) return;
  // The torque of motor i through its actuator state: rows T^T S, i.e. -dphi_i/dp d_state.
  Vec6 q, v;
  for (int j = 0; j < 6; ++j) q[j] = s.q[j].value(), v[j] = s.v[j].value();
  for (int i = 0; i < kNumChains; ++i) {
    const MotorTorque m = input_.motor(i, t, q, v, x);
    if (m.state < 0) continue;
    for (int j = 0; j < 3; ++j) J(L::pdot + j, L::states + m.state) -= s.dphi_dp(i, j).value() * m.d_state;
  }
  add_state_rows(t, y, cj, 1.0, J);
}

void MinimalFormulation::add_state_rows(double t, const double* y, double cj, double sign, Eigen::MatrixXd& J) const {
  const int m = input_.state_count();
  Lifted<AD> s;
  if (!lift_with_derivatives(model_, y, nullptr, 0.0, s)) {
    J.setConstant(NAN);
    return;
  }
  Vec6 q, v;
  Eigen::Matrix<double, 6, 6> dq, dv;  // d(q, v)/d(p, p')
  for (int j = 0; j < 6; ++j) {
    q[j] = s.q[j].value(), v[j] = s.v[j].value();
    dq.row(j) = s.q[j].derivatives().transpose();
    dv.row(j) = s.v[j].derivatives().transpose();
  }
  Eigen::MatrixXd& Jx = joint_state_jacobian_;
  Jx.setZero();
  input_.add_state_jacobian(t, q, v, y + L::states, cj, Jx, 0, {0, 6, 12});
  J.block(L::states, 0, m, 6).noalias() += sign * (Jx.leftCols<6>() * dq + Jx.middleCols<6>(6) * dv);
  J.block(L::states, L::states, m, m) += sign * Jx.rightCols(m);
}

void MinimalFormulation::mark_structure(Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>& s) const {
  const int m = input_.state_count();
  if (m == 0) return;
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> joint =
      Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>::Zero(m, 12 + m);
  input_.mark_state_structure(joint, 0, {0, 6, 12});
  for (int r = 0; r < m; ++r) {
    if (joint.row(r).head(12).any()) s.row(L::states + r).head<6>().setConstant(true);  // q, v depend on all of (p, p')
    for (int c = 0; c < m; ++c) s(L::states + r, L::states + c) = s(L::states + r, L::states + c) || joint(r, 12 + c);
  }
  s.block(L::pdot, L::states, 3, m).setConstant(true);  // the torque through whichever state carries it
}

InitialValues MinimalFormulation::initial_values(const MechanicalPose& pose, double t0) const {
  const int m = input_.state_count();
  InitialValues iv;
  iv.y = Eigen::VectorXd::Zero(size());
  iv.yp = Eigen::VectorXd::Zero(size());
  if (m > 0) input_.initial_states(t0, pose.q, pose.v, iv.y.data() + L::states, iv.yp.data() + L::states);
  const Vec3 tau = input_.torques(t0, pose.q, pose.v, states_of(input_, iv.y.data()));
  const AccelerationSolution acc = solve_accelerations(model_, pose.q, pose.v, tau);
  iv.y.head<6>() << pose.q.head<3>(), pose.v.head<3>();
  iv.yp.head<6>() << pose.v.head<3>(), acc.a.head<3>();
  check_initial_values(*this, model_, pose, tau, t0, iv);
  return iv;
}

void MinimalFormulation::restart_values(double t, Eigen::VectorXd& y, Eigen::VectorXd& yp) const {
  // An ODE: y' = f(t, y) with the new model, y as it was.
  if (!explicit_rhs(t, y.data(), yp.data(), RhsPart::all))
    throw std::runtime_error(fmt::format("the state at t = {:.9g} s cannot be evaluated after the model changed", t));
}

double MinimalFormulation::input_power(double t, const double* y) const {
  const Lifted<double>* s = lift_at_rest(y);
  if (!s) return NAN;
  return deltasim::input_power(model_, input_, t, s->q, s->v, states_of(input_, y));
}

MechanicalState MinimalFormulation::mechanical_state(double t, const double* y, const double* yp) const {
  const Eigen::Map<const Vec3> p(y + L::p), pv(y + L::pdot);
  const double* x = states_of(input_, y);
  Lifted<double> s;
  MechanicalState out;
  const Lifted<double>* at_rest = yp ? nullptr : lift_at_rest(y);
  if (at_rest) {
    s = *at_rest;
  } else if (!yp || !lift<double>(model_, Vec3(p), Vec3(pv), Vec3(Eigen::Map<const Vec3>(yp + L::pdot)), s)) {
    out.q.setConstant(NAN);
    out.v.setConstant(NAN);
    out.lambda.setConstant(NAN);
    out.tau.setConstant(NAN);
    return out;
  }
  out.q = s.q;
  out.v = s.v;
  out.tau = input_.torques(t, s.q, s.v, x);
  out.lambda.setConstant(NAN);
  if (yp) {
    // G^T lambda = M q'' - Q - S tau; its platform rows give lambda.
    const Vec6 joint = joint_residual<double>(model_, input_, t, s, x);
    out.lambda = constraint_jacobian(model_, s.q).leftCols<3>().transpose().partialPivLu().solve(joint.head<3>());
  }
  return out;
}

void MinimalFormulation::roots(double t, const double* y, double* g) const {
  const Lifted<double>* s = lift_at_rest(y);  // the pose alone: the torques are not needed
  if (!s) {
    std::fill(g, g + root_count(), NAN);
    return;
  }
  input_.roots(t, s->q, s->v, states_of(input_, y), g);
}

const LiftedState<double>* MinimalFormulation::lift_at_rest(const double* y) const {
  const Eigen::Map<const Vec6> key(y);
  if (!(key.array() == lift_cache_.key.array()).all()) {
    lift_cache_.key = key;
    lift_cache_.ok = lift<double>(model_, Vec3(key.head<3>()), Vec3(key.tail<3>()), Vec3::Zero(), lift_cache_.state);
  }
  return lift_cache_.ok ? &lift_cache_.state : nullptr;
}

bool MinimalFormulation::explicit_rhs(double t, const double* y, double* ydot, RhsPart part, double* power) const {
  const int m = input_.state_count();
  const double* x = states_of(input_, y);
  Eigen::Map<Eigen::VectorXd> out(ydot, size());
  out.setZero();
  // Actuator laws that do not depend on the pose: the actuator part is f at rest (v = 0), its own
  // stiff dynamics, with no lift (the part an additive method evaluates at every Newton
  // iteration); the mechanics part takes the rest, f(v) - f(0), which is not stiff.
  const bool at_rest_split = part != RhsPart::all && m > 0 && !input_.state_laws_depend_on_pose();
  std::array<double, kMaxStates> zero{}, r{}, r_rest{};
  if (part == RhsPart::actuator && at_rest_split) {
    input_.state_residual(t, Vec6::Zero(), Vec6::Zero(), x, zero.data(), r.data());  // x' - f with x' = 0 is -f
    for (int k = 0; k < m; ++k) out[L::states + k] = -r[static_cast<std::size_t>(k)];
    return out.allFinite();
  }
  // With p'' = 0 the lift gives the velocity-product part c of q'' = T p'' + c.
  const Lifted<double>* lifted = lift_at_rest(y);
  if (!lifted) return false;
  const Lifted<double>& s = *lifted;
  if (part != RhsPart::actuator) {
    Eigen::Matrix<double, 6, 3> T;
    T << Eigen::Matrix3d::Identity(), s.dphi_dp;
    const Mat6 M = mass_matrix(model_, s.q);
    Vec6 bias = M * s.a - passive_force(model_, s.q, s.v);
    const Vec3 tau = input_.torques(t, s.q, s.v, x);
    bias.tail<3>() -= tau;
    if (power) *power = tau.dot(s.v.segment<3>(kArms)) + model_.external_force.dot(s.v.segment<3>(kPlatform));
    // T^T (M (T p'' + c) - Q - S tau) = 0 for p''.
    const Eigen::Matrix3d A = T.transpose() * M * T;
    out.segment<3>(L::p) = Eigen::Map<const Vec3>(y + L::pdot);
    out.segment<3>(L::pdot) = -A.llt().solve(T.transpose() * bias);
  }
  if (part == RhsPart::mechanics && at_rest_split) {
    input_.state_residual(t, s.q, s.v, x, zero.data(), r.data());
    input_.state_residual(t, Vec6::Zero(), Vec6::Zero(), x, zero.data(), r_rest.data());
    for (int k = 0; k < m; ++k)
      out[L::states + k] = r_rest[static_cast<std::size_t>(k)] - r[static_cast<std::size_t>(k)];
  } else if (part != RhsPart::mechanics && m > 0) {
    input_.state_residual(t, s.q, s.v, x, zero.data(), r.data());
    for (int k = 0; k < m; ++k) out[L::states + k] = -r[static_cast<std::size_t>(k)];
  }
  return out.allFinite();
}

void MinimalFormulation::actuator_rhs_jacobian(double t, const double* y, Eigen::MatrixXd& J) const {
  J.setZero();
  const int m = input_.state_count();
  if (m == 0) return;
  if (input_.state_laws_depend_on_pose()) {
    add_state_rows(t, y, 0.0, -1.0, J);  // rows x' - f: df/dy = -dF/dy
    return;
  }
  // The actuator part at rest (explicit_rhs) depends on the states alone.
  Eigen::MatrixXd& Jx = joint_state_jacobian_;
  Jx.setZero();
  input_.add_state_jacobian(t, Vec6::Zero(), Vec6::Zero(), y + L::states, 0.0, Jx, 0, {0, 6, 12});
  J.block(L::states, L::states, m, m) = -Jx.rightCols(m);
}

}  // namespace deltasim
