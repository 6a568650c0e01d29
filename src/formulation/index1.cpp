#include "deltasim/formulation/index1.hpp"

#include <cmath>

#include <Eigen/Cholesky>

#include "deltasim/formulation/initial_state.hpp"
#include "deltasim/formulation/residual_blocks.hpp"
#include "deltasim/model/dynamics.hpp"
#include "deltasim/model/kinematics.hpp"

namespace deltasim {
namespace {

using L = Index1Layout;

// Rows of F, grouped by kind.
constexpr int kRowKinematics = 0;   // q' - v
constexpr int kRowDynamics = 6;     // M v' - Q - S tau - G^T lambda
constexpr int kRowConstraint = 12;  // g'' + 2 alpha g' + beta^2 g
constexpr BlockColumns kColumns{L::q, L::v, L::lambda, L::size};

/// Mass-weighted projection of x onto {G x = r} along M^-1 G^T: x - M^-1 G^T (G M^-1 G^T)^-1 (G x - r).
Vec6 project_step(const Mat6& M, const Mat36& G, const Vec3& residual) {
  const Eigen::LDLT<Mat6> Mf(M);
  const Eigen::Matrix<double, 6, 3> MinvGt = Mf.solve(G.transpose());
  return -MinvGt * (G * MinvGt).ldlt().solve(residual);
}

}  // namespace

const char* coordinate_name(int j) {
  static constexpr const char* names[kNumCoords] = {"Xp", "Yp", "Zp", "phi1", "phi2", "phi3"};
  return names[j];
}

Index1Formulation::Index1Formulation(const Model& model, const ActuatorView& input, const SolverConfig& solver,
                                     FormulationKind kind)
    : ConstrainedFormulation(model, input, solver, L::size) {
  if (kind == FormulationKind::baumgarte) {
    alpha_ = solver.baumgarte_alpha;
    beta_ = solver.baumgarte_beta;
  }
  projecting_ = kind == FormulationKind::projection;
  pattern_ =
      probe_generic_pattern(*this, model, [this](const GenericSample& s, Eigen::VectorXd& y, Eigen::VectorXd& yp) {
        y.head<L::size>() << s.q, s.v, s.lambda;
        yp.head<L::size>() << s.v, s.a, s.lambda_rate;
        actuator_.pack_generic(s, y, yp);
      });
}

Eigen::VectorXd Index1Formulation::differential_ids() const {
  Eigen::VectorXd id = Eigen::VectorXd::Ones(size());
  id.segment<3>(L::lambda).setZero();
  actuator_.set_ids(id);
  return id;
}

Eigen::VectorXd Index1Formulation::absolute_tolerances() const {
  Eigen::VectorXd a(size());
  a.segment<3>(L::q + kPlatform).setConstant(solver_.position_atol());
  a.segment<3>(L::q + kArms).setConstant(solver_.angle_atol());
  a.segment<6>(L::v).setConstant(solver_.velocity_atol());
  a.segment<3>(L::lambda).setConstant(solver_.multiplier_atol());
  actuator_.set_tolerances(a, solver_.angle_atol());
  return a;
}

std::string Index1Formulation::component_name(int k) const {
  if (k < L::v) return std::string("q.") + coordinate_name(k - L::q);
  if (k < L::lambda) return std::string("v.") + coordinate_name(k - L::v);
  if (k < L::size) return "lambda" + std::to_string(k - L::lambda + 1);
  return actuator_.name(k);
}

bool Index1Formulation::residual(double t, const double* y, const double* yp, double* r) const {
  const Eigen::Map<const Vec6> q(y + L::q), v(y + L::v), qp(yp + L::q), a(yp + L::v);
  const Eigen::Map<const Vec3> lambda(y + L::lambda);
  Eigen::Map<Vec6>(r + kRowKinematics) = qp - v;
  const ChainPoints chains = chain_points(model_, q);
  Eigen::Map<Vec6>(r + kRowDynamics) = dynamics_block(model_, input_, t, q, v, a, lambda, actuator_.states(y), chains);
  Eigen::Map<Vec3>(r + kRowConstraint) = acceleration_block(model_, v, a, alpha_, beta_, chains);
  actuator_.residual(t, y, yp, r);
  for (int k = 0, n = size(); k < n; ++k)
    if (!std::isfinite(r[k])) return false;
  return true;
}

void Index1Formulation::jacobian(double t, const double* y, const double* yp, double cj, Eigen::MatrixXd& J) const {
  const Eigen::Map<const Vec6> q(y + L::q), v(y + L::v), a(yp + L::v);
  const Eigen::Map<const Vec3> lambda(y + L::lambda);
  J.setZero();
  for (int j = 0; j < kNumCoords; ++j) {
    J(kRowKinematics + j, L::q + j) = cj;
    J(kRowKinematics + j, L::v + j) = -1.0;
  }
  add_dynamics_jacobian(model_, input_, t, q, v, a, lambda, actuator_.states(y), cj, J, kRowDynamics, kColumns);
  add_acceleration_jacobian(model_, q, v, a, alpha_, beta_, cj, J, kRowConstraint, kColumns);
  actuator_.add_jacobian(t, y, cj, J);
}

InitialValues Index1Formulation::initial_values(const MechanicalPose& pose, double t0) const {
  return joint_initial_values(*this, model_, input_, pose, t0);
}

void Index1Formulation::restart_values(double t, Eigen::VectorXd& y, Eigen::VectorXd& yp) const {
  joint_restart_values(*this, model_, input_, t, y, yp, alpha_, beta_);
}

double Index1Formulation::input_power(double t, const double* y) const {
  return deltasim::input_power(model_, input_, t, Eigen::Map<const Vec6>(y + L::q), Eigen::Map<const Vec6>(y + L::v),
                               actuator_.states(y));
}

MechanicalState Index1Formulation::mechanical_state(double t, const double* y, const double*) const {
  return joint_state(input_, t, Eigen::Map<const Vec6>(y + L::q), Eigen::Map<const Vec6>(y + L::v),
                     Eigen::Map<const Vec3>(y + L::lambda), actuator_.states(y));
}

bool Index1Formulation::project(double t, Eigen::VectorXd& y, Eigen::VectorXd& yp) const {
  if (!projecting_) return false;
  Vec6 q = y.segment<6>(L::q), v = y.segment<6>(L::v);
  const double threshold = solver_.projection_limit();
  if (constraint(model_, q).lpNorm<Eigen::Infinity>() <= threshold &&
      (constraint_jacobian(model_, q) * v).lpNorm<Eigen::Infinity>() <= threshold)
    return false;
  const Mat6 M = mass_matrix(model_, q);
  for (int it = 0; it < 8 && constraint(model_, q).lpNorm<Eigen::Infinity>() > 1e-15; ++it)
    q += project_step(M, constraint_jacobian(model_, q), constraint(model_, q));
  const Mat36 G = constraint_jacobian(model_, q);
  v += project_step(mass_matrix(model_, q), G, G * v);
  const AccelerationSolution acc =
      solve_accelerations(model_, q, v, input_.torques(t, q, v, actuator_.states(y.data())));
  y.head<L::size>() << q, v, acc.lambda;
  yp.segment<6>(L::q) = v;
  yp.segment<6>(L::v) = acc.a;
  if (actuator_.size() > 0) {
    // The actuator rows are x' - f(t, q, v, x): re-solve them for x' at the projected (q, v).
    Eigen::VectorXd r = Eigen::VectorXd::Zero(size());
    actuator_.residual(t, y.data(), yp.data(), r.data());
    yp.tail(actuator_.size()) -= r.tail(actuator_.size());
  }
  return true;
}

}  // namespace deltasim
