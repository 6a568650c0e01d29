#include "deltasim/formulation/system_formulation.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include <fmt/format.h>
#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace deltasim {

namespace {

/// Mass-weighted correction of x towards {G x = r}: -M^-1 G^T (G M^-1 G^T)^-1 residual.
Eigen::VectorXd project_step(const Eigen::MatrixXd& M, const Eigen::MatrixXd& G, const Eigen::VectorXd& residual) {
  const Eigen::MatrixXd MinvGt = Eigen::LDLT<Eigen::MatrixXd>(M).solve(G.transpose());
  return -MinvGt * (G * MinvGt).ldlt().solve(residual);
}

}  // namespace

SystemFormulation::SystemFormulation(const MechanicalSystem& system, const SolverConfig& solver)
    : system_(system), solver_(solver), kind_(solver.formulation), n_(system.coordinates()), m_(system.constraints()) {
  if (kind_ == FormulationKind::minimal)
    throw std::invalid_argument(fmt::format(
        "formulation minimal is the Delta's task-space ODE; system {} has no such coordinates (use index1, baumgarte, "
        "projection or ggl)",
        system.name()));
  if (kind_ == FormulationKind::baumgarte) {
    alpha_ = solver.baumgarte_alpha;
    beta_ = solver.baumgarte_beta;
  }
  size_ = 2 * n_ + m_ * (kind_ == FormulationKind::ggl ? 2 : 1);
  M_.resize(n_, n_);
  G_.resize(m_, n_);
  dn_.resize(n_, n_);
  dm_.resize(m_, n_);
  f_.resize(n_);
  g_.resize(m_);
  b_.resize(m_);
  q_.resize(n_);
  v_.resize(n_);
  a_.resize(n_);
  lambda_.resize(m_);
  mu_.resize(m_);
  // Structure by probing at random states: generic angles, rates and multipliers.
  std::mt19937 rng(20261220);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> samples;
  for (int k = 0; k < 3; ++k) {
    Eigen::VectorXd y(size_), yp(size_);
    for (auto& x : y) x = u(rng);
    for (auto& x : yp) x = u(rng);
    samples.emplace_back(y, yp);
  }
  pattern_ = probe_pattern(*this, samples);
}

Eigen::VectorXd SystemFormulation::differential_ids() const {
  Eigen::VectorXd id = Eigen::VectorXd::Zero(size_);
  id.head(2 * n_).setOnes();
  return id;
}

Eigen::VectorXd SystemFormulation::absolute_tolerances() const {
  Eigen::VectorXd a(size_);
  for (int k = 0; k < n_; ++k)
    a[k] = system_.coordinate_unit(k) == "rad" ? solver_.angle_atol() : solver_.position_atol();
  a.segment(n_, n_).setConstant(solver_.velocity_atol());
  // ggl's lambda and mu are index-2 variables (SolverConfig::atol_index2_multiplier).
  a.tail(size_ - 2 * n_)
      .setConstant(kind_ == FormulationKind::ggl ? solver_.index2_multiplier_atol() : solver_.multiplier_atol());
  return a;
}

std::string SystemFormulation::component_name(int k) const {
  if (k < n_) return "q." + system_.coordinate_name(k);
  if (k < 2 * n_) return "v." + system_.coordinate_name(k - n_);
  if (k < 2 * n_ + m_) return "lambda" + std::to_string(k - 2 * n_ + 1);
  return "mu" + std::to_string(k - 2 * n_ - m_ + 1);
}

void SystemFormulation::unpack(const double* y, const double* yp) const {
  q_ = Eigen::Map<const Eigen::VectorXd>(y, n_);
  v_ = Eigen::Map<const Eigen::VectorXd>(y + n_, n_);
  lambda_ = Eigen::Map<const Eigen::VectorXd>(y + 2 * n_, m_);
  a_ = Eigen::Map<const Eigen::VectorXd>(yp + n_, n_);
  if (kind_ == FormulationKind::ggl) mu_ = Eigen::Map<const Eigen::VectorXd>(y + 2 * n_ + m_, m_);
}

bool SystemFormulation::residual(double t, const double* y, const double* yp, double* r) const {
  const int n = n_, m = m_;
  unpack(y, yp);
  system_.mass_matrix(q_, M_);
  system_.forces(t, q_, v_, f_);
  system_.constraint_jacobian(q_, G_);
  Eigen::Map<Eigen::VectorXd> kinematics(r, n), dynamics(r + n, n), constraint_rows(r + 2 * n, m);
  kinematics = Eigen::Map<const Eigen::VectorXd>(yp, n) - v_;
  dynamics.noalias() = M_ * a_ - f_;
  dynamics.noalias() += G_.transpose() * lambda_;
  if (kind_ == FormulationKind::ggl) {
    kinematics.noalias() += G_.transpose() * mu_;
    constraint_rows.noalias() = G_ * v_;
    system_.constraint(q_, g_);
    Eigen::Map<Eigen::VectorXd>(r + 2 * n + m, m) = g_;
  } else {
    system_.constraint_bias(q_, v_, b_);
    constraint_rows.noalias() = G_ * a_;
    constraint_rows += b_;
    if (kind_ == FormulationKind::baumgarte) {
      system_.constraint(q_, g_);
      constraint_rows.noalias() += 2.0 * alpha_ * (G_ * v_);
      constraint_rows += beta_ * beta_ * g_;
    }
  }
  for (int k = 0; k < size_; ++k)
    if (!std::isfinite(r[k])) return false;
  return true;
}

