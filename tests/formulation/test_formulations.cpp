// Every formulation for every variant: the analytic Jacobian against central differences at
// random states, the sparsity pattern, consistent initial values, and no allocation in the
// residual or the Jacobian; then the report's eqs. 57-62 for variant `seed`, the Baumgarte terms
// and the projection.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>
#include <tuple>

#include "deltasim/config/case_file.hpp"
#include "deltasim/formulation/initial_state.hpp"
#include "deltasim/formulation/make_formulation.hpp"
#include "deltasim/model/drive_system.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/torque_input.hpp"
#include "jacobian_check.hpp"
#include "test_support.hpp"

// Count heap allocations in this test binary (used by ResidualAndJacobianDoNotAllocate below).
// GCC cannot see that these replacements pair malloc with free.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
static std::atomic<long> g_allocations{0};
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace deltasim {
namespace {

InputConfig pd_input() {
  InputConfig in;
  for (int i = 0; i < 3; ++i) {
    MotorInputConfig& m = in.motors[i];
    m.kind = InputKind::pd;
    m.kp = 200;
    m.kd = 5;
    m.amplitude = 0.2;
    m.frequency = 1.0;
    m.phase = 2.0943951023931953 * i;
  }
  return in;
}

SolverConfig solver_for(FormulationKind kind) {
  SolverConfig s;
  s.formulation = kind;
  s.baumgarte_alpha = 7.0;
  s.baumgarte_beta = 11.0;
  return s;
}

struct Fixture {
  Model model;
  Vec6 home;
  TorqueInput input;
  ActuatorState state;
  SolverConfig solver;
  std::unique_ptr<Formulation> formulation;
  Fixture(Variant v, FormulationKind kind, bool asymmetric = false)
      : model(asymmetric ? test::asymmetric_model(v) : test::report_model(v)),
        home(*pose_from_angles(model, Vec3(0.5, 0.5, 0.5))),
        input(model, pd_input(), home),
        state(input.initial_state()),
        solver(solver_for(kind)),
        formulation(make_formulation(model, {input, state}, solver)) {}

  /// A random (y, y') in this formulation's layout, off the constraint manifold for the DAE forms.
  std::pair<Eigen::VectorXd, Eigen::VectorXd> random_state(std::mt19937& rng) const {
    const Vec6 q = test::random_pose(model, rng);
    const Vec6 dq = test::random_vector6(rng, 0.01), v = test::random_vector6(rng, 2.0),
               a = test::random_vector6(rng, 5.0);
    const Vec6 m = test::random_vector6(rng, 5.0), mp = test::random_vector6(rng, 5.0);
    const int n = formulation->size();
    Eigen::VectorXd y(n), yp(n);
    switch (solver.formulation) {
      case FormulationKind::minimal:
        y << q.head<3>(), v.head<3>();
        yp << v.head<3>() + dq.head<3>(), a.head<3>();
        break;
      case FormulationKind::ggl:
        y << q + dq, v, m.head<3>(), 0.01 * m.tail<3>();
        yp << v + dq, a, mp.head<3>(), mp.tail<3>();
        break;
      default:
        y << q + dq, v, m.head<3>();
        yp << v + dq, a, mp.head<3>();
    }
    return {y, yp};
  }
};

/// (formulation, variant, a robot whose chains all differ)
using Case = std::tuple<FormulationKind, Variant, bool>;
class EveryFormulation : public ::testing::TestWithParam<Case> {
 protected:
  static Fixture fixture() {
    return Fixture(std::get<1>(GetParam()), std::get<0>(GetParam()), std::get<2>(GetParam()));
  }
};
INSTANTIATE_TEST_SUITE_P(All, EveryFormulation,
                         ::testing::Combine(::testing::Values(FormulationKind::index1, FormulationKind::baumgarte,
                                                              FormulationKind::ggl, FormulationKind::minimal,
                                                              FormulationKind::projection),
                                            ::testing::Values(Variant::seed, Variant::lumped, Variant::rod),
                                            ::testing::Bool()),
                         [](const auto& p) {
                           return std::string(to_string(std::get<0>(p.param))) + "_" + to_string(std::get<1>(p.param)) +
                                  (std::get<2>(p.param) ? "_asymmetric" : "");
                         });

TEST_P(EveryFormulation, JacobianMatchesCentralDifferences) {
  const Fixture f = fixture();
  std::mt19937 rng(11);
  for (int trial = 0; trial < 12; ++trial) {
    const auto [y, yp] = f.random_state(rng);
    const double cj = std::pow(10.0, std::uniform_real_distribution<double>(0, 5)(rng));
    test::expect_jacobian_matches_central_differences(*f.formulation, 0.37 * trial, y, yp, cj,
                                                      "trial " + std::to_string(trial));
  }
}

TEST_P(EveryFormulation, NonzerosStayInsideThePattern) {
  const Fixture f = fixture();
  std::mt19937 rng(12);
  const SparsityPattern& p = f.formulation->pattern();
  const int n = f.formulation->size();
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> in_pattern =
      Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>::Constant(n, n, false);
  for (int c = 0; c < n; ++c)
    for (long k = p.column_start[c]; k < p.column_start[c + 1]; ++k) in_pattern(p.row_index[k], c) = true;
  for (int trial = 0; trial < 10; ++trial) {
    const auto [y, yp] = f.random_state(rng);
    Eigen::MatrixXd J(n, n);
    f.formulation->jacobian(0.1 * trial, y.data(), yp.data(), 50.0 + trial, J);
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c)
        if (!in_pattern(r, c)) {
          EXPECT_EQ(J(r, c), 0.0) << r << "," << c;
        }
  }
  if (std::get<0>(GetParam()) == FormulationKind::index1) {
    // 78 structural nonzeros for the diagonal mass matrix, 18 more for rod's coupling; 2 fewer of
    // each when chain 1 lies in the XZ plane, as in the symmetric robot (its elbow moves with no Y
    // component).
    const int in_plane = std::get<2>(GetParam()) ? 0 : 2;
    EXPECT_EQ(p.nonzeros(), (std::get<1>(GetParam()) == Variant::rod ? 96 : 78) -
                                (std::get<1>(GetParam()) == Variant::rod ? 2 * in_plane : in_plane));
  }
}

TEST_P(EveryFormulation, InitialValuesSatisfyEveryRow) {
  const Fixture f = fixture();
  const MechanicalPose pose{f.home, velocity_from_platform(f.model, f.home, Vec3(0.2, 0.1, 0.0))};
  const InitialValues iv = f.formulation->initial_values(pose, 0.0);
  Eigen::VectorXd r(f.formulation->size());
  ASSERT_TRUE(f.formulation->residual(0.0, iv.y.data(), iv.yp.data(), r.data()));
  EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-12);
  const MechanicalState s = f.formulation->mechanical_state(0.0, iv.y.data(), iv.yp.data());
  EXPECT_LT((s.q - pose.q).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((s.v - pose.v).cwiseAbs().maxCoeff(), 1e-12);
  // Every formulation reports the same multipliers at the same state.
  const AccelerationSolution acc = solve_accelerations(f.model, pose.q, pose.v, s.tau);
  EXPECT_LT((s.lambda - acc.lambda).cwiseAbs().maxCoeff(), 1e-9 * (1 + acc.lambda.norm()));
}

TEST_P(EveryFormulation, ResidualAndJacobianDoNotAllocate) {
  const Fixture f = fixture();
  std::mt19937 rng(14);
  const auto [y, yp] = f.random_state(rng);
  const int n = f.formulation->size();
  Eigen::VectorXd r(n);
  Eigen::MatrixXd J(n, n);
  const long before = g_allocations.load();
  f.formulation->residual(0.2, y.data(), yp.data(), r.data());
  f.formulation->jacobian(0.2, y.data(), yp.data(), 10.0, J);
  f.formulation->input_power(0.2, y.data());
  EXPECT_EQ(g_allocations.load() - before, 0);
}

TEST(DrivePath, ResidualJacobianRootsAndPowerDoNotAllocate) {
  // The default case's drives in position mode, tracking the planned cycle: the reference (the
  // trajectory's inverse dynamics), the loops, the gear and the limits' switching functions.
  for (const char* formulation : {"index1", "baumgarte", "ggl"}) {
    const CaseConfig config =
        load_case(test::source_path("cases/pick-and-place.toml"), {std::string("solver.formulation=") + formulation});
    const Model model = build_model(config);
    const MechanicalPose pose = resolve_initial_pose(model, config.initial);
    const DriveSystem drives(model, config.drive, config.trajectory, pose.q);
    const ActuatorState state = drives.initial_state();
    const auto f = make_formulation(model, {drives, state}, config.solver);
    const InitialValues iv = f->initial_values(pose, 0.0);
    const int n = f->size();
    Eigen::VectorXd r(n), g(std::max(1, f->root_count()));
    Eigen::MatrixXd J(n, n);
    for (const double t : {0.1, 0.1, 0.37}) {  // a new time recomputes the reference
      const long before = g_allocations.load();
      f->residual(t, iv.y.data(), iv.yp.data(), r.data());
      f->jacobian(t, iv.y.data(), iv.yp.data(), 10.0, J);
      f->roots(t, iv.y.data(), g.data());
      f->input_power(t, iv.y.data());
      EXPECT_EQ(g_allocations.load() - before, 0) << formulation << " at t = " << t;
    }
  }
}

TEST(Baumgarte, ConstraintRowsAddTheStabilisationTerms) {
  // baumgarte - index1 in the constraint rows = 2 alpha G v + beta^2 g.
  const Fixture a(Variant::lumped, FormulationKind::index1), b(Variant::lumped, FormulationKind::baumgarte);
  std::mt19937 rng(15);
  for (int trial = 0; trial < 5; ++trial) {
    const auto [y, yp] = a.random_state(rng);
    Eigen::VectorXd ra(15), rb(15);
    a.formulation->residual(0.0, y.data(), yp.data(), ra.data());
    b.formulation->residual(0.0, y.data(), yp.data(), rb.data());
    const Vec6 q = y.segment<6>(0), v = y.segment<6>(6);
    const Vec3 expected = 2 * 7.0 * constraint_jacobian(a.model, q) * v + 11.0 * 11.0 * constraint(a.model, q);
    EXPECT_LT((rb.tail<3>() - ra.tail<3>() - expected).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ((rb.head<12>() - ra.head<12>()).cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(Index1, SeedResidualReproducesReportEquations57To62) {
  // eqs. 57-62 transcribed from the report (eq. 52's slip corrected: Zp cos phi, not Zp L1 cos phi),
  // written in the form LHS - RHS = 0 with the report's symbols.
  const Fixture f(Variant::seed, FormulationKind::index1);
  const Model& m = f.model;
  std::mt19937 rng(13);
  for (int trial = 0; trial < 10; ++trial) {
    const auto [y, yp] = f.random_state(rng);
    const double t = 0.11 * trial;
    Eigen::VectorXd r(15);
    ASSERT_TRUE(f.formulation->residual(t, y.data(), yp.data(), r.data()));
    const double Xp = y[0], Yp = y[1], Zp = y[2];
    const double mp3 = m.mp + 3 * m.chains[0].m2, g = m.gravity;
    const Eigen::Map<const Vec3> lam(y.data() + 12);
    const Vec3 tau = f.input.torques(f.state, t, y.segment<6>(0), y.segment<6>(6), nullptr);
    double sx = 0, sy = 0, sz = 0;
    for (int i = 0; i < 3; ++i) {
      const double th = 2 * M_PI * i / 3, ph = y[3 + i];
      sx += 2 * lam[i] * (Xp - (m.chains[0].r + m.chains[0].L1 * std::cos(ph)) * std::cos(th));
      sy += 2 * lam[i] * (Yp - (m.chains[0].r + m.chains[0].L1 * std::cos(ph)) * std::sin(th));
      sz += 2 * lam[i] * (Zp + m.chains[0].L1 * std::sin(ph));
    }
    EXPECT_NEAR(r[6], mp3 * yp[6 + 0] - (0 + sx), 1e-11);            // eq. 57, Fpx = 0
    EXPECT_NEAR(r[7], mp3 * yp[6 + 1] - (0 + sy), 1e-11);            // eq. 58
    EXPECT_NEAR(r[8], mp3 * yp[6 + 2] + mp3 * g - (0 + sz), 1e-11);  // eq. 59
    for (int i = 0; i < 3; ++i) {                                    // eqs. 60-62
      const double th = 2 * M_PI * i / 3, ph = y[3 + i];
      const double lhs = (m.chains[0].m1 / 3 + m.chains[0].m2) * m.chains[0].L1 * m.chains[0].L1 * yp[9 + i] +
                         (m.chains[0].m1 / 2 + m.chains[0].m2) * g * m.chains[0].L1 * std::cos(ph);
      const double rhs =
          tau[i] + 2 * lam[i] * m.chains[0].L1 *
                       ((Xp * std::cos(th) + Yp * std::sin(th) - m.chains[0].r) * std::sin(ph) + Zp * std::cos(ph));
      EXPECT_NEAR(r[9 + i], lhs - rhs, 1e-11) << "eq. " << 60 + i;
    }
  }
}

TEST(Index1, SeedResidualOfAnAsymmetricRobotIsTheReportEquationsChainByChain) {
  // eqs. 57-62 with each chain's own L1_i, r_i = rA_i - rB_i, theta_i, m2_i and I1_i (the report
  // writes I1 = m1 L1^2 / 3; this robot's I1_i are given), summed over the chains where the
  // report multiplies by 3.
  const Fixture f(Variant::seed, FormulationKind::index1, true);
  const Model& m = f.model;
  ASSERT_FALSE(m.symmetric);
  std::mt19937 rng(14);
  for (int trial = 0; trial < 10; ++trial) {
    const auto [y, yp] = f.random_state(rng);
    const double t = 0.13 * trial;
    Eigen::VectorXd r(15);
    ASSERT_TRUE(f.formulation->residual(t, y.data(), yp.data(), r.data()));
    const double Xp = y[0], Yp = y[1], Zp = y[2], g = m.gravity;
    const double platform = m.mp + m.chains[0].m2 + m.chains[1].m2 + m.chains[2].m2;
    const Eigen::Map<const Vec3> lam(y.data() + 12);
    const Vec3 tau = f.input.torques(f.state, t, y.segment<6>(0), y.segment<6>(6), nullptr);
    double sx = 0, sy = 0, sz = 0;
    for (int i = 0; i < 3; ++i) {
      const Chain& c = m.chains[i];
      const double th = test::asymmetric_robot().chain_angles[i], ph = y[3 + i];
      sx += 2 * lam[i] * (Xp - (c.rA - c.rB + c.L1 * std::cos(ph)) * std::cos(th));
      sy += 2 * lam[i] * (Yp - (c.rA - c.rB + c.L1 * std::cos(ph)) * std::sin(th));
      sz += 2 * lam[i] * (Zp + c.L1 * std::sin(ph));
    }
    EXPECT_NEAR(r[6], platform * yp[6] - sx, 1e-11);
    EXPECT_NEAR(r[7], platform * yp[7] - sy, 1e-11);
    EXPECT_NEAR(r[8], platform * yp[8] + platform * g - sz, 1e-11);
    for (int i = 0; i < 3; ++i) {
      const Chain& c = m.chains[i];
      const double th = test::asymmetric_robot().chain_angles[i], ph = y[3 + i];
      const double lhs = (c.I1 + c.m2 * c.L1 * c.L1) * yp[9 + i] + (c.m1 / 2 + c.m2) * g * c.L1 * std::cos(ph);
      const double rhs =
          tau[i] + 2 * lam[i] * c.L1 *
                       ((Xp * std::cos(th) + Yp * std::sin(th) - (c.rA - c.rB)) * std::sin(ph) + Zp * std::cos(ph));
      EXPECT_NEAR(r[9 + i], lhs - rhs, 1e-11) << "chain " << i + 1;
    }
    // The constraint rows: g_i'' along q(s) = q + s v + s^2 a / 2, from g_i = |p - B_i|^2 - L2_i^2
    // written with the chain's own numbers.
    const Vec6 q = y.segment<6>(0), v = y.segment<6>(6), a = yp.segment<6>(6);
    for (int i = 0; i < 3; ++i) {
      const Chain& c = m.chains[i];
      const double th = test::asymmetric_robot().chain_angles[i];
      auto gi = [&](double s) {
        const Vec6 x = q + s * v + 0.5 * s * s * a;
        const double radial = c.rA - c.rB + c.L1 * std::cos(x[3 + i]);
        const Vec3 B(radial * std::cos(th), radial * std::sin(th), -c.L1 * std::sin(x[3 + i]));
        return (x.head<3>() - B).squaredNorm() - c.L2 * c.L2;
      };
      const double h = 1e-4, second = (gi(h) - 2 * gi(0) + gi(-h)) / (h * h);
      EXPECT_NEAR(r[12 + i], second, 1e-6 * (1 + std::abs(second))) << "chain " << i + 1;
    }
  }
}

TEST(Projection, MovesTheStateBackOntoBothConstraints) {
  Fixture f(Variant::rod, FormulationKind::projection);
  const MechanicalPose pose{f.home, velocity_from_platform(f.model, f.home, Vec3(0.2, 0.1, 0.0))};
  InitialValues iv = f.formulation->initial_values(pose, 0.0);
  Eigen::VectorXd y = iv.y, yp = iv.yp;
  EXPECT_FALSE(f.formulation->project(0.0, y, yp));  // on the manifold: nothing to do
  y.segment<3>(0) += Vec3(1e-4, -2e-4, 1e-4);
  y.segment<3>(6) += Vec3(1e-3, 0, -1e-3);
  ASSERT_TRUE(f.formulation->project(0.0, y, yp));
  const Vec6 q = y.segment<6>(0), v = y.segment<6>(6);
  EXPECT_LT(constraint(f.model, q).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((constraint_jacobian(f.model, q) * v).cwiseAbs().maxCoeff(), 1e-15);
  Eigen::VectorXd r(15);
  f.formulation->residual(0.0, y.data(), yp.data(), r.data());
  EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-10);  // and the new (y, y') is consistent
}

}  // namespace
}  // namespace deltasim
