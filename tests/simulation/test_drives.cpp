// Drives in the loop: the drive rows' analytic Jacobian against central differences in every
// mode and switching state, the electrical step response against its analytic solution, limit
// switching located at analytically known times, the position loop's tracking on the
// pick-and-place cycle, equilibrium at start, and the case-file rules for drives.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "deltasim/analysis/drift_study.hpp"
#include "deltasim/analysis/inverse_run.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/formulation/initial_state.hpp"
#include "deltasim/formulation/make_formulation.hpp"
#include "deltasim/model/drive.hpp"
#include "deltasim/model/drive_checks.hpp"
#include "deltasim/model/drive_system.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/simulation/simulate.hpp"
#include "jacobian_check.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

using test::Recorder;
using test::source_path;

CaseConfig default_case(const std::vector<std::string>& overrides = {}) {
  return load_case(source_path("cases/pick-and-place.toml"), overrides);
}

/// The report's robot at rest, drives in `mode`, no trajectory (the position loop holds).
CaseConfig drive_case(const std::string& mode, std::vector<std::string> overrides = {}) {
  std::vector<std::string> all = {"drive.mode=" + mode, "simulation.duration=0.05", "output.interval=1e-4",
                                  "solver.rtol=1e-9", "solver.formulation=index1"};
  all.insert(all.end(), overrides.begin(), overrides.end());
  return load_case(source_path("tests/simulation/drive-at-rest.toml"), all);
}

// ---- Jacobian ------------------------------------------------------------------------------

struct DriveJacobianCase {
  std::string name;
  std::vector<std::string> overrides;
  FormulationKind formulation;
  int forced_mode;  ///< switch every limit to this side before checking (0: free)
};

class DriveJacobian : public ::testing::TestWithParam<DriveJacobianCase> {};

std::vector<DriveJacobianCase> jacobian_cases() {
  std::vector<DriveJacobianCase> out;
  const std::vector<std::pair<std::string, std::vector<std::string>>> modes = {
      {"voltage",
       {"drive.mode=voltage", "drive.command.kind=sinusoid", "drive.command.amplitude=30",
        "drive.command.frequency=3"}},
      {"current", {"drive.mode=current", "drive.command.kind=ramp", "drive.command.slope=100"}},
      {"position", {"drive.mode=position"}},
      {"position_sampled", {"drive.mode=position", "drive.position_loop.sample_rate=1000"}},
      {"position_no_feedforward",
       {"drive.mode=position", "drive.position_loop.dynamics_feedforward=false",
        "drive.current_loop.back_emf_feedforward=false"}},
      {"position_rod", {"drive.mode=position", "model.variant=rod"}},
      {"position_seed", {"drive.mode=position", "model.variant=seed"}},
      // The windings' thermal states, with R(T_w) in the electrical rows.
      {"position_thermal", {"drive.mode=position", "drive.thermal=true", "drive.motor.winding_time_constant=0.3"}},
      {"voltage_thermal",
       {"drive.mode=voltage", "drive.thermal=true", "drive.command.kind=sinusoid", "drive.command.amplitude=30",
        "drive.command.frequency=3", "drive.ambient_temperature=60"}},
  };
  for (const auto& [name, o] : modes)
    for (FormulationKind f :
         {FormulationKind::index1, FormulationKind::baumgarte, FormulationKind::ggl, FormulationKind::minimal})
      for (int forced : {0, 1, -1})
        out.push_back({name + "_" + to_string(f) +
                           (forced == 0  ? "_free"
                            : forced > 0 ? "_upper"
                                         : "_lower"),
                       o, f, forced});
  return out;
}

INSTANTIATE_TEST_SUITE_P(All, DriveJacobian, ::testing::ValuesIn(jacobian_cases()),
                         [](const auto& p) { return p.param.name; });

