// Index-1 formulation: the analytic Jacobian against central differences at random states for
// every variant, the sparsity pattern, the report's eqs. 57-62 for variant `seed`, and no
// allocation in the residual or the Jacobian.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "deltasim/formulation/index1.hpp"
#include "deltasim/formulation/initial_state.hpp"
#include "deltasim/model/kinematics.hpp"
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

using L = Index1Layout;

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

struct Fixture {
  Model model;
  Vec6 home;
  TorqueInput input;
  SolverConfig solver;
  Index1Formulation formulation;
  explicit Fixture(Variant v)
      : model(test::report_model(v)),
        home(*pose_from_angles(model, Vec3(0.5, 0.5, 0.5))),
        input(model, pd_input(), home),
        formulation(model, input, solver) {}
};

Eigen::VectorXd random_state(std::mt19937& rng, const Model& m, double scale) {
  Eigen::VectorXd y(L::size);
  y.segment<6>(L::q) = test::random_pose(m, rng) + test::random_vector6(rng, 0.01);
  y.segment<6>(L::v) = test::random_vector6(rng, scale);
  y.segment<3>(L::lambda) = test::random_vector6(rng, 5.0).head<3>();
  return y;
}

class Index1Variant : public ::testing::TestWithParam<Variant> {};
INSTANTIATE_TEST_SUITE_P(Variants, Index1Variant, ::testing::Values(Variant::seed, Variant::lumped, Variant::rod),
                         [](const auto& p) { return std::string(to_string(p.param)); });

TEST_P(Index1Variant, JacobianMatchesCentralDifferences) {
  Fixture f(GetParam());
  std::mt19937 rng(11);
  const int n = f.formulation.size();
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd y = random_state(rng, f.model, 2.0);
    const Eigen::VectorXd yp = random_state(rng, f.model, 5.0);
    const double cj = std::pow(10.0, std::uniform_real_distribution<double>(0, 5)(rng));
    const double t = 0.37 * trial;
    Eigen::MatrixXd J(n, n);
    f.formulation.jacobian(t, y.data(), yp.data(), cj, J);
    for (int k = 0; k < n; ++k) {
      // d/dy_k + cj d/dy'_k in one central difference along (e_k, cj e_k).
      const double h = 1e-7;
      Eigen::VectorXd ya = y, yb = y, ypa = yp, ypb = yp, ra(n), rb(n);
      ya[k] += h;
      yb[k] -= h;
      ypa[k] += cj * h;
      ypb[k] -= cj * h;
      f.formulation.residual(t, ya.data(), ypa.data(), ra.data());
      f.formulation.residual(t, yb.data(), ypb.data(), rb.data());
      const Eigen::VectorXd fd = (ra - rb) / (2 * h);
      const double scale = 1.0 + fd.cwiseAbs().maxCoeff();
      EXPECT_LT((J.col(k) - fd).cwiseAbs().maxCoeff(), 2e-6 * scale)
          << "column " << f.formulation.component_name(k) << " trial " << trial << "\nanalytic " << J.col(k).transpose()
          << "\nfd       " << fd.transpose();
    }
  }
}

TEST_P(Index1Variant, NonzerosStayInsideThePattern) {
  Fixture f(GetParam());
  std::mt19937 rng(12);
  const SparsityPattern& p = f.formulation.pattern();
  const int n = f.formulation.size();
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> in_pattern = Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>::Constant(n, n, false);
  for (int c = 0; c < n; ++c)
    for (long k = p.column_start[c]; k < p.column_start[c + 1]; ++k) in_pattern(p.row_index[k], c) = true;
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd y = random_state(rng, f.model, 2.0), yp = random_state(rng, f.model, 5.0);
    Eigen::MatrixXd J(n, n);
    f.formulation.jacobian(0.1, y.data(), yp.data(), 50.0, J);
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c)
        if (!in_pattern(r, c)) {
          EXPECT_EQ(J(r, c), 0.0) << r << "," << c;
        }
  }
  // 78 structural nonzeros for the diagonal mass matrix, 18 more for rod's coupling.
  EXPECT_EQ(p.nonzeros(), GetParam() == Variant::rod ? 96 : 78);
}

