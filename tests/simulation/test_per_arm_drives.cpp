// Motors and gearboxes that differ by arm: three equal numbers are the one-number case to the
// bit; a motor with twice the resistance on arm 2 loses twice the copper there and draws the same
// current; a higher gear ratio on arm 2 lowers its current as the inverse dynamics predicts;
// warnings and margins name or take the arm concerned. (The energy balance with per-arm data is
// in test_drives.cpp.)
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "deltasim/analysis/inverse_run.hpp"
#include "deltasim/analysis/robot_report.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/model/drive_checks.hpp"
#include "deltasim/simulation/simulate.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

using test::Recorder;
using test::source_path;

/// The default case (position loop on the pick-and-place cycle), one cycle.
CaseConfig cycle(std::vector<std::string> overrides = {}) {
  overrides.insert(overrides.begin(), "simulation.duration=0.6");
  return load_case(source_path("cases/pick-and-place.toml"), overrides);
}

/// Each arm's copper loss over a run: the trapezoid of R_i i_i^2 on the samples [J].
Vec3 copper_per_arm(const DriveConfig& d, const Recorder& rec) {
  Vec3 loss = Vec3::Zero();
  for (std::size_t k = 1; k < rec.samples.size(); ++k) {
    const Sample &a = rec.samples[k - 1], &b = rec.samples[k];
    for (int i = 0; i < 3; ++i)
      loss[i] +=
          0.5 * d.motors[i].resistance * (a.current[i] * a.current[i] + b.current[i] * b.current[i]) * (b.t - a.t);
  }
  return loss;
}

TEST(PerArmDrives, ThreeEqualNumbersGiveTheOneNumberRunToTheBit) {
  // Values off the defaults, so that the arrays are what sets them.
  const std::vector<std::pair<std::string, std::string>> keys = {
      {"drive.motor.resistance", "0.5"},       {"drive.motor.inductance", "0.4e-3"},
      {"drive.motor.torque_constant", "0.09"}, {"drive.motor.back_emf_constant", "0.09"},
      {"drive.motor.rotor_inertia", "3e-5"},   {"drive.gearbox.ratio", "45"},
      {"drive.gearbox.efficiency", "0.85"},    {"drive.gearbox.viscous", "0.07"},
      {"drive.gearbox.coulomb", "0.4"},        {"drive.gearbox.coulomb_speed", "0.03"}};
  std::vector<std::string> scalar, arrays;
  for (const auto& [key, value] : keys) {
    scalar.push_back(key + "=" + value);
    arrays.push_back(key + "=[" + value + ", " + value + ", " + value + "]");
  }
  Recorder a, b;
  const RunSummary ra = simulate(cycle(scalar), &a), rb = simulate(cycle(arrays), &b);
  ASSERT_TRUE(ra.complete && rb.complete) << ra.failure << rb.failure;
  EXPECT_EQ(ra.stats.steps, rb.stats.steps);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    const Sample &x = a.samples[k], &y = b.samples[k];
    ASSERT_EQ(x.t, y.t);
    EXPECT_EQ(x.q, y.q) << "t = " << x.t;
    EXPECT_EQ(x.v, y.v) << "t = " << x.t;
    EXPECT_EQ(x.lambda, y.lambda) << "t = " << x.t;
    EXPECT_EQ(x.current, y.current) << "t = " << x.t;
    EXPECT_EQ(x.voltage, y.voltage) << "t = " << x.t;
  }
  EXPECT_EQ(ra.rms_current, rb.rms_current);
  EXPECT_EQ(ra.electrical_energy, rb.electrical_energy);
  EXPECT_EQ(ra.copper_loss, rb.copper_loss);
  EXPECT_EQ(ra.gear_loss, rb.gear_loss);
}

TEST(PerArmDrives, TwiceTheResistanceOnArm2LosesTwiceTheCopperThereForTheSameCurrent) {
  // The current loop makes the current the torque needs whatever R is (its gains follow each
  // arm's motor), so arm 2's copper loss R i^2 doubles and the other arms' stay.
  Recorder alike, odd;
  const CaseConfig base = cycle(), config = cycle({"drive.motor.resistance=[0.35, 0.7, 0.35]"});
  const RunSummary r0 = simulate(base, &alike), r1 = simulate(config, &odd);
  ASSERT_TRUE(r0.complete && r1.complete) << r0.failure << r1.failure;
  const Vec3 c0 = copper_per_arm(base.drive, alike), c1 = copper_per_arm(config.drive, odd);
  EXPECT_NEAR(c1[1] / c0[1], 2.0, 0.02);
  EXPECT_NEAR(c1[0] / c0[0], 1.0, 0.01);
  EXPECT_NEAR(c1[2] / c0[2], 1.0, 0.01);
  // The cycle runs along x, so arms 2 and 3 move as mirror images: with twice arm 3's
  // resistance, arm 2 loses twice its copper.
  EXPECT_NEAR(c0[1] / c0[2], 1.0, 1e-3);
  EXPECT_NEAR(c1[1] / c1[2], 2.0, 0.02);
  EXPECT_NEAR(r1.copper_loss, c1.sum(), 1e-9 * c1.sum());
  EXPECT_NEAR(r1.copper_loss - r0.copper_loss, c0[1], 0.02 * c0[1]);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(r1.rms_current[i], r0.rms_current[i], 0.005 * r0.rms_current[i]) << "arm " << i + 1;
  // Arm 2 needs R i more voltage for the same current.
  double worst = 0;
  for (std::size_t k = 0; k < odd.samples.size(); ++k) {
    const double extra = odd.samples[k].voltage[1] - alike.samples[k].voltage[1];
    worst = std::max(worst, std::abs(extra - 0.35 * odd.samples[k].current[1]));
  }
  EXPECT_LT(worst, 0.05 * r1.peak_voltage);
}