TEST_P(DriveJacobian, MatchesCentralDifferencesAndStaysInThePattern) {
  const DriveJacobianCase& c = GetParam();
  std::vector<std::string> overrides = c.overrides;
  overrides.push_back(std::string("solver.formulation=") + to_string(c.formulation));
  const CaseConfig config = load_case(source_path("cases/pick-and-place.toml"), overrides);
  const Model model = build_model(config);
  const MechanicalPose pose = resolve_initial_pose(model, config.initial);
  const DriveSystem drives(model, config.drive, config.trajectory, pose.q);
  ActuatorState state = drives.initial_state();
  drives.sample(state, 0.0, pose.q, pose.v, nullptr);
  const auto formulation = make_formulation(model, {drives, state}, config.solver);
  const int n = formulation->size(), x0 = formulation->actuator_offset();
  ASSERT_EQ(n - x0, drives.state_count());
  if (c.forced_mode != 0) {
    // Drive every switching function through its limit on the forced side.
    std::vector<int> crossed(static_cast<std::size_t>(drives.root_count()), 0);
    for (std::size_t k = 0; k < crossed.size(); ++k)
      crossed[k] = (k % 2 == 0) == (c.forced_mode > 0) ? c.forced_mode : 0;
    std::vector<ActuatorEvent> events;
    ASSERT_TRUE(drives.switch_modes(state, 0.1, pose.q, pose.v, nullptr, crossed.data(), events));
    EXPECT_EQ(events.size(), crossed.size() / 2);
  }
  const SparsityPattern& p = formulation->pattern();
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> in_pattern =
      Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>::Constant(n, n, false);
  for (int col = 0; col < n; ++col)
    for (long k = p.column_start[col]; k < p.column_start[col + 1]; ++k) in_pattern(p.row_index[k], col) = true;

  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const InitialValues iv = formulation->initial_values(pose, 0.0);
  for (int trial = 0; trial < 6; ++trial) {
    Eigen::VectorXd y = iv.y, yp = iv.yp;
    const Vec6 q = test::random_pose(model, rng);
    y.head<6>() = q;
    for (int k = 6; k < n; ++k) y[k] += (k >= x0 ? 2.0 : 0.5) * u(rng);
    for (int k = 0; k < n; ++k) yp[k] += u(rng);
    const double t = 0.05 + 0.17 * trial, cj = std::pow(10.0, 1.0 + trial * 0.6);
    test::expect_jacobian_matches_central_differences(*formulation, t, y, yp, cj, "trial " + std::to_string(trial));
    Eigen::MatrixXd J(n, n);
    formulation->jacobian(t, y.data(), yp.data(), cj, J);
    for (int k = 0; k < n; ++k)
      for (int r = 0; r < n; ++r)
        if (!in_pattern(r, k)) {
          EXPECT_EQ(J(r, k), 0.0) << "outside the pattern: row " << r << " column " << formulation->component_name(k);
        }
  }
}

TEST(Drives, TheTaskSpaceOdesExplicitFormSolvesItsResidualAndItsImplicitPartsJacobianIsExact) {
  // ARKODE integrates y' = f(t, y) = f_mechanics + f_actuator: F(t, y, f(t, y)) must vanish, and
  // d f_actuator/dy (Newton's matrix) must match central differences, in every limit mode.
  for (const char* mode : {"voltage", "position", "position_sampled"}) {
    std::vector<std::string> o = {"solver.formulation=minimal"};
    if (std::string(mode) == "voltage")
      o.insert(o.end(), {"drive.mode=voltage", "drive.command.kind=sinusoid", "drive.command.amplitude=30",
                         "drive.command.frequency=3"});
    if (std::string(mode) == "position_sampled") o.push_back("drive.position_loop.sample_rate=1000");
    const CaseConfig config = load_case(source_path("cases/pick-and-place.toml"), o);
    const Model model = build_model(config);
    const MechanicalPose pose = resolve_initial_pose(model, config.initial);
    const DriveSystem drives(model, config.drive, config.trajectory, pose.q);
    ActuatorState state = drives.initial_state();
    drives.sample(state, 0.0, pose.q, pose.v, nullptr);
    const auto f = make_formulation(model, {drives, state}, config.solver);
    ASSERT_TRUE(f->has_explicit_form());
    const int n = f->size();
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const InitialValues iv = f->initial_values(pose, 0.0);
    for (int trial = 0; trial < 4; ++trial) {
      Eigen::VectorXd y = iv.y;
      y.head<3>() = test::random_pose(model, rng).head<3>();
      for (int k = 3; k < n; ++k) y[k] += u(rng);
      const double t = 0.07 + 0.2 * trial;
      Eigen::VectorXd all(n), mech(n), act(n), r(n);
      double power = NAN;
      ASSERT_TRUE(f->explicit_rhs(t, y.data(), all.data(), ImplicitSystem::RhsPart::all, &power));
      EXPECT_NEAR(power, f->input_power(t, y.data()), 1e-12 * (1 + std::abs(power))) << mode;
      ASSERT_TRUE(f->explicit_rhs(t, y.data(), mech.data(), ImplicitSystem::RhsPart::mechanics));
      ASSERT_TRUE(f->explicit_rhs(t, y.data(), act.data(), ImplicitSystem::RhsPart::actuator));
      EXPECT_LT((all - mech - act).lpNorm<Eigen::Infinity>(), 1e-12 * (1 + all.lpNorm<Eigen::Infinity>())) << mode;
      ASSERT_TRUE(f->residual(t, y.data(), all.data(), r.data()));
      EXPECT_LT(r.lpNorm<Eigen::Infinity>(), 1e-9 * (1 + all.lpNorm<Eigen::Infinity>())) << mode << " trial " << trial;
      Eigen::MatrixXd J(n, n), fd(n, n);
      f->actuator_rhs_jacobian(t, y.data(), J);
      for (int k = 0; k < n; ++k) {
        const double h = 1e-6 * (1 + std::abs(y[k]));
        Eigen::VectorXd yh = y, yl = y, fh(n), fl(n);
        yh[k] += h;
        yl[k] -= h;
        ASSERT_TRUE(f->explicit_rhs(t, yh.data(), fh.data(), ImplicitSystem::RhsPart::actuator));
        ASSERT_TRUE(f->explicit_rhs(t, yl.data(), fl.data(), ImplicitSystem::RhsPart::actuator));
        fd.col(k) = (fh - fl) / (2 * h);
      }
      EXPECT_LT((J - fd).lpNorm<Eigen::Infinity>(), 1e-5 * (1 + fd.lpNorm<Eigen::Infinity>()))
          << mode << " trial " << trial;
      EXPECT_EQ(J.topRows(6).lpNorm<Eigen::Infinity>(), 0.0);  // the mechanics are the explicit part
      // Without a continuous position loop the laws are pose-free: the implicit part is the
      // actuator at rest, independent of the pose and the motion.
      if (std::string(mode) != "position") {
        EXPECT_EQ(J.leftCols(6).lpNorm<Eigen::Infinity>(), 0.0) << mode;
      }
      // Affine where claimed (ARKODE then takes one Newton iteration per stage): a large step d
      // in every component moves f_actuator by J d exactly, to rounding.
      EXPECT_EQ(f->actuator_rhs_is_affine(), std::string(mode) != "position") << mode;
      if (f->actuator_rhs_is_affine()) {
        Eigen::VectorXd d(n), yd(n), fd_far(n);
        for (int k = 0; k < n; ++k) d[k] = 10.0 * u(rng);
        yd = y + d;
        ASSERT_TRUE(f->explicit_rhs(t, yd.data(), fd_far.data(), ImplicitSystem::RhsPart::actuator));
        EXPECT_LT((fd_far - act - J * d).lpNorm<Eigen::Infinity>(), 1e-12 * (1 + (J * d).lpNorm<Eigen::Infinity>()))
            << mode << " trial " << trial;
      }
    }
  }
}

