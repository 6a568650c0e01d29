// Dynamics: forces derive from the potential, the equations of motion follow from an independently
// written Lagrangian, partial derivatives match finite differences, and the statics match the
// reference figures of MODEL.md.
#include <gtest/gtest.h>

#include <functional>
#include <tuple>

#include <Eigen/Cholesky>

#include "deltasim/model/dynamics.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/statics.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

using test::report_model;

/// Each variant on the report's (symmetric) robot and on one whose chains all differ.
using Robot = std::tuple<Variant, bool>;
class DynamicsVariant : public ::testing::TestWithParam<Robot> {
 protected:
  static Model model() {
    const auto [variant, asymmetric] = GetParam();
    return asymmetric ? test::asymmetric_model(variant) : report_model(variant);
  }
};
INSTANTIATE_TEST_SUITE_P(Variants, DynamicsVariant,
                         ::testing::Combine(::testing::Values(Variant::seed, Variant::lumped, Variant::rod),
                                            ::testing::Bool()),
                         [](const auto& p) {
                           return std::string(to_string(std::get<0>(p.param))) +
                                  (std::get<1>(p.param) ? "_asymmetric" : "_symmetric");
                         });

/// Kinetic energy written from MODEL.md's description of each variant, not from mass_matrix().
double reference_kinetic_energy(const Model& m, const Vec6& q, const Vec6& v) {
  const Vec3 pv = v.head<3>();
  double T = 0.5 * m.mp * pv.squaredNorm();
  for (int i = 0; i < 3; ++i) {
    const double rate = v[3 + i];
    const Vec3 Bv = chain_point(m, q, i).e * rate;  // elbow velocity
    T += 0.5 * m.chains[i].I1 * rate * rate;
    switch (m.variant) {
      case Variant::seed:  // eq. 17: m2 at the platform and (as m2 L1^2) at the elbow
        T += 0.5 * m.chains[i].m2 * pv.squaredNorm() +
             0.5 * m.chains[i].m2 * m.chains[i].L1 * m.chains[i].L1 * rate * rate;
        break;
      case Variant::lumped:
        T +=
            0.5 * (1 - m.alpha) * m.chains[i].m2 * pv.squaredNorm() + 0.5 * m.alpha * m.chains[i].m2 * Bv.squaredNorm();
        break;
      case Variant::rod:
        T += m.chains[i].m2 / 6.0 * (Bv.squaredNorm() + Bv.dot(pv) + pv.squaredNorm());
        break;
    }
  }
  return T;
}

double reference_potential(const Model& m, const Vec6& q) {
  const double g = m.gravity;
  double V = m.mp * g * q[2];
  for (int i = 0; i < 3; ++i) {
    const double zB = -m.chains[i].L1 * std::sin(q[3 + i]);
    switch (m.variant) {
      case Variant::seed:  // eq. 24 with the report's sign on the arm terms
        V += m.chains[i].m1 * g * m.chains[i].L1 / 2 * std::sin(q[3 + i]) +
             m.chains[i].m2 * g * (q[2] + m.chains[i].L1 * std::sin(q[3 + i]));
        break;
      case Variant::lumped:
        V +=
            m.chains[i].m1 * g * zB / 2 + m.alpha * m.chains[i].m2 * g * zB + (1 - m.alpha) * m.chains[i].m2 * g * q[2];
        break;
      case Variant::rod:
        V += m.chains[i].m1 * g * zB / 2 + m.chains[i].m2 * g * (zB + q[2]) / 2;
        break;
    }
  }
  return V;
}

template <typename F>
Vec6 gradient(F f, const Vec6& x, double h = 1e-6) {
  Vec6 g;
  for (int j = 0; j < 6; ++j) {
    Vec6 a = x, b = x;
    a[j] += h;
    b[j] -= h;
    g[j] = (f(a) - f(b)) / (2 * h);
  }
  return g;
}

TEST_P(DynamicsVariant, EnergiesMatchTheIndependentLagrangian) {
  const Model m = model();
  std::mt19937 rng(5);
  for (int trial = 0; trial < 10; ++trial) {
    const Vec6 q = test::random_pose(m, rng);
    const Vec6 v = test::random_vector6(rng, 1.5);
    EXPECT_NEAR(kinetic_energy(m, q, v), reference_kinetic_energy(m, q, v), 1e-13);
    EXPECT_NEAR(potential_energy(m, q), reference_potential(m, q), 1e-13);
  }
}

TEST_P(DynamicsVariant, EquationsOfMotionFollowFromTheLagrangian) {
  // Euler-Lagrange: d/dt(dT/dv) - dT/dq + dV/dq = F_ext, i.e. M a - Q(q, v) = (that LHS) - F_ext
  // with every derivative taken numerically from the reference energies.
  Model m = model();
  m.external_force = Vec3(0.3, -0.2, 0.1);
  std::mt19937 rng(6);
  for (int trial = 0; trial < 10; ++trial) {
    const Vec6 q = test::random_pose(m, rng);
    const Vec6 v = test::random_vector6(rng, 1.5);
    const Vec6 a = test::random_vector6(rng, 3.0);
    auto momentum = [&](const Vec6& qq, const Vec6& vv) {
      return gradient([&](const Vec6& w) { return reference_kinetic_energy(m, qq, w); }, vv, 1e-4);
    };
    const double h = 1e-5;
    const Vec6 dmomentum_dt = (momentum(q + h * v, v + h * a) - momentum(q - h * v, v - h * a)) / (2 * h);
    const Vec6 dT_dq = gradient([&](const Vec6& w) { return reference_kinetic_energy(m, w, v); }, q);
    const Vec6 dV_dq = gradient([&](const Vec6& w) { return reference_potential(m, w); }, q);
    Vec6 F = Vec6::Zero();
    F.head<3>() = m.external_force;
    const Vec6 expected = dmomentum_dt - dT_dq + dV_dq - F;
    const Vec6 actual = mass_matrix(m, q) * a - passive_force(m, q, v);
    EXPECT_LT((actual - expected).cwiseAbs().maxCoeff(), 1e-6) << "trial " << trial;
  }
}

