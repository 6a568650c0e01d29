#include "deltasim/formulation/index1.hpp"

#include <cmath>

#include "deltasim/model/dynamics.hpp"
#include "deltasim/model/kinematics.hpp"

namespace deltasim {
namespace {

using L = Index1Layout;
using Structure = Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>;

// Rows of F, grouped by kind.
constexpr int kRowKinematics = 0;   // q' - v
constexpr int kRowDynamics = 6;     // M v' - Q - S tau - G^T lambda
constexpr int kRowConstraint = 12;  // G v' + (dG/dt) v

Structure index1_structure(const Model& model) {
  Structure s = Structure::Constant(L::size, L::size, false);
  for (int j = 0; j < kNumCoords; ++j) {
    s(kRowKinematics + j, L::q + j) = true;
    s(kRowKinematics + j, L::v + j) = true;
    s(kRowDynamics + j, L::v + j) = true;  // M diagonal, dQ/dv, dtau/dv
  }
  for (int i = 0; i < kNumChains; ++i) {
    const int arm = kArms + i;
    for (int k = 0; k < 3; ++k) {
      const int pk = kPlatform + k;
      s(kRowDynamics + pk, L::q + pk) = true;          // lambda terms in the platform rows
      s(kRowDynamics + pk, L::q + arm) = true;
      s(kRowDynamics + arm, L::q + pk) = true;
      s(kRowDynamics + pk, L::lambda + i) = true;      // -G^T
      s(kRowConstraint + i, L::q + pk) = true;
      s(kRowConstraint + i, L::v + pk) = true;
      if (has_mass_coupling(model)) {
        s(kRowDynamics + pk, L::v + arm) = true;
        s(kRowDynamics + arm, L::v + pk) = true;
      }
    }
    s(kRowDynamics + arm, L::q + arm) = true;
    s(kRowDynamics + arm, L::lambda + i) = true;
    s(kRowConstraint + i, L::q + arm) = true;
    s(kRowConstraint + i, L::v + arm) = true;
  }
  return s;
}

}  // namespace

const char* coordinate_name(int j) {
  static constexpr const char* names[kNumCoords] = {"Xp", "Yp", "Zp", "phi1", "phi2", "phi3"};
  return names[j];
}

Index1Formulation::Index1Formulation(const Model& model, const TorqueInput& input, const SolverConfig& solver)
    : model_(model), input_(input), solver_(solver), pattern_(SparsityPattern::from_structure(index1_structure(model))) {}

Eigen::VectorXd Index1Formulation::differential_ids() const {
  Eigen::VectorXd id = Eigen::VectorXd::Ones(L::size);
  id.segment<3>(L::lambda).setZero();
  return id;
}

Eigen::VectorXd Index1Formulation::absolute_tolerances() const {
  Eigen::VectorXd a(L::size);
  a.segment<3>(L::q + kPlatform).setConstant(solver_.atol_position);
  a.segment<3>(L::q + kArms).setConstant(solver_.atol_angle);
  a.segment<6>(L::v).setConstant(solver_.atol_velocity);
  a.segment<3>(L::lambda).setConstant(solver_.atol_multiplier);
  return a;
}

std::string Index1Formulation::component_name(int k) const {
  if (k < L::v) return std::string("q.") + coordinate_name(k - L::q);
  if (k < L::lambda) return std::string("v.") + coordinate_name(k - L::v);
  return "lambda" + std::to_string(k - L::lambda + 1);
}

bool Index1Formulation::residual(double t, const double* y, const double* yp, double* r) const {
  const Eigen::Map<const Vec6> q(y + L::q), v(y + L::v), qp(yp + L::q), a(yp + L::v);
  const Eigen::Map<const Vec3> lambda(y + L::lambda);
  Eigen::Map<Vec6> r_kin(r + kRowKinematics), r_dyn(r + kRowDynamics);
  Eigen::Map<Vec3> r_con(r + kRowConstraint);

  // kinematics
  r_kin = qp - v;

  // dynamics: M a - Q - S tau - G^T lambda
  r_dyn = mass_matrix(model_, q) * a - passive_force(model_, q, v);
  for (int i = 0; i < kNumChains; ++i) {
    const ChainPoint cp = chain_point(model_, q, i);
    const int arm = kArms + i;
    r_dyn.segment<3>(kPlatform) -= 2.0 * lambda[i] * cp.d;
    r_dyn[arm] -= input_.motor(i, t, q, v).value - 2.0 * lambda[i] * cp.d.dot(cp.e);

    // constraint at acceleration level: g_i'' = 0
    const Vec3 w = v.segment<3>(kPlatform) - cp.e * v[arm];
    r_con[i] = 2.0 * cp.d.dot(a.segment<3>(kPlatform) - cp.e * a[arm]) + 2.0 * w.squaredNorm() -
               2.0 * cp.d.dot(cp.f) * v[arm] * v[arm];
  }
  for (int k = 0; k < L::size; ++k)
    if (!std::isfinite(r[k])) return false;
  return true;
}

void Index1Formulation::jacobian(double t, const double* y, const double* yp, double cj, Eigen::MatrixXd& J) const {
  const Eigen::Map<const Vec6> q(y + L::q), v(y + L::v), a(yp + L::v);
  const Eigen::Map<const Vec3> lambda(y + L::lambda);
  J.setZero();

  // kinematics rows
  for (int j = 0; j < kNumCoords; ++j) {
    J(kRowKinematics + j, L::q + j) = cj;
    J(kRowKinematics + j, L::v + j) = -1.0;
  }

  // dynamics rows: the model's part
  DynamicsPartials partials;
  dynamics_partials(model_, q, v, a, partials);
  J.block<6, 6>(kRowDynamics, L::q) = partials.mass_times_accel_dq - partials.passive_dq;
  J.block<6, 6>(kRowDynamics, L::v) = cj * mass_matrix(model_, q) - partials.passive_dv;

  for (int i = 0; i < kNumChains; ++i) {
    const ChainPoint cp = chain_point(model_, q, i);
    const int arm = kArms + i;
    const double rate = v[arm];
    const double de = cp.d.dot(cp.e), df = cp.d.dot(cp.f), ee = cp.e.squaredNorm();

    // dynamics rows: torques and -G^T lambda
    const MotorTorque tau = input_.motor(i, t, q, v);
    J(kRowDynamics + arm, L::q + arm) -= tau.d_angle;
    J(kRowDynamics + arm, L::v + arm) -= tau.d_rate;
    for (int k = 0; k < 3; ++k) J(kRowDynamics + kPlatform + k, L::q + kPlatform + k) -= 2.0 * lambda[i];
    J.block<3, 1>(kRowDynamics + kPlatform, L::q + arm) += 2.0 * lambda[i] * cp.e;
    J.block<1, 3>(kRowDynamics + arm, L::q + kPlatform) += 2.0 * lambda[i] * cp.e.transpose();
    J(kRowDynamics + arm, L::q + arm) -= 2.0 * lambda[i] * (ee - df);
    J.block<3, 1>(kRowDynamics + kPlatform, L::lambda + i) = -2.0 * cp.d;
    J(kRowDynamics + arm, L::lambda + i) = 2.0 * de;

    // constraint rows: d/dq, d/dv and cj d/dv' of g_i''
    const Vec3 ap = a.segment<3>(kPlatform);
    const Vec3 w = v.segment<3>(kPlatform) - cp.e * rate;
    const int row = kRowConstraint + i;
    J.block<1, 3>(row, L::q + kPlatform) = (2.0 * (ap - cp.e * a[arm]) - 2.0 * cp.f * rate * rate).transpose();
    J(row, L::q + arm) = -2.0 * cp.e.dot(ap) + 2.0 * (ee - df) * a[arm] - 4.0 * w.dot(cp.f) * rate +
                         2.0 * (cp.e.dot(cp.f) + de) * rate * rate;
    J.block<1, 3>(row, L::v + kPlatform) = (4.0 * w + 2.0 * cj * cp.d).transpose();
    J(row, L::v + arm) = -4.0 * w.dot(cp.e) - 4.0 * df * rate - 2.0 * cj * de;
  }
}

double Index1Formulation::input_power(double t, const double* y) const {
  const Eigen::Map<const Vec6> q(y + L::q), v(y + L::v);
  return input_.torques(t, q, v).dot(v.segment<3>(kArms)) + model_.external_force.dot(v.segment<3>(kPlatform));
}

MechanicalState Index1Formulation::mechanical_state(double t, const double* y) const {
  MechanicalState s;
  s.q = Eigen::Map<const Vec6>(y + L::q);
  s.v = Eigen::Map<const Vec6>(y + L::v);
  s.lambda = Eigen::Map<const Vec3>(y + L::lambda);
  s.tau = input_.torques(t, s.q, s.v);
  return s;
}

}  // namespace deltasim