TEST(Drives, InitialValuesAreConsistentInEveryMode) {
  for (const char* mode : {"voltage", "current", "position"}) {
    const CaseConfig config = default_case({std::string("drive.mode=") + mode});
    const Model model = build_model(config);
    const MechanicalPose pose = resolve_initial_pose(model, config.initial);
    const DriveSystem drives(model, config.drive, config.trajectory, pose.q);
    const ActuatorState state = drives.initial_state();
    const auto f = make_formulation(model, {drives, state}, config.solver);
    const InitialValues iv = f->initial_values(pose, 0.0);
    EXPECT_LT(iv.residual_norm, 1e-10) << mode;
  }
}

TEST(Drives, ReflectedInertiaIsAddedToEachArm) {
  const CaseConfig with = default_case(), without = default_case({"drive.mode=none", "input.kind=hold"});
  const DriveConfig& d = with.drive;
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(build_model(with).Jr[i], d.gearboxes[i].ratio * d.gearboxes[i].ratio * d.motors[i].rotor_inertia);
    EXPECT_EQ(build_model(without).Jr[i], 0.0);
  }
}

TEST(Drives, EveryFormulationAndIntegratorAgreesOnTheDefaultCycle) {
  // The task-space ODE carries the drive states on IDA and on ARKODE; all agree with the DAE
  // forms to well inside the case's integration error (~2e-5 rad at rtol 1e-5).
  struct Run {
    const char* formulation;
    const char* integrator;
  };
  std::vector<std::vector<Vec6>> q;
  for (const Run& r : {Run{"baumgarte", "ida"}, Run{"minimal", "ida"}, Run{"minimal", "arkode"}}) {
    Recorder rec;
    const RunSummary s = simulate(default_case({std::string("solver.formulation=") + r.formulation,
                                                std::string("solver.integrator=") + r.integrator}),
                                  &rec);
    ASSERT_TRUE(s.complete) << r.formulation << "/" << r.integrator << ": " << s.failure;
    if (std::string(r.formulation) == "minimal") {
      EXPECT_LT(s.max_constraint, 1e-14);
    }
    q.emplace_back();
    for (const Sample& x : rec.samples) q.back().push_back(x.q);
  }
  for (std::size_t k = 1; k < q.size(); ++k) {
    ASSERT_EQ(q[k].size(), q[0].size());
    double worst = 0;
    for (std::size_t j = 0; j < q[0].size(); ++j)
      worst = std::max(worst, (q[k][j].tail<3>() - q[0][j].tail<3>()).lpNorm<Eigen::Infinity>());
    EXPECT_LT(worst, 2e-5) << "run " << k;
  }
}

// ---- Electrical dynamics and switching -----------------------------------------------------------

