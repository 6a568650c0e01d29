// Andrews' squeezing mechanism on the mechanical-system core: every analytic derivative against
// finite differences, the published initial values consistent, each formulation's Jacobian
// against central differences, energy conserved, and the solution at t = 0.03 against the test
// set's reference (mixed-error significant digits, as the test set reports them).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "deltasim/formulation/system_formulation.hpp"
#include "deltasim/model/andrews.hpp"
#include "deltasim/model/derivative_check.hpp"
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

TEST(Andrews, EveryAnalyticDerivativeMatchesFiniteDifferences) {
  std::mt19937 rng(31);
  for (int trial = 0; trial < 10; ++trial) {
    const Vector q = kSystem.initial_state().q + random_vector(rng, 7, 0.5);
    const Vector v = random_vector(rng, 7, 100.0), a = random_vector(rng, 7, 1e4);
    for (const DerivativeError& e : derivative_errors(kSystem, 0.0, q, v, a, random_vector(rng, 6, 100.0)))
      EXPECT_LT(e.error, 1e-7) << e.what << ", trial " << trial;
  }
}

/// Andrews' squeezer with one derivative off by a small term: the check must see it.
class Miswritten final : public MechanicalSystem {
 public:
  explicit Miswritten(int which) : which_(which) {}
  std::string name() const override { return "miswritten"; }
  int coordinates() const override { return 7; }
  int constraints() const override { return 6; }
  std::string coordinate_name(int k) const override { return s_.coordinate_name(k); }
  std::string coordinate_unit(int k) const override { return s_.coordinate_unit(k); }
  std::string constraint_unit(int i) const override { return s_.constraint_unit(i); }
  void mass_matrix(const Vector& q, Matrix& M) const override { s_.mass_matrix(q, M); }
  void forces(double t, const Vector& q, const Vector& v, Vector& f) const override { s_.forces(t, q, v, f); }
  void constraint(const Vector& q, Vector& g) const override { s_.constraint(q, g); }
  void constraint_jacobian(const Vector& q, Matrix& G) const override {
    s_.constraint_jacobian(q, G);
    if (which_ == 0) G(3, 4) *= 1.001;
  }
  void constraint_bias(const Vector& q, const Vector& v, Vector& b) const override {
    s_.constraint_bias(q, v, b);
    if (which_ == 1) b[2] *= 1.001;
  }
  void mass_times_accel_dq(const Vector& q, const Vector& a, Matrix& out) const override {
    s_.mass_times_accel_dq(q, a, out);
    if (which_ == 2) out(4, 3) *= 1.001;
  }
  void forces_dq(double t, const Vector& q, const Vector& v, Matrix& out) const override {
    s_.forces_dq(t, q, v, out);
    if (which_ == 3) out(2, 2) *= 1.001;
  }
  void forces_dv(double t, const Vector& q, const Vector& v, Matrix& out) const override { s_.forces_dv(t, q, v, out); }
  void constraint_transpose_dq(const Vector& q, const Vector& l, Matrix& out) const override {
    s_.constraint_transpose_dq(q, l, out);
  }
  void constraint_jacobian_dq(const Vector& q, const Vector& w, Matrix& out) const override {
    s_.constraint_jacobian_dq(q, w, out);
  }
  void constraint_bias_dq(const Vector& q, const Vector& v, Matrix& out) const override {
    s_.constraint_bias_dq(q, v, out);
  }
  State initial_state() const override { return s_.initial_state(); }

 private:
  AndrewsSqueezer s_;
  int which_;
};

TEST(DerivativeCheck, FindsAMiswrittenDerivative) {
  std::mt19937 rng(33);
  const Vector q = kSystem.initial_state().q + random_vector(rng, 7, 0.5), v = random_vector(rng, 7, 100.0);
  const Vector a = random_vector(rng, 7, 1e4), lambda = random_vector(rng, 6, 100.0);
  // Each slip shows in the derivatives it feeds; none shows elsewhere.
  const std::vector<std::vector<std::string>> flagged = {{"G = dg/dq", "d(G w)/dq", "d(G^T lambda)/dq", "(dG/dt) v"},
                                                         {"(dG/dt) v", "d((dG/dt) v)/dq", "d((dG/dt) v)/dv"},
                                                         {"d(M a)/dq"},
                                                         {"df/dq"}};
  for (int which = 0; which < 4; ++which) {
    std::vector<std::string> found;
    for (const DerivativeError& e : derivative_errors(Miswritten(which), 0.0, q, v, a, lambda))
      if (e.error > 1e-6) found.push_back(e.what);
    EXPECT_FALSE(found.empty()) << "slip " << which;
    for (const std::string& f : found)
      EXPECT_NE(std::find(flagged[which].begin(), flagged[which].end(), f), flagged[which].end())
          << f << ", slip " << which;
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
  for (int k = 0; k < 6; ++k)
    EXPECT_NEAR(y[14 + k], lambda0[k], 1e-9 * (1 + std::abs(lambda0[k]))) << "lambda" << k + 1;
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
double mixed_digits(double y, double reference) {
  return -std::log10(std::abs(y - reference) / (1 + std::abs(reference)));
}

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
    EXPECT_NE(std::string(e.what()).find("formulation minimal is the Delta's task-space ODE"), std::string::npos)
        << e.what();
  }
  solver.formulation = FormulationKind::index1;
  solver.integrator = IntegratorKind::arkode;
  EXPECT_THROW(simulate_system(kSystem, solver, 0.03, 1e-3), std::invalid_argument);
}

}  // namespace
}  // namespace deltasim
