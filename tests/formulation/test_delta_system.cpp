// The Delta on the mechanical-system core against the Delta's own fixed-size formulations: its
// derivatives against finite differences, the generic formulations' residual equal to the Delta's
// row by row (the multipliers negated, the core's sign), and a run of each path agreeing.
#include <gtest/gtest.h>

#include <random>
#include <tuple>

#include "deltasim/formulation/make_formulation.hpp"
#include "deltasim/formulation/system_formulation.hpp"
#include "deltasim/model/delta_system.hpp"
#include "deltasim/model/derivative_check.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/statics.hpp"
#include "deltasim/model/torque_input.hpp"
#include "deltasim/simulation/simulate_system.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

InputConfig constant_torques(const Vec3& tau) {
  InputConfig in;
  for (int i = 0; i < 3; ++i) {
    in.motors[i].kind = InputKind::constant;
    in.motors[i].torque = tau[i];
  }
  return in;
}

using Robot = std::tuple<Variant, bool>;  // (variant, each chain its own geometry)
class DeltaOnTheCore : public ::testing::TestWithParam<Robot> {
 protected:
  static Model model() {
    const auto [variant, asymmetric] = GetParam();
    return asymmetric ? test::asymmetric_model(variant) : test::report_model(variant);
  }
};
INSTANTIATE_TEST_SUITE_P(Variants, DeltaOnTheCore,
                         ::testing::Combine(::testing::Values(Variant::seed, Variant::lumped, Variant::rod),
                                            ::testing::Bool()),
                         [](const auto& p) {
                           return std::string(to_string(std::get<0>(p.param))) +
                                  (std::get<1>(p.param) ? "_asymmetric" : "_symmetric");
                         });

TEST_P(DeltaOnTheCore, DerivativesMatchFiniteDifferences) {
  const Model m = model();
  std::mt19937 rng(41);
  const DeltaSystem system(m, Vec3(0.5, -1.0, 2.0), *pose_from_angles(m, Vec3(0.5, 0.5, 0.5)), Vec6::Zero());
  for (int trial = 0; trial < 5; ++trial) {
    const Vec6 q = test::random_pose(m, rng) + test::random_vector6(rng, 0.01);
    const Eigen::VectorXd v = test::random_vector6(rng, 2.0), a = test::random_vector6(rng, 5.0);
    const Eigen::VectorXd lambda = test::random_vector6(rng, 5.0).head<3>();
    for (const DerivativeError& e : derivative_errors(system, 0.0, q, v, a, lambda))
      EXPECT_LT(e.error, 1e-6) << e.what << ", trial " << trial;
  }
}

TEST_P(DeltaOnTheCore, GenericResidualIsTheDeltasRowByRow) {
  const Model m = model();
  const Vec3 tau(0.5, -1.0, 2.0);
  const Vec6 home = *pose_from_angles(m, Vec3(0.5, 0.5, 0.5));
  const TorqueInput input(m, constant_torques(tau), home);
  ActuatorState state = input.initial_state();
  const DeltaSystem system(m, tau, home, Vec6::Zero());
  std::mt19937 rng(42);
  for (const FormulationKind kind : {FormulationKind::index1, FormulationKind::baumgarte, FormulationKind::ggl}) {
    SolverConfig solver;
    solver.formulation = kind;
    const auto delta = make_formulation(m, {input, state}, solver);
    const SystemFormulation generic(system, solver);
    ASSERT_EQ(delta->size(), generic.size());
    for (int trial = 0; trial < 5; ++trial) {
      const int n = delta->size();
      Eigen::VectorXd y(n), yp(n);
      y.head<6>() = test::random_pose(m, rng) + test::random_vector6(rng, 0.01);
      for (int k = 6; k < n; ++k) y[k] = std::uniform_real_distribution<double>(-3, 3)(rng);
      for (int k = 0; k < n; ++k) yp[k] = std::uniform_real_distribution<double>(-3, 3)(rng);
      Eigen::VectorXd flipped = y;  // the core's multipliers (and ggl's mu) are the Delta's negated
      flipped.tail(n - 12) *= -1.0;
      Eigen::VectorXd rd(n), rg(n);
      ASSERT_TRUE(delta->residual(0.1, y.data(), yp.data(), rd.data()));
      ASSERT_TRUE(generic.residual(0.1, flipped.data(), yp.data(), rg.data()));
      EXPECT_LT((rd - rg).cwiseAbs().maxCoeff(), 1e-11 * (1 + rd.cwiseAbs().maxCoeff()))
          << to_string(kind) << ", trial " << trial << "\ndelta   " << rd.transpose() << "\ngeneric " << rg.transpose();
    }
  }
}

TEST(DeltaOnTheCore, EnergyCountsTheExternalForce) {
  Model m = test::asymmetric_model(Variant::rod);
  m.external_force = Vec3(2.0, -1.0, 3.0);
  const Vec6 home = *pose_from_angles(m, Vec3(0.5, 0.5, 0.5));
  SolverConfig solver;
  solver.formulation = FormulationKind::ggl;
  solver.rtol = 1e-10;
  const SystemRun run = simulate_system(DeltaSystem(m, Vec3(0.5, -0.2, 0.1), home, Vec6::Zero()), solver, 0.3, 0.01);
  ASSERT_TRUE(run.complete) << run.failure;
  EXPECT_LT(run.max_energy_error, 1e-8);
}

TEST(DeltaOnTheCore, ARunOnTheCoreFollowsTheDeltasOwn) {
  // The report's coast: hold torques, a push; both paths at rtol 1e-10 over 0.5 s.
  const Model m = test::report_model(Variant::lumped);
  const Vec6 home = *pose_from_angles(m, Vec3(0.5, 0.5, 0.5));
  const Vec6 v0 = velocity_from_platform(m, home, Vec3(0.2, 0.1, 0.0));
  const Vec3 tau = static_equilibrium(m, home).torque;
  SolverConfig solver;
  solver.formulation = FormulationKind::index1;
  solver.rtol = 1e-10;
  const SystemRun core = simulate_system(DeltaSystem(m, tau, home, v0), solver, 0.5, 0.05);
  ASSERT_TRUE(core.complete) << core.failure;
  CaseConfig c;
  c.robot = test::report_robot();
  c.initial.phi = Vec3Config{0.5, 0.5, 0.5};
  c.initial.platform_velocity = Vec3Config{0.2, 0.1, 0.0};
  c.input.motors.fill([] {
    MotorInputConfig hold;
    hold.kind = InputKind::hold;
    return hold;
  }());
  c.solver = solver;
  c.simulation.duration = 0.5;
  c.output.interval = 0.05;
  test::Recorder rec;
  ASSERT_TRUE(simulate(c, &rec).complete);
  ASSERT_EQ(rec.samples.size(), core.time.size());
  for (std::size_t k = 0; k < rec.samples.size(); ++k) {
    const auto row = static_cast<Eigen::Index>(k);
    EXPECT_LT((rec.samples[k].q - core.q.row(row).transpose()).cwiseAbs().maxCoeff(), 1e-8) << "t = " << core.time[k];
    EXPECT_LT((rec.samples[k].lambda + core.lambda.row(row).transpose()).cwiseAbs().maxCoeff(), 1e-5)
        << "t = " << core.time[k];
  }
  EXPECT_LT(core.max_energy_error, 1e-8);
}

}  // namespace
}  // namespace deltasim