TEST(Drives, VoltageStepGivesTheFirstOrderCurrentResponse) {
  // Without back-EMF the current obeys L di/dt = u - R i whatever the arm does:
  // i(t) = u/R (1 - exp(-R t / L)).
  Recorder rec;
  const RunSummary r = simulate(
      drive_case("voltage", {"drive.command.kind=step", "drive.command.value=5.0", "drive.motor.back_emf_constant=0",
                             "simulation.duration=0.005", "output.interval=1e-5"}),
      &rec);
  ASSERT_TRUE(r.complete) << r.failure;
  const MotorConfig m;  // defaults: R = 0.5 ohm, L = 0.5 mH
  double worst = 0;
  for (const Sample& s : rec.samples) {
    ASSERT_TRUE(s.drive);
    const double expected = 5.0 / m.resistance * (1.0 - std::exp(-m.resistance * s.t / m.inductance));
    for (int i = 0; i < 3; ++i) worst = std::max(worst, std::abs(s.current[i] - expected));
    EXPECT_DOUBLE_EQ(s.voltage[0], 5.0);
  }
  EXPECT_LT(worst, 1e-6);  // amperes, of a 10 A final value
  EXPECT_GT(rec.samples.back().current[0], 9.9);
}

TEST(Drives, BackEmfOpposesTheCurrent) {
  // With back-EMF the same balance holds with Ke N phi' subtracted: check the recorded current
  // against L di/dt = u - R i - Ke N phi'(t) integrated from the recorded rates.
  Recorder rec;
  const RunSummary r = simulate(drive_case("voltage", {"drive.command.kind=step", "drive.command.value=24.0",
                                                       "simulation.duration=0.05", "output.interval=1e-5"}),
                                &rec);
  ASSERT_TRUE(r.complete) << r.failure;
  const ArmDriveConfig d = drive_case("voltage").drive.arm(0);
  double i = 0, worst = 0, rate_seen = 0;
  for (std::size_t k = 1; k < rec.samples.size(); ++k) {
    const double dt = rec.samples[k].t - rec.samples[k - 1].t;
    // Trapezoid on the linear ODE, exact enough at 10 us steps against tau_e = 1 ms.
    const double e0 = d.motor.back_emf_constant * d.gearbox.ratio * rec.samples[k - 1].v[3];
    const double e1 = d.motor.back_emf_constant * d.gearbox.ratio * rec.samples[k].v[3];
    const double a = d.motor.resistance / d.motor.inductance;
    i = (i * (1 - 0.5 * a * dt) + 0.5 * dt * (2 * 24.0 - e0 - e1) / d.motor.inductance) / (1 + 0.5 * a * dt);
    worst = std::max(worst, std::abs(rec.samples[k].current[0] - i));
    rate_seen = std::max(rate_seen, std::abs(rec.samples[k].v[3]));
  }
  EXPECT_GT(rate_seen, 1.0);  // the arm did move: the back-EMF mattered
  EXPECT_LT(worst, 2e-3);     // amperes (the trapezoid's own error at 10 us)
}

TEST(Drives, CurrentLimitSwitchesWhereTheCommandCrossesIt) {
  // An ideal current source commanded 25 sin(2 pi 2 t) A, limited to 20 A: the limit engages
  // at asin(0.8) / w and releases at (pi - asin(0.8)) / w, then the lower one likewise.
  Recorder rec;
  const RunSummary r =
      simulate(drive_case("current", {"drive.command.kind=sinusoid", "drive.command.amplitude=25",
                                      "drive.command.frequency=2", "simulation.duration=0.5", "safety.serial_margin=0",
                                      "safety.parallel_margin=0", "drive.gearbox.ratio=2"}),
               &rec);
  ASSERT_TRUE(r.complete) << r.failure;
  const double w = 2 * std::numbers::pi * 2, s = std::asin(0.8);
  const std::vector<double> expected = {s / w, (std::numbers::pi - s) / w, (std::numbers::pi + s) / w,
                                        (2 * std::numbers::pi - s) / w};
  ASSERT_EQ(r.events.size(), 12u);  // four per motor
  for (int motor = 0; motor < 3; ++motor) {
    std::vector<ActuatorEvent> mine;
    for (const ActuatorEvent& e : r.events)
      if (e.motor == motor) mine.push_back(e);
    ASSERT_EQ(mine.size(), 4u);
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_NEAR(mine[k].t, expected[k], 1e-9) << "motor " << motor << " event " << k;
      EXPECT_EQ(mine[k].limit, ActuatorEvent::current);
      EXPECT_EQ(mine[k].engaged, k % 2 == 0);
      EXPECT_EQ(mine[k].side, k < 2 ? 1 : -1);
    }
  }
  for (const Sample& smp : rec.samples) EXPECT_LE(smp.current.cwiseAbs().maxCoeff(), 20.0 + 1e-12);
}

