// Andrews' squeezing mechanism on the mechanical-system core: every analytic derivative against
// finite differences, the published initial values consistent, each formulation's Jacobian
// against central differences, energy conserved, and the solution at t = 0.03 against the test
// set's reference (mixed-error significant digits, as the test set reports them).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "deltasim/formulation/system_formulation.hpp"
#include "deltasim/model/andrews.hpp"
#include "deltasim/simulation/simulate_system.hpp"
#include "jacobian_check.hpp"

namespace deltasim {
namespace {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;

const AndrewsSqueezer kSystem;

Vector random_vector(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Vector x(n);
  for (auto& c : x) c = u(rng);
  return x;
}

/// Central differences of a vector function of q (or v) along each coordinate.
template <typename F>
Matrix jacobian_of(F f, const Vector& x, int rows, double h = 1e-7) {
  Matrix J(rows, x.size());
  for (int k = 0; k < x.size(); ++k) {
    Vector a = x, b = x;
    a[k] += h;
    b[k] -= h;
    J.col(k) = (f(a) - f(b)) / (2 * h);
  }
  return J;
}

double relative(const Matrix& analytic, const Matrix& fd) {
  return (analytic - fd).cwiseAbs().maxCoeff() / (1.0 + fd.cwiseAbs().maxCoeff());
}

TEST(Andrews, EveryAnalyticDerivativeMatchesFiniteDifferences) {
  std::mt19937 rng(31);
  for (int trial = 0; trial < 10; ++trial) {
    const Vector q = kSystem.initial_state().q + random_vector(rng, 7, 0.5);
    const Vector v = random_vector(rng, 7, 100.0), a = random_vector(rng, 7, 1e4), w = random_vector(rng, 7, 1.0);
    const Vector lambda = random_vector(rng, 6, 100.0);
    Matrix out(7, 7), out6(6, 7), G(6, 7);
    auto Ma = [&](const Vector& x) {
      Matrix M(7, 7);
      kSystem.mass_matrix(x, M);
      return Vector(M * a);
    };
    kSystem.mass_times_accel_dq(q, a, out);
    EXPECT_LT(relative(out, jacobian_of(Ma, q, 7)), 1e-7) << "d(M a)/dq, trial " << trial;
    auto f_of_q = [&](const Vector& x) {
      Vector f(7);
      kSystem.forces(0.0, x, v, f);
      return f;
    };
    auto f_of_v = [&](const Vector& x) {
      Vector f(7);
      kSystem.forces(0.0, q, x, f);
      return f;
    };
    kSystem.forces_dq(0.0, q, v, out);
    EXPECT_LT(relative(out, jacobian_of(f_of_q, q, 7)), 1e-7) << "df/dq, trial " << trial;
    kSystem.forces_dv(0.0, q, v, out);
    EXPECT_LT(relative(out, jacobian_of(f_of_v, v, 7, 1e-4)), 1e-7) << "df/dv, trial " << trial;
    auto g_of = [&](const Vector& x) {
      Vector g(6);
      kSystem.constraint(x, g);
      return g;
    };
    kSystem.constraint_jacobian(q, G);
    EXPECT_LT(relative(G, jacobian_of(g_of, q, 6)), 1e-8) << "G = dg/dq, trial " << trial;
    auto Gw = [&](const Vector& x) {
      Matrix Gx(6, 7);
      kSystem.constraint_jacobian(x, Gx);
      return Vector(Gx * w);
    };
    kSystem.constraint_jacobian_dq(q, w, out6);
    EXPECT_LT(relative(out6, jacobian_of(Gw, q, 6)), 1e-8) << "d(G w)/dq, trial " << trial;
    auto Gtl = [&](const Vector& x) {
      Matrix Gx(6, 7);
      kSystem.constraint_jacobian(x, Gx);
      return Vector(Gx.transpose() * lambda);
    };
    kSystem.constraint_transpose_dq(q, lambda, out);
    EXPECT_LT(relative(out, jacobian_of(Gtl, q, 7)), 1e-8) << "d(G^T lambda)/dq, trial " << trial;
    // (dG/dt) v = d/ds [G(q + s v) v] at s = 0.
    Vector b(6);
    kSystem.constraint_bias(q, v, b);
    const double h = 1e-7;
    Matrix Ga(6, 7), Gb(6, 7);
    kSystem.constraint_jacobian(q + h * v, Ga);
    kSystem.constraint_jacobian(q - h * v, Gb);
    EXPECT_LT(relative(b, (Ga - Gb) * v / (2 * h)), 1e-7) << "(dG/dt) v, trial " << trial;
    auto b_of_q = [&](const Vector& x) {
      Vector bx(6);
      kSystem.constraint_bias(x, v, bx);
      return bx;
    };
    auto b_of_v = [&](const Vector& x) {
      Vector bx(6);
      kSystem.constraint_bias(q, x, bx);
      return bx;
    };
    kSystem.constraint_bias_dq(q, v, out6);
    EXPECT_LT(relative(out6, jacobian_of(b_of_q, q, 6)), 1e-7) << "d((dG/dt) v)/dq, trial " << trial;
    kSystem.constraint_bias_dv(q, v, out6);
    EXPECT_LT(relative(out6, jacobian_of(b_of_v, v, 6, 1e-4)), 1e-7) << "d((dG/dt) v)/dv, trial " << trial;
  }
}

TEST(Andrews, PublishedInitialValuesAreConsistent) {
  const MechanicalSystem::State s = kSystem.initial_state();
  Vector g(6);
  kSystem.constraint(s.q, g);
  EXPECT_LT(g.cwiseAbs().maxCoeff(), 1e-15);
  SolverConfig solver;
  solver.formulation = FormulationKind::index1;
  const SystemFormulation f(kSystem, solver);
  Vector y, yp;
  f.initial_values(0.0, s.q, s.v, y, yp);
  // The accelerations and multipliers the saddle-point solve gives are the test set's.
  const Vector a0 = andrews_initial_acceleration(), lambda0 = andrews_initial_multipliers();
  for (int k = 0; k < 7; ++k) EXPECT_NEAR(yp[7 + k], a0[k], 1e-9 * (1 + std::abs(a0[k]))) << "a" << k + 1;
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(y[14 + k], lambda0[k], 1e-9 * (1 + std::abs(lambda0[k]))) << "lambda" << k + 1;
}

class AndrewsFormulation : public ::testing::TestWithParam<FormulationKind> {};
INSTANTIATE_TEST_SUITE_P(All, AndrewsFormulation,
                         ::testing::Values(FormulationKind::index1, FormulationKind::baumgarte,
                                           FormulationKind::projection, FormulationKind::ggl),
                         [](const auto& p) { return std::string(to_string(p.param)); });

TEST_P(AndrewsFormulation, JacobianMatchesCentralDifferencesAndStaysInThePattern) {
  SolverConfig solver;
  solver.formulation = GetParam();
  solver.baumgarte_alpha = 7.0;
  solver.baumgarte_beta = 11.0;
  const SystemFormulation f(kSystem, solver);
  std::mt19937 rng(32);
  const SparsityPattern& p = f.pattern();
  for (int trial = 0; trial < 6; ++trial) {
    Vector y = random_vector(rng, f.size(), 1.0), yp = random_vector(rng, f.size(), 1.0);
    y.head(7) += kSystem.initial_state().q;
    y.segment(7, 7) *= 50.0;
    yp.segment(7, 7) *= 1e3;
    const double cj = std::pow(10.0, std::uniform_real_distribution<double>(0, 5)(rng));
    test::expect_jacobian_matches_central_differences(f, 0.0, y, yp, cj, "trial " + std::to_string(trial));
    Matrix J(f.size(), f.size());
    f.jacobian(0.0, y.data(), yp.data(), cj, J);
    for (int c = 0; c < f.size(); ++c)
      for (int r = 0; r < f.size(); ++r) {
        bool in = false;
        for (long k = p.column_start[c]; k < p.column_start[c + 1]; ++k) in = in || p.row_index[k] == r;
        if (!in) {
          EXPECT_EQ(J(r, c), 0.0) << r << "," << c;
        }
      }
  }
}

TEST_P(AndrewsFormulation, EndsExactlyAtTheDurationAndConservesEnergy) {
  SolverConfig solver;
  solver.formulation = GetParam();
  solver.rtol = 1e-9;
  // ggl's index-2 multipliers: Newton's corrections grow like 1/h, and this mechanism's steps are
  // microseconds (cases/andrews.toml sets the same).
  solver.atol_index2_multiplier = 1e-2;
  const SystemRun run = simulate_system(kSystem, solver, 0.03, 1e-3);
  ASSERT_TRUE(run.complete) << run.failure;
  EXPECT_EQ(run.t_end, 0.03);
  EXPECT_EQ(run.time.size(), 31u);
  // E = T + c0 (L - l0)^2 / 2 - mom beta; it runs to about 4e-2 J.
  EXPECT_LT(run.max_energy_error, 1e-6);
}

/// -log10 of the mixed error |y - y_ref| / (1 + |y_ref|): the test set's significant digits.
double mixed_digits(double y, double reference) { return -std::log10(std::abs(y - reference) / (1 + std::abs(reference))); }

TEST(Andrews, SolutionAtTheEndMatchesTheTestSetReference) {
  SolverConfig solver;
  solver.formulation = FormulationKind::index1;
  solver.rtol = 1e-10;
  const SystemRun run = simulate_system(kSystem, solver, 0.03, 1e-3);
  ASSERT_TRUE(run.complete) << run.failure;
  const auto& ref = andrews_reference_solution();
  const auto last = static_cast<Eigen::Index>(run.time.size() - 1);
  double worst = 100;
  for (int k = 0; k < 7; ++k) {
    worst = std::min(worst, mixed_digits(run.q(last, k), ref[k]));
    worst = std::min(worst, mixed_digits(run.v(last, k), ref[7 + k]));
  }
  EXPECT_GT(worst, 6.0) << "positions and velocities at t = 0.03";
  for (int k = 0; k < 6; ++k) EXPECT_GT(mixed_digits(run.lambda(last, k), ref[21 + k]), 4.0) << "lambda" << k + 1;
}

TEST(Andrews, MinimalAndArkodeAreRefusedWithTheReason) {
  SolverConfig solver;
  solver.formulation = FormulationKind::minimal;
  try {
    simulate_system(kSystem, solver, 0.03, 1e-3);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("formulation minimal is the Delta's task-space ODE"), std::string::npos) << e.what();
  }
  solver.formulation = FormulationKind::index1;
  solver.integrator = IntegratorKind::arkode;
  EXPECT_THROW(simulate_system(kSystem, solver, 0.03, 1e-3), std::invalid_argument);
}

}  // namespace
}  // namespace deltasim