TEST(PerArmDrives, AHigherGearRatioOnArm2LowersItsCurrentAsTheInverseDynamicsPredicts) {
  Recorder forward, inverse;
  const CaseConfig base = cycle(), config = cycle({"drive.gearbox.ratio=[50, 60, 50]"});
  const RunSummary r0 = simulate(base, nullptr), r1 = simulate(config, &forward);
  ASSERT_TRUE(r0.complete && r1.complete) << r0.failure << r1.failure;
  // N^2 Jm on arm 2 only.
  const Model m = build_model(config);
  EXPECT_DOUBLE_EQ(m.Jr[1], 60.0 * 60.0 * config.drive.motors[1].rotor_inertia);
  EXPECT_DOUBLE_EQ(m.Jr[0], build_model(base).Jr[1]);
  // `deltasim inverse` with arm 2's gear predicts each arm's current at every sample.
  const InverseSummary id = run_inverse(config, &inverse);
  ASSERT_EQ(forward.samples.size(), inverse.samples.size());
  Vec3 worst = Vec3::Zero();
  for (std::size_t k = 0; k < forward.samples.size(); ++k)
    worst = worst.cwiseMax((forward.samples[k].current - inverse.samples[k].current).cwiseAbs());
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(worst[i], 0.05 * id.peak_current[i]) << "arm " << i + 1;
    EXPECT_NEAR(r1.rms_current[i], id.rms_current[i], 0.02 * id.rms_current[i]) << "arm " << i + 1;
  }
  // Arm 2's current falls (the gear multiplies its torque more than the larger reflected inertia
  // asks of it); the others keep theirs.
  EXPECT_LT(r1.rms_current[1], 0.95 * r0.rms_current[1]);
  EXPECT_NEAR(r1.rms_current[0], r0.rms_current[0], 0.01 * r0.rms_current[0]);
  EXPECT_NEAR(r1.rms_current[2], r0.rms_current[2], 0.01 * r0.rms_current[2]);
}

std::vector<std::string> warnings(const std::vector<std::string>& overrides) {
  return drive_warnings(cycle(overrides).drive);
}

TEST(PerArmDrives, AWarningNamesTheArmWhenOnlyItsMotorIsOdd) {
  std::vector<std::string> w = warnings({"drive.motor.torque_constant=[0.08, 0.06, 0.08]"});
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].rfind("drive.motor (arm 2): torque_constant = 0.06 N m/A", 0), 0u) << w[0];
  w = warnings({"drive.motor.torque_constant=0.06"});  // every arm: said once, no arm named
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].rfind("drive.motor: torque_constant = 0.06 N m/A", 0), 0u) << w[0];
  // Given gains against each arm's motor: kp = 10 V/A is about L wc for arm 2's 3.5 mH only.
  w = warnings({"drive.current_loop.kp=10", "drive.motor.inductance=[0.35e-3, 3.5e-3, 0.35e-3]"});
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NE(w[0].find("this motor (arm 1) gives"), std::string::npos) << w[0];
  EXPECT_NE(w[1].find("this motor (arm 3) gives"), std::string::npos) << w[1];
}

TEST(PerArmDrives, EachMarginIsTheTightestArmsAgainstItsOwnMotor) {
  const CaseConfig config = cycle({"drive.motor.rated_current=[12, 6, 12]", "drive.gearbox.ratio=[50, 50, 70]"});
  const InverseSummary id = run_inverse(config, nullptr);
  const DriveMargins dm = drive_margins(config);
  double rms = INFINITY, speed = INFINITY;
  for (int i = 0; i < 3; ++i) {
    rms = std::min(rms, config.drive.motors[i].rated_current / id.rms_current[i]);
    speed = std::min(speed, config.drive.motors[i].max_speed / (id.peak_rate[i] * config.drive.gearboxes[i].ratio));
  }
  EXPECT_DOUBLE_EQ(dm.rms_current_margin, rms);
  EXPECT_DOUBLE_EQ(dm.speed_margin, speed);
  EXPECT_LT(dm.rms_current_margin, drive_margins(cycle()).rms_current_margin);
  // `deltasim info` shows the arms that differ, each on its own line.
  const std::string report = robot_report(config);
  EXPECT_NE(report.find("gearbox (arm 3) N = 70"), std::string::npos) << report;
  EXPECT_NE(report.find("rated current 6 A"), std::string::npos) << report;
  EXPECT_NE(report.find("the tightest arm's"), std::string::npos) << report;
  EXPECT_EQ(robot_report(cycle()).find("(arm 1)"), std::string::npos);  // arms alike: one line each
}

TEST(PerArmDrives, CodeSetsOneMotorForEveryArmInOneLine) {
  CaseConfig c = cycle();
  MotorConfig other;
  other.resistance = 0.7;
  c.drive.motors.fill(other);
  EXPECT_TRUE(c.drive.alike_on_every_arm());
  EXPECT_EQ(c.drive.arm(2).motor.resistance, 0.7);
  c.drive.gearboxes[1].ratio = 60;
  EXPECT_FALSE(c.drive.alike_on_every_arm());
}

}  // namespace
}  // namespace deltasim