TEST(Drives, VoltageLimitEngagesAtTheRampCrossing) {
  // u(t) = 1000 t V limited to 48 V: the limit engages at t = 0.048 s.
  Recorder rec;
  const RunSummary r = simulate(
      drive_case("voltage", {"drive.command.kind=ramp", "drive.command.slope=1000", "simulation.duration=0.06"}), &rec);
  ASSERT_TRUE(r.complete) << r.failure;
  ASSERT_EQ(r.events.size(), 3u);
  for (const ActuatorEvent& e : r.events) {
    EXPECT_NEAR(e.t, 0.048, 1e-10);
    EXPECT_EQ(e.limit, ActuatorEvent::voltage);
    EXPECT_TRUE(e.engaged);
  }
  for (const Sample& s : rec.samples) EXPECT_LE(s.voltage.maxCoeff(), 48.0 + 1e-12);
  EXPECT_EQ(rec.samples.back().voltage[0], 48.0);
}

// ---- Gearbox efficiency by power direction ------------------------------------------------------

TEST(Gearbox, EfficiencyFollowsThePowerDirectionAndTheTorqueIsSmooth) {
  const ArmDriveConfig d = default_case().drive.arm(0);
  const double nk = d.gearbox.ratio * d.motor.torque_constant, eta = d.gearbox.efficiency;
  // Far from zero power: eta motoring, 1/eta back-driven.
  EXPECT_NEAR(gear_torque(d, 5.0, 2.0).value, eta * nk * 5.0, 1e-9);
  EXPECT_NEAR(gear_torque(d, 5.0, -2.0).value, nk * 5.0 / eta, 1e-9);
  EXPECT_NEAR(gear_torque(d, -5.0, 2.0).value, -nk * 5.0 / eta, 1e-9);
  EXPECT_DOUBLE_EQ(gear_torque(d, 5.0, 0.0).value, nk * 5.0);  // no power, no direction
  // The loss is never negative, anywhere in the (current, rate) plane, and its partials are the
  // central differences' (also through zero power, where the efficiency changes over).
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> current(-10, 10), rate(-0.02, 0.02);
  for (int k = 0; k < 2000; ++k) {
    const double i = current(rng), w = k % 2 ? rate(rng) : 100 * rate(rng);
    EXPECT_GE(gear_loss(d, i, w), 0.0) << i << " A, " << w << " rad/s";
    const DriveTorque g = gear_torque(d, i, w);
    const double h = 1e-6;
    EXPECT_NEAR(g.d_current, (gear_torque(d, i + h, w).value - gear_torque(d, i - h, w).value) / (2 * h),
                1e-5 * (1 + std::abs(g.d_current)));
    EXPECT_NEAR(g.d_rate, (gear_torque(d, i, w + h).value - gear_torque(d, i, w - h).value) / (2 * h),
                1e-4 * (1 + std::abs(g.d_rate)));
    // The current for a gear torque is its inverse.
    EXPECT_NEAR(current_for_gear_torque(d, g.value, w), i, 1e-10 * (1 + std::abs(i)));
  }
}

/// The default cycle, or with arm 2's motor or gearbox changed (per-arm data).
struct EnergyCase {
  std::string name;
  std::vector<std::string> overrides;
};

class EnergyBalance : public ::testing::TestWithParam<EnergyCase> {};

INSTANTIATE_TEST_SUITE_P(Drives, EnergyBalance,
                         ::testing::Values(EnergyCase{"alike", {}},
                                           EnergyCase{"arm2_resistance", {"drive.motor.resistance=[0.35, 0.7, 0.35]"}},
                                           EnergyCase{"arm2_ratio", {"drive.gearbox.ratio=[50, 60, 50]"}},
                                           // Windings that heat within the run: R(T_w) in the loop and the loss.
                                           EnergyCase{"thermal",
                                                      {"drive.thermal=true", "drive.motor.winding_time_constant=0.5",
                                                       "drive.motor.housing_time_constant=5"}}),
                         [](const auto& p) { return p.param.name; });