TEST_P(DynamicsVariant, MassMatrixIsSymmetricPositiveDefinite) {
  const Model m = model();
  std::mt19937 rng(7);
  const Mat6 M = mass_matrix(m, test::random_pose(m, rng));
  EXPECT_LT((M - M.transpose()).norm(), 1e-15);
  EXPECT_EQ(Eigen::LLT<Mat6>(M).info(), Eigen::Success);
}

TEST_P(DynamicsVariant, PartialDerivativesMatchFiniteDifferences) {
  const Model m = model();
  std::mt19937 rng(8);
  for (int trial = 0; trial < 10; ++trial) {
    const Vec6 q = test::random_pose(m, rng);
    const Vec6 v = test::random_vector6(rng, 1.5);
    const Vec6 a = test::random_vector6(rng, 3.0);
    DynamicsPartials p;
    dynamics_partials(m, q, v, a, p);
    const double h = 1e-6;
    for (int j = 0; j < 6; ++j) {
      Vec6 e = Vec6::Zero();
      e[j] = h;
      const Vec6 dMa = (mass_matrix(m, q + e) * a - mass_matrix(m, q - e) * a) / (2 * h);
      const Vec6 dQq = (passive_force(m, q + e, v) - passive_force(m, q - e, v)) / (2 * h);
      const Vec6 dQv = (passive_force(m, q, v + e) - passive_force(m, q, v - e)) / (2 * h);
      EXPECT_LT((p.mass_times_accel_dq.col(j) - dMa).norm(), 1e-8);
      EXPECT_LT((p.passive_dq.col(j) - dQq).norm(), 1e-7);
      EXPECT_LT((p.passive_dv.col(j) - dQv).norm(), 1e-7);
    }
  }
}

TEST_P(DynamicsVariant, HoldingTorquesFollowFromVirtualWork) {
  // At rest, tau . dphi = dV along the mechanism's motion: tau_i is the derivative of the
  // independently written potential at the pose forward kinematics gives for phi.
  const Model m = model();
  std::mt19937 rng(11);
  for (int trial = 0; trial < 10; ++trial) {
    const Vec3 phi = test::random_pose(m, rng).tail<3>();
    const Vec3 tau = static_equilibrium(m, *pose_from_angles(m, phi)).torque;
    const double h = 1e-6;
    for (int i = 0; i < 3; ++i) {
      Vec3 up = phi, down = phi;
      up[i] += h;
      down[i] -= h;
      const double dV =
          reference_potential(m, *pose_from_angles(m, up)) - reference_potential(m, *pose_from_angles(m, down));
      EXPECT_NEAR(tau[i], dV / (2 * h), 1e-7 * (1 + std::abs(tau[i]))) << "trial " << trial << ", arm " << i + 1;
    }
  }
}

TEST(Statics, HoldingTorquesMatchTheReferenceFigures) {
  const Vec6 q = *pose_from_angles(report_model(Variant::lumped), Vec3(0.5, 0.5, 0.5));
  const StaticEquilibrium seed = static_equilibrium(report_model(Variant::seed), q);
  const StaticEquilibrium lumped = static_equilibrium(report_model(Variant::lumped), q);
  const StaticEquilibrium rod = static_equilibrium(report_model(Variant::rod), q);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(seed.torque[i], -1.455885461914, 1e-11);
    EXPECT_NEAR(lumped.torque[i], -2.228214890990, 1e-11);
    EXPECT_NEAR(rod.torque[i], lumped.torque[i], 1e-12);  // rod statics = lumped with alpha 0.5
  }
}

TEST(Statics, RodStaticsEqualLumpedHalfAnywhere) {
  const Model lumped = report_model(Variant::lumped, 0.5), rod = report_model(Variant::rod);
  std::mt19937 rng(9);
  for (int trial = 0; trial < 10; ++trial) {
    const Vec6 q = test::random_pose(lumped, rng);
    EXPECT_LT((static_equilibrium(lumped, q).torque - static_equilibrium(rod, q).torque).norm(), 1e-12);
  }
}

TEST(Statics, EquilibriumBalancesEveryRow) {
  const Model m = report_model(Variant::lumped, 0.3);
  std::mt19937 rng(10);
  const Vec6 q = test::random_pose(m, rng);
  const StaticEquilibrium s = static_equilibrium(m, q);
  Vec6 tau = Vec6::Zero();
  tau.tail<3>() = s.torque;
  const Vec6 net = passive_force(m, q, Vec6::Zero()) + tau + constraint_jacobian(m, q).transpose() * s.multiplier;
  EXPECT_LT(net.norm(), 1e-12);
}

TEST(Masses, ComputedFromLinkGeometryFollowEquation77) {
  RobotConfig r;
  r.links.width = 5.3e-3;
  r.links.thickness = 5e-3;
  r.links.density = 7.8e3;
  const Model m = build_model(r, ModelConfig{});
  EXPECT_NEAR(m.chains[0].m1, 0.10335, 1e-12);
  EXPECT_NEAR(m.chains[0].m2, 0.12402, 1e-12);
  EXPECT_NEAR(m.chains[0].I1, m.chains[0].m1 * 0.25 / 3, 1e-15);  // eq. 78
}

}  // namespace
}  // namespace deltasim
