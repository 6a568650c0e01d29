#include "deltasim/formulation/ggl.hpp"

#include <cmath>

#include "deltasim/formulation/index1.hpp"
#include "deltasim/formulation/initial_state.hpp"
#include "deltasim/formulation/residual_blocks.hpp"
#include "deltasim/model/kinematics.hpp"

namespace deltasim {
namespace {

using L = GglLayout;

constexpr int kRowKinematics = 0;  // q' - v - G^T mu
constexpr int kRowDynamics = 6;    // M v' - Q - S tau - G^T lambda
constexpr int kRowVelocity = 12;   // G v
constexpr int kRowPosition = 15;   // g
constexpr BlockColumns kColumns{L::q, L::v, L::lambda, L::size};

}  // namespace

GglFormulation::GglFormulation(const Model& model, const ActuatorView& input, const SolverConfig& solver)
    : ConstrainedFormulation(model, input, solver, L::size) {
  pattern_ =
      probe_generic_pattern(*this, model, [this](const GenericSample& s, Eigen::VectorXd& y, Eigen::VectorXd& yp) {
        y.head<L::size>() << s.q, s.v, s.lambda, s.mu;
        yp.head<L::size>() << s.v, s.a, s.lambda_rate, s.mu_rate;
        actuator_.pack_generic(s, y, yp);
      });
}

Eigen::VectorXd GglFormulation::differential_ids() const {
  Eigen::VectorXd id = Eigen::VectorXd::Zero(size());
  id.head<12>().setOnes();
  actuator_.set_ids(id);
  return id;
}

Eigen::VectorXd GglFormulation::absolute_tolerances() const {
  Eigen::VectorXd a(size());
  a.segment<3>(L::q + kPlatform).setConstant(solver_.position_atol());
  a.segment<3>(L::q + kArms).setConstant(solver_.angle_atol());
  a.segment<6>(L::v).setConstant(solver_.velocity_atol());
  a.segment<6>(L::lambda).setConstant(solver_.index2_multiplier_atol());
  actuator_.set_tolerances(a, solver_.angle_atol());
  return a;
}

std::string GglFormulation::component_name(int k) const {
  if (k < L::v) return std::string("q.") + coordinate_name(k - L::q);
  if (k < L::lambda) return std::string("v.") + coordinate_name(k - L::v);
  if (k < L::mu) return "lambda" + std::to_string(k - L::lambda + 1);
  if (k < L::size) return "mu" + std::to_string(k - L::mu + 1);
  return actuator_.name(k);
}

bool GglFormulation::residual(double t, const double* y, const double* yp, double* r) const {
  const Eigen::Map<const Vec6> q(y + L::q), v(y + L::v), qp(yp + L::q), a(yp + L::v);
  const Eigen::Map<const Vec3> lambda(y + L::lambda), mu(y + L::mu);
  const Mat36 G = constraint_jacobian(model_, q);
  Eigen::Map<Vec6>(r + kRowKinematics) = qp - v - G.transpose() * mu;
  Eigen::Map<Vec6>(r + kRowDynamics) =
      dynamics_block(model_, input_, t, q, v, a, lambda, actuator_.states(y), chain_points(model_, q));
  Eigen::Map<Vec3>(r + kRowVelocity) = G * v;
  Eigen::Map<Vec3>(r + kRowPosition) = constraint(model_, q);
  actuator_.residual(t, y, yp, r);
  for (int k = 0, n = size(); k < n; ++k)
    if (!std::isfinite(r[k])) return false;
  return true;
}

void GglFormulation::jacobian(double t, const double* y, const double* yp, double cj, Eigen::MatrixXd& J) const {
  const Eigen::Map<const Vec6> q(y + L::q), v(y + L::v), a(yp + L::v);
  const Eigen::Map<const Vec3> lambda(y + L::lambda), mu(y + L::mu);
  J.setZero();
  const Mat36 G = constraint_jacobian(model_, q);
  // kinematics rows
  for (int j = 0; j < kNumCoords; ++j) {
    J(kRowKinematics + j, L::q + j) = cj;
    J(kRowKinematics + j, L::v + j) = -1.0;
  }
  add_constraint_force_dq(model_, q, mu, J, kRowKinematics, L::q);
  J.block<6, 3>(kRowKinematics, L::mu) = -G.transpose();
  // dynamics rows
  add_dynamics_jacobian(model_, input_, t, q, v, a, lambda, actuator_.states(y), cj, J, kRowDynamics, kColumns);
  // constraint rows
  add_velocity_constraint_jacobian(model_, q, v, J, kRowVelocity, kColumns);
  J.block<3, 6>(kRowPosition, L::q) = G;
  actuator_.add_jacobian(t, y, cj, J);
}

InitialValues GglFormulation::initial_values(const MechanicalPose& pose, double t0) const {
  return joint_initial_values(*this, model_, input_, pose, t0);  // mu = 0 on the constraint manifold
}

void GglFormulation::restart_values(double t, Eigen::VectorXd& y, Eigen::VectorXd& yp) const {
  joint_restart_values(*this, model_, input_, t, y, yp);
}

double GglFormulation::input_power(double t, const double* y) const {
  return deltasim::input_power(model_, input_, t, Eigen::Map<const Vec6>(y + L::q), Eigen::Map<const Vec6>(y + L::v),
                               actuator_.states(y));
}

MechanicalState GglFormulation::mechanical_state(double t, const double* y, const double*) const {
  return joint_state(input_, t, Eigen::Map<const Vec6>(y + L::q), Eigen::Map<const Vec6>(y + L::v),
                     Eigen::Map<const Vec3>(y + L::lambda), actuator_.states(y));
}

}  // namespace deltasim