TEST_P(EnergyBalance, ClosesAndNoSampleCreatesEnergy) {
  // Fine samples: the trapezoid rule on them is the only error of the balance.
  Recorder rec;
  std::vector<std::string> overrides = {"output.interval=1e-4"};
  overrides.insert(overrides.end(), GetParam().overrides.begin(), GetParam().overrides.end());
  const CaseConfig config = default_case(overrides);
  const RunSummary r = simulate(config, &rec);
  ASSERT_TRUE(r.complete) << r.failure;
  const DriveConfig& d = config.drive;
  long back_driven = 0;
  for (const Sample& s : rec.samples)
    for (int i = 0; i < 3; ++i) {
      const ArmDriveConfig a = d.arm(i);
      const double rate = s.v[kArms + i], current = s.current[i];
      const double shaft = a.motor.torque_constant * a.gearbox.ratio * current * rate;
      back_driven += shaft < -10.0 ? 1 : 0;
      ASSERT_GE(gear_loss(a, current, rate), 0.0) << "t = " << s.t;
    }
  EXPECT_GT(back_driven, 1000) << "the cycle should back-drive the motors while braking";
  EXPECT_GT(r.regenerated_energy, 1.0);
  EXPECT_GT(r.peak_regenerative_power, 10.0);
  EXPECT_GT(r.gear_loss, 0.0);
  // u i = R i^2 + d/dt(L i^2 / 2) + gear + friction + tau phi', summed over the arms (each its own
  // L) and integrated.
  const Vec3 i0 = rec.samples.front().current, i1 = rec.samples.back().current;
  double magnetic = 0;
  for (int i = 0; i < 3; ++i) magnetic += 0.5 * d.motors[i].inductance * (i1[i] * i1[i] - i0[i] * i0[i]);
  const double balance = r.copper_loss + magnetic + r.gear_loss + r.friction_loss + r.arm_work;
  EXPECT_NEAR(r.electrical_energy, balance, 2e-3 * r.electrical_energy);
  // The arm work is the recorded tau . phi' (the drive's torque is what the arms get), and the
  // copper loss each arm's R i^2.
  double work = 0, copper = 0;
  for (std::size_t k = 1; k < rec.samples.size(); ++k) {
    const Sample &a = rec.samples[k - 1], &b = rec.samples[k];
    work += 0.5 * (a.tau.dot(a.v.tail<3>()) + b.tau.dot(b.v.tail<3>())) * (b.t - a.t);
    for (int i = 0; i < 3; ++i) {
      const double ra = a.thermal ? winding_resistance(d.motors[i], a.winding_temperature[i]) : d.motors[i].resistance;
      const double rb = b.thermal ? winding_resistance(d.motors[i], b.winding_temperature[i]) : d.motors[i].resistance;
      copper += 0.5 * (ra * a.current[i] * a.current[i] + rb * b.current[i] * b.current[i]) * (b.t - a.t);
    }
  }
  EXPECT_NEAR(r.arm_work, work, 1e-6);
  EXPECT_NEAR(r.copper_loss, copper, 1e-9 * copper);
}

TEST(Gearbox, ARectifierSupplyDeliversTheDrawnEnergyOnly) {
  // A bus that cannot take energy back: the supply delivers the drawn part only.
  const RunSummary regenerative = simulate(default_case(), nullptr);
  const RunSummary rectifier = simulate(default_case({"drive.regenerative_supply=false"}), nullptr);
  EXPECT_NEAR(rectifier.supply_energy, rectifier.electrical_energy + rectifier.regenerated_energy, 1e-12);
  EXPECT_DOUBLE_EQ(regenerative.supply_energy, regenerative.electrical_energy);
  EXPECT_GT(rectifier.supply_energy, regenerative.supply_energy + 1.0);
}

// ---- Motor data --------------------------------------------------------------------------------------

TEST(MotorData, TheDefaultMotorIsConsistentAndOddDataIsNamed) {
  // The default motor gives its peak current at top speed inside the bus, and Kt = Ke in SI.
  const DriveConfig d = default_case().drive;
  EXPECT_TRUE(drive_warnings(d).empty()) << drive_warnings(d).front();
  const MotorConfig& m = d.motors[0];
  EXPECT_TRUE(d.alike_on_every_arm());
  EXPECT_LE(m.back_emf_constant * m.max_speed + m.resistance * d.current_loop.current_limit,
            d.current_loop.voltage_limit);
  EXPECT_NEAR(m.torque_constant * m.rated_current * m.max_speed, 400.0, 10.0);  // the 400 W class
  auto warnings = [](const std::vector<std::string>& overrides) {
    std::string all;
    for (const std::string& w : drive_warnings(default_case(overrides).drive)) all += w + "\n";
    return all;
  };
  EXPECT_NE(warnings({"drive.motor.back_emf_constant=0.1"}).find("cannot give its peak current at top speed"),
            std::string::npos);
  EXPECT_NE(warnings({"drive.motor.torque_constant=0.06"}).find("differ by"), std::string::npos);
  EXPECT_NE(warnings({"drive.current_loop.kp=10"}).find("drive.current_loop.kp"), std::string::npos);
  EXPECT_EQ(warnings({"drive.current_loop.kp=1.2"}), "");  // a choice near L wc is no warning
}