void SystemFormulation::jacobian(double t, const double* y, const double* yp, double cj, Eigen::MatrixXd& J) const {
  const int n = n_, m = m_;
  unpack(y, yp);
  system_.mass_matrix(q_, M_);
  system_.constraint_jacobian(q_, G_);
  J.setZero();
  // Kinematic rows: q' - v (+ G^T mu).
  for (int j = 0; j < n; ++j) {
    J(j, j) = cj;
    J(j, n + j) = -1.0;
  }
  // Dynamic rows: M(q) v' - f(t, q, v) + G(q)^T lambda.
  system_.mass_times_accel_dq(q_, a_, dn_);
  J.block(n, 0, n, n) = dn_;
  system_.forces_dq(t, q_, v_, dn_);
  J.block(n, 0, n, n) -= dn_;
  system_.constraint_transpose_dq(q_, lambda_, dn_);
  J.block(n, 0, n, n) += dn_;
  system_.forces_dv(t, q_, v_, dn_);
  J.block(n, n, n, n) = cj * M_ - dn_;
  J.block(n, 2 * n, n, m) = G_.transpose();
  if (kind_ == FormulationKind::ggl) {
    system_.constraint_transpose_dq(q_, mu_, dn_);
    J.block(0, 0, n, n) += dn_;
    J.block(0, 2 * n + m, n, m) = G_.transpose();
    // G v = 0 and g(q) = 0.
    system_.constraint_jacobian_dq(q_, v_, dm_);
    J.block(2 * n, 0, m, n) = dm_;
    J.block(2 * n, n, m, n) = G_;
    J.block(2 * n + m, 0, m, n) = G_;
    return;
  }
  // Constraint rows: G v' + (dG/dt) v + 2 alpha G v + beta^2 g.
  system_.constraint_jacobian_dq(q_, a_, dm_);
  J.block(2 * n, 0, m, n) = dm_;
  system_.constraint_bias_dq(q_, v_, dm_);
  J.block(2 * n, 0, m, n) += dm_;
  system_.constraint_bias_dv(q_, v_, dm_);
  J.block(2 * n, n, m, n) = cj * G_ + dm_;
  if (kind_ == FormulationKind::baumgarte) {
    system_.constraint_jacobian_dq(q_, v_, dm_);
    J.block(2 * n, 0, m, n) += 2.0 * alpha_ * dm_ + beta_ * beta_ * G_;
    J.block(2 * n, n, m, n) += 2.0 * alpha_ * G_;
  }
}

void SystemFormulation::accelerations(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd& a,
                                      Eigen::VectorXd& lambda) const {
  const int n = n_, m = m_;
  Eigen::MatrixXd M(n, n), G(m, n), K = Eigen::MatrixXd::Zero(n + m, n + m);
  Eigen::VectorXd f(n), b(m), g(m), rhs(n + m);
  system_.mass_matrix(q, M);
  system_.constraint_jacobian(q, G);
  system_.forces(t, q, v, f);
  system_.constraint_bias(q, v, b);
  system_.constraint(q, g);
  K.topLeftCorner(n, n) = M;
  K.topRightCorner(n, m) = G.transpose();
  K.bottomLeftCorner(m, n) = G;
  rhs << f, -b - 2.0 * alpha_ * (G * v) - beta_ * beta_ * g;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
  if (lu.rank() < n + m)
    throw std::runtime_error(
        fmt::format("{}: [M G^T; G 0] is singular at t = {} (the constraints are dependent there)", system_.name(), t));
  const Eigen::VectorXd x = lu.solve(rhs);
  a = x.head(n);
  lambda = x.tail(m);
}

void SystemFormulation::initial_values(double t0, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                       Eigen::VectorXd& y, Eigen::VectorXd& yp) const {
  Eigen::VectorXd a, lambda;
  accelerations(t0, q, v, a, lambda);
  y = Eigen::VectorXd::Zero(size_);
  yp = Eigen::VectorXd::Zero(size_);
  y << q, v, lambda, Eigen::VectorXd::Zero(size_ - 2 * n_ - m_);
  yp.head(2 * n_) << v, a;
  Eigen::VectorXd r(size_);
  const bool ok = residual(t0, y.data(), yp.data(), r.data());
  // The dynamic rows scale with the forces; the constraint rows with the accelerations.
  const double scale = 1.0 + a.lpNorm<Eigen::Infinity>() + f_.lpNorm<Eigen::Infinity>();
  if (!ok || !(r.lpNorm<Eigen::Infinity>() <= 1e-9 * scale))
    throw std::runtime_error(
        fmt::format("{}: inconsistent initial values: residual {:.3e} (q must satisfy g(q) = 0 "
                    "and G(q) v = 0)",
                    system_.name(), ok ? r.lpNorm<Eigen::Infinity>() : INFINITY));
}

bool SystemFormulation::project(double t, Eigen::VectorXd& y, Eigen::VectorXd& yp) const {
  if (kind_ != FormulationKind::projection) return false;
  Eigen::VectorXd q = y.head(n_), v = y.segment(n_, n_), g(m_);
  Eigen::MatrixXd M(n_, n_), G(m_, n_);
  system_.constraint(q, g);
  system_.constraint_jacobian(q, G);
  const double threshold = solver_.projection_limit();
  if (g.lpNorm<Eigen::Infinity>() <= threshold && (G * v).lpNorm<Eigen::Infinity>() <= threshold) return false;
  system_.mass_matrix(q, M);
  for (int it = 0; it < 8 && g.lpNorm<Eigen::Infinity>() > 1e-15; ++it) {
    q += project_step(M, G, g);
    system_.constraint(q, g);
    system_.constraint_jacobian(q, G);
  }
  system_.mass_matrix(q, M);
  v += project_step(M, G, G * v);
  Eigen::VectorXd a, lambda;
  accelerations(t, q, v, a, lambda);
  y.head(2 * n_ + m_) << q, v, lambda;
  yp.head(2 * n_) << v, a;
  return true;
}

}  // namespace deltasim