TEST(Index1, SeedResidualReproducesReportEquations57To62) {
  // eqs. 57-62 transcribed from the report (eq. 52's slip corrected: Zp cos phi, not Zp L1 cos phi),
  // written in the form LHS - RHS = 0 with the report's symbols.
  Fixture f(Variant::seed);
  const Model& m = f.model;
  std::mt19937 rng(13);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd y = random_state(rng, m, 2.0), yp = random_state(rng, m, 5.0);
    const double t = 0.11 * trial;
    Eigen::VectorXd r(L::size);
    ASSERT_TRUE(f.formulation.residual(t, y.data(), yp.data(), r.data()));
    const double Xp = y[0], Yp = y[1], Zp = y[2];
    const double mp3 = m.mp + 3 * m.m2, g = m.gravity;
    const Eigen::Map<const Vec3> lam(y.data() + L::lambda);
    const Vec3 tau = f.input.torques(t, y.segment<6>(L::q), y.segment<6>(L::v));
    double sx = 0, sy = 0, sz = 0;
    for (int i = 0; i < 3; ++i) {
      const double th = 2 * M_PI * i / 3, ph = y[3 + i];
      sx += 2 * lam[i] * (Xp - (m.r + m.L1 * std::cos(ph)) * std::cos(th));
      sy += 2 * lam[i] * (Yp - (m.r + m.L1 * std::cos(ph)) * std::sin(th));
      sz += 2 * lam[i] * (Zp + m.L1 * std::sin(ph));
    }
    EXPECT_NEAR(r[6], mp3 * yp[6 + 0] - (0 + sx), 1e-11);                // eq. 57, Fpx = 0
    EXPECT_NEAR(r[7], mp3 * yp[6 + 1] - (0 + sy), 1e-11);                // eq. 58
    EXPECT_NEAR(r[8], mp3 * yp[6 + 2] + mp3 * g - (0 + sz), 1e-11);      // eq. 59
    for (int i = 0; i < 3; ++i) {                                        // eqs. 60-62
      const double th = 2 * M_PI * i / 3, ph = y[3 + i];
      const double lhs = (m.m1 / 3 + m.m2) * m.L1 * m.L1 * yp[9 + i] + (m.m1 / 2 + m.m2) * g * m.L1 * std::cos(ph);
      const double rhs = tau[i] + 2 * lam[i] * m.L1 *
                                      ((Xp * std::cos(th) + Yp * std::sin(th) - m.r) * std::sin(ph) + Zp * std::cos(ph));
      EXPECT_NEAR(r[9 + i], lhs - rhs, 1e-11) << "eq. " << 60 + i;
    }
  }
}

TEST(Index1, ConsistentInitialValuesSatisfyEveryRow) {
  Fixture f(Variant::lumped);
  MechanicalPose pose{f.home, velocity_from_platform(f.model, f.home, Vec3(0.2, 0.1, 0.0))};
  const InitialValues iv = index1_initial_values(f.model, f.formulation, f.input, pose, 0.0);
  Eigen::VectorXd r(L::size);
  f.formulation.residual(0.0, iv.y.data(), iv.yp.data(), r.data());
  EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((constraint_jacobian(f.model, f.home) * iv.y.segment<6>(L::v)).norm(), 1e-14);
}

TEST(Index1, ResidualAndJacobianDoNotAllocate) {
  Fixture f(Variant::rod);
  std::mt19937 rng(14);
  const Eigen::VectorXd y = random_state(rng, f.model, 2.0), yp = random_state(rng, f.model, 5.0);
  Eigen::VectorXd r(L::size);
  Eigen::MatrixXd J(L::size, L::size);
  const long before = g_allocations.load();
  f.formulation.residual(0.2, y.data(), yp.data(), r.data());
  f.formulation.jacobian(0.2, y.data(), yp.data(), 10.0, J);
  f.formulation.input_power(0.2, y.data());
  EXPECT_EQ(g_allocations.load() - before, 0);
}

}  // namespace
}  // namespace deltasim