TEST(MotorData, CurrentLoopGainsFollowTheMotorUnlessGiven) {
  const CaseConfig other = default_case({"drive.motor.resistance=0.7", "drive.motor.inductance=0.7e-3"});
  const CurrentLoopConfig& c = other.drive.current_loop;
  EXPECT_DOUBLE_EQ(c.proportional_gain(other.drive.motors[0]), 0.7e-3 * c.bandwidth);
  EXPECT_DOUBLE_EQ(c.integral_gain(other.drive.motors[0]), 0.7 * c.bandwidth);
  const CaseConfig given = default_case({"drive.current_loop.kp=1.5"});
  EXPECT_DOUBLE_EQ(given.drive.current_loop.proportional_gain(given.drive.motors[0]), 1.5);
  // Another motor tracks as well as the default one with derived gains; with the default
  // motor's gains kept it tracks about twice as badly.
  const RunSummary base = simulate(default_case(), nullptr);
  const RunSummary derived = simulate(other, nullptr);
  const RunSummary kept = simulate(default_case({"drive.motor.resistance=0.7", "drive.motor.inductance=0.7e-3",
                                                 "drive.current_loop.kp=1.05", "drive.current_loop.ki=1050"}),
                                   nullptr);
  EXPECT_LT(derived.max_tracking_error, 1.1 * base.max_tracking_error);
  EXPECT_GT(kept.max_tracking_error, 1.5 * base.max_tracking_error);
}

TEST(MotorData, RmsFiguresAreTheSamplesOwn) {
  Recorder rec;
  const RunSummary r = simulate(default_case(), &rec);
  Vec3 tau2 = Vec3::Zero(), i2 = Vec3::Zero();
  for (const Sample& s : rec.samples) {
    tau2 += s.tau.cwiseAbs2();
    i2 += s.current.cwiseAbs2();
  }
  const double n = static_cast<double>(rec.samples.size());
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(r.rms_torque[k], std::sqrt(tau2[k] / n), 1e-12 * (1 + r.rms_torque[k]));
    EXPECT_NEAR(r.rms_current[k], std::sqrt(i2[k] / n), 1e-12 * (1 + r.rms_current[k]));
  }
  EXPECT_GT(r.rms_current[0], 0.1 * r.peak_current);
}

// ---- Position loop ---------------------------------------------------------------------------------

TEST(Drives, PositionLoopHoldsTheStartPoseInEquilibrium) {
  // Bumpless start: the integrator carries the holding torque, the current its reference.
  Recorder rec;
  const RunSummary r = simulate(drive_case("position"), &rec);
  ASSERT_TRUE(r.complete) << r.failure;
  for (const Sample& s : rec.samples) {
    EXPECT_LT((s.q - rec.samples.front().q).cwiseAbs().maxCoeff(), 1e-9) << "t = " << s.t;
    EXPECT_LT((s.current - rec.samples.front().current).cwiseAbs().maxCoeff(), 1e-7);
  }
  // The current holds the static torque: at rest no power flows, so the gear passes N Kt i
  // whole (no efficiency either way, no friction): N Kt i = tau_hold.
  const ArmDriveConfig d = drive_case("position").drive.arm(0);
  EXPECT_NEAR(d.gearbox.ratio * d.motor.torque_constant * rec.samples.back().current[0], rec.samples.back().tau[0],
              1e-9);
}

TEST(Drives, PositionLoopTracksThePickAndPlaceCycle) {
  Recorder rec;
  const RunSummary r = simulate(default_case(), &rec);
  ASSERT_TRUE(r.complete) << r.failure;
  // Stated bound for the default drives (docs/drives.md): under 1 mrad at the motors and 0.5 mm
  // at the platform, with the currents well inside the limit and no limit ever reached.
  EXPECT_LT(r.max_tracking_error, 1e-3);
  EXPECT_LT(r.max_platform_error, 5e-4);
  EXPECT_GT(r.max_tracking_error, 1e-5);  // a real loop, not the reference copied
  EXPECT_LT(r.peak_current, 0.6 * 20.0);
  EXPECT_LT(r.peak_voltage, 48.0);
  EXPECT_TRUE(r.events.empty());
  ASSERT_FALSE(rec.samples.empty());
  EXPECT_TRUE(rec.samples.front().tracking);
  // Energy drawn from the bus over the run is positive (losses) and of the right size.
  EXPECT_GT(r.electrical_energy, 0.0);
}

TEST(Drives, WithoutFeedForwardTheErrorGrows) {
  const RunSummary with = simulate(default_case(), nullptr);
  const RunSummary without = simulate(default_case({"drive.position_loop.dynamics_feedforward=false"}), nullptr);
  ASSERT_TRUE(with.complete && without.complete);
  EXPECT_GT(without.max_tracking_error, 3.0 * with.max_tracking_error);
}

TEST(Drives, ALowCurrentLimitSaturatesAndRecovers) {
  Recorder rec;
  // The trajectory holds its end point for the last 0.3 s.
  const RunSummary r = simulate(default_case({"drive.current_loop.current_limit=7", "simulation.duration=1.5"}), &rec);
  ASSERT_TRUE(r.complete) << r.failure;
  ASSERT_FALSE(r.events.empty());
  int engaged = 0, released = 0;
  for (const ActuatorEvent& e : r.events) (e.engaged ? engaged : released)++;
  EXPECT_EQ(engaged, released);  // every saturation ends within the cycle
  for (const Sample& s : rec.samples) EXPECT_LE(s.current.cwiseAbs().maxCoeff(), 7.0 + 1e-3);
  // Anti-windup: once the motion is over the loop settles on its reference (slowly: the PID's
  // integral zero sits at ki / kp = 5 rad/s) instead of overshooting from a wound-up integrator.
  auto error_at = [&](double t) {
    const Sample& s = rec.samples[static_cast<std::size_t>(std::lround(t / 1e-3))];
    return (s.q.tail<3>() - s.reference.tail<3>()).cwiseAbs().maxCoeff();
  };
  EXPECT_LT(error_at(1.5), 1e-3);
  EXPECT_LT(error_at(1.5), 0.5 * error_at(1.3));
  EXPECT_GT(r.max_tracking_error, 2e-3);  // the limit did cost accuracy during the move
}

TEST(Drives, SampledPositionLoopBehavesLikeTheContinuousOne) {
  Recorder sampled, continuous;
  const RunSummary a = simulate(default_case({"drive.position_loop.sample_rate=1000"}), &sampled);
  const RunSummary b = simulate(default_case(), &continuous);
  ASSERT_TRUE(a.complete && b.complete) << a.failure;
  double worst = 0;
  for (std::size_t k = 0; k < sampled.samples.size(); ++k)
    worst = std::max(worst, (sampled.samples[k].q - continuous.samples[k].q).tail<3>().cwiseAbs().maxCoeff());
  EXPECT_GT(worst, 1e-6);
  EXPECT_LT(worst, 2e-3);
  EXPECT_LT(a.max_tracking_error, 3.0 * b.max_tracking_error);
}

TEST(Drives, InverseDynamicsCurrentsAreWhatTheDrivesDraw) {
  // `deltasim inverse` predicts the currents and voltages of a perfect tracker; the drives in
  // the loop track to under 1 mrad, so they draw nearly those.
  Recorder forward, inverse;
  const CaseConfig config = default_case();
  ASSERT_TRUE(simulate(config, &forward).complete);
  const InverseSummary id = run_inverse(config, &inverse);
  ASSERT_EQ(forward.samples.size(), inverse.samples.size());
  double current = 0, voltage = 0;
  for (std::size_t k = 0; k < forward.samples.size(); ++k) {
    ASSERT_TRUE(inverse.samples[k].drive);
    current = std::max(current, (forward.samples[k].current - inverse.samples[k].current).cwiseAbs().maxCoeff());
    voltage = std::max(voltage, (forward.samples[k].voltage - inverse.samples[k].voltage).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(current, 0.05 * id.peak_current.maxCoeff());
  EXPECT_LT(voltage, 0.05 * id.peak_voltage.maxCoeff());
}

TEST(Drives, DriftStudyJudgesAgainstTheTaskSpaceOde) {
  // minimal carries the drives' states: the drift-free reference for drive cases too.
  const CaseConfig config = default_case({"simulation.duration=0.3"});
  EXPECT_EQ(drift_reference(config), FormulationKind::minimal);
  const std::vector<DriftRow> rows = run_drift_study(config, {FormulationKind::index1, FormulationKind::ggl});
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].formulation, FormulationKind::minimal);
  for (const DriftRow& r : rows) {
    EXPECT_TRUE(r.complete) << r.failure;
    EXPECT_GT(r.max_angle_deviation, 0.0);
    EXPECT_LT(r.max_angle_deviation, 1e-4);
  }
  EXPECT_LT(rows[0].max_constraint, 1e-14);  // minimal: g = 0 by construction
}

// ---- Case files ------------------------------------------------------------------------------------

std::string case_error(const std::vector<std::string>& overrides) {
  try {
    default_case(overrides);
  } catch (const CaseError& e) {
    return e.what();
  }
  return "";
}

TEST(Drives, CaseFileRulesNameTheKey) {
  EXPECT_NE(case_error({"input.kind=hold"}).find("--set input.kind=hold: input: the drives"), std::string::npos)
      << case_error({"input.kind=hold"});
  EXPECT_NE(case_error({"drive.command.kind=step"}).find("drive.command: is not used by drive mode position"),
            std::string::npos)
      << case_error({"drive.command.kind=step"});
  EXPECT_NE(case_error({"drive.gearbox.efficiency=1.5"}).find("drive.gearbox.efficiency"), std::string::npos);
  EXPECT_NE(case_error({"drive.motor.resistance=0"}).find("drive.motor.resistance: must be positive"),
            std::string::npos);
  EXPECT_NE(case_error({"drive.mode=posiiton"}).find("did you mean"), std::string::npos);
  EXPECT_NE(case_error({"drive.motor.resistence=1"}).find("unknown key"), std::string::npos);
  EXPECT_NE(case_error({"solver.integrator=ida", "solver.arkode_order=4"})
                .find("solver.arkode_order: is not read with solver.integrator = \"ida\""),
            std::string::npos)
      << case_error({"solver.integrator=ida", "solver.arkode_order=4"});
}

}  // namespace
}  // namespace deltasim
