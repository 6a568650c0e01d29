// The sizing view of a run with drives: the motor side of every sample (Kt i, N phi'), the
// margins against each motor's envelope recomputed from the samples, the verdict on a run that
// cannot follow its cycle, the requirements, the envelope's case-file rules, and the one table
// of the summary's fields that every writer reads.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Eigenvalues>

#include "deltasim/analysis/inverse_run.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/error.hpp"
#include "deltasim/simulation/run_record.hpp"
#include "deltasim/simulation/run_result.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

using test::source_path;

CaseConfig default_case(const std::vector<std::string>& overrides = {}) {
  return load_case(source_path("cases/pick-and-place.toml"), overrides);
}

TEST(Sizing, ShaftTorqueIsKtTimesCurrentAndShaftSpeedIsRatioTimesRate) {
  const CaseConfig c =
      default_case({"drive.motor.torque_constant=[0.08, 0.09, 0.07]", "drive.gearbox.ratio=[50, 40, 60]"});
  const RunResult r = run_in_memory(c);
  ASSERT_TRUE(r.summary.complete) << r.summary.failure;
  const Eigen::MatrixXd i = r.dataset("drive/current"), torque = r.dataset("drive/shaft_torque");
  const Eigen::MatrixXd v = r.dataset("state/v"), speed = r.dataset("drive/shaft_speed");
  ASSERT_EQ(torque.rows(), i.rows());
  for (Eigen::Index k = 0; k < i.rows(); ++k)
    for (int m = 0; m < 3; ++m) {
      EXPECT_EQ(torque(k, m), c.drive.motors[m].torque_constant * i(k, m));
      EXPECT_EQ(speed(k, m), c.drive.gearboxes[m].ratio * v(k, 3 + m));
    }
}

TEST(Sizing, MarginsAreTheEnvelopeAgainstEveryOperatingPoint) {
  const CaseConfig c = default_case();
  const RunResult r = run_in_memory(c);
  ASSERT_TRUE(r.summary.complete) << r.summary.failure;
  const Eigen::MatrixXd i = r.dataset("drive/current"), torque = r.dataset("drive/shaft_torque");
  const Eigen::MatrixXd speed = r.dataset("drive/shaft_speed");
  const RunSummary& s = r.summary;
  for (int m = 0; m < 3; ++m) {
    const MotorConfig& motor = c.drive.motors[m];
    const double rms = std::sqrt(torque.col(m).squaredNorm() / static_cast<double>(torque.rows()));
    const double peak = torque.col(m).cwiseAbs().maxCoeff(), top_speed = speed.col(m).cwiseAbs().maxCoeff();
    double need = 0;  // the steady voltage of each point, against the supply's line
    for (Eigen::Index k = 0; k < i.rows(); ++k)
      need = std::max(need, std::abs(motor.resistance * i(k, m) + motor.back_emf_constant * speed(k, m)));
    EXPECT_NEAR(s.rms_shaft_torque[m], rms, 1e-12 * rms);
    EXPECT_EQ(s.peak_shaft_torque[m], peak);
    EXPECT_EQ(s.peak_shaft_speed[m], top_speed);
    EXPECT_NEAR(s.rated_torque_margin[m], motor.torque_constant * motor.rated_current / rms, 1e-12);
    EXPECT_DOUBLE_EQ(s.peak_torque_margin[m], motor.torque_constant * c.drive.current_loop.current_limit / peak);
    EXPECT_DOUBLE_EQ(s.supply_margin[m], c.drive.current_loop.voltage_limit / need);
    EXPECT_DOUBLE_EQ(s.shaft_speed_margin[m], motor.max_speed / top_speed);
  }
  // The default cycle is within the default motor's envelope: feasible, and the nearest limit named.
  EXPECT_TRUE(s.feasible);
  EXPECT_NE(s.limiting.find("motor"), std::string::npos) << s.limiting;
}

TEST(Sizing, ACycleTheDrivesCannotFollowIsNotFeasible) {
  const RunResult r = run_in_memory(default_case({"trajectory.cycle_time=0.15"}));
  ASSERT_TRUE(r.summary.complete);
  EXPECT_FALSE(r.summary.feasible);
  EXPECT_NE(r.summary.limiting.find("limit engaged"), std::string::npos) << r.summary.limiting;
}

TEST(Sizing, RequirementsAndTheRequiredMarginDecide) {
  const RunResult tight = run_in_memory(default_case({"requirements.tracking_error=1e-4"}));
  EXPECT_FALSE(tight.summary.feasible);
  EXPECT_EQ(tight.summary.limiting.rfind("tracking_error", 0), 0u) << tight.summary.limiting;
  const RunResult loose =
      run_in_memory(default_case({"requirements.tracking_error=0.01", "requirements.platform_error=0.01"}));
  EXPECT_TRUE(loose.summary.feasible) << loose.summary.limiting;
  // The default case's speed margin is about 1.47: a required margin of 1.5 fails on it.
  const RunResult margin = run_in_memory(default_case({"requirements.margin=1.5"}));
  EXPECT_FALSE(margin.summary.feasible);
  EXPECT_EQ(margin.summary.limiting.rfind("shaft_speed", 0), 0u) << margin.summary.limiting;
}

TEST(Sizing, AnEnvelopeThatContradictsItselfIsACaseErrorAtItsKey) {
  auto error_of = [](const std::vector<std::string>& overrides) -> std::string {
    try {
      default_case(overrides);
    } catch (const CaseError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error_of({"drive.motor.peak_torque=0.5"}).find("drive.motor.peak_torque"), std::string::npos);
  EXPECT_NE(error_of({"drive.motor.rated_torque=1.2"}).find("drive.motor.rated_torque"), std::string::npos);
  EXPECT_NE(error_of({"drive.motor.rated_torque=-1"}).find("positive"), std::string::npos);
  EXPECT_NE(error_of({"requirements.margin=0"}).find("requirements.margin"), std::string::npos);
  EXPECT_NE(error_of({"requirements.tracking_error=0"}).find("requirements.tracking_error"), std::string::npos);
  EXPECT_EQ(error_of({"drive.motor.rated_torque=1.0", "drive.motor.peak_torque=[2, 2.5, 3]"}), "");
}

TEST(Sizing, AStartTheDrivesCannotHoldIsRefusedWithItsCause) {
  // A payload typed in grams: the holding torque needs far more than the current limit.
  try {
    default_case({"robot.payload_mass=500"});
    FAIL() << "a start needing 6x the current limit was accepted";
  } catch (const CaseError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("cannot be held: arm 1"), std::string::npos) << m;
    EXPECT_NE(m.find("above the current limit 20 A"), std::string::npos) << m;
    EXPECT_NE(m.find("a mass in grams?"), std::string::npos) << m;
  }
  // A heavy but plausible payload that the limit cannot hold: refused, with no units hint.
  try {
    default_case({"robot.payload_mass=5", "drive.current_loop.current_limit=3"});
    FAIL() << "accepted";
  } catch (const CaseError& e) {
    EXPECT_EQ(std::string(e.what()).find("grams"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(default_case({"robot.payload_mass=0.5"}));
}

TEST(Sizing, SteadyWindingTemperatureBalancesTheLastCyclesCopperLoss) {
  const CaseConfig c = default_case();
  const RunResult r = run_in_memory(c);
  const Eigen::MatrixXd t = r.dataset("time"), i = r.dataset("drive/current");
  const double from = c.simulation.duration - c.trajectory.cycle_time;
  for (int m = 0; m < 3; ++m) {
    // The last cycle's mean of i^2 by the trapezoid rule over the file's samples.
    double integral = 0, start = -1, last = 0;
    for (Eigen::Index k = 0; k < t.rows(); ++k) {
      if (t(k, 0) < from - 1e-12) continue;
      if (start < 0)
        start = t(k, 0);
      else
        integral += 0.5 * (t(k, 0) - last) * (i(k, m) * i(k, m) + i(k - 1, m) * i(k - 1, m));
      last = t(k, 0);
    }
    const double mean_i2 = integral / (last - start);
    // The balance by fixed-point iteration: T = T_amb + mean(i^2) R(T) (R_wh + R_ha).
    const MotorConfig& motor = c.drive.motors[m];
    double temperature = c.drive.ambient_temperature;
    for (int k = 0; k < 200; ++k)
      temperature = c.drive.ambient_temperature +
                    mean_i2 * motor.resistance * (1 + 0.00393 * (temperature - motor.resistance_temperature)) *
                        (motor.winding_thermal_resistance + motor.housing_thermal_resistance);
    EXPECT_NEAR(r.summary.steady_state_winding_temperature[m], temperature, 1e-9) << m;
    EXPECT_GT(temperature, c.drive.ambient_temperature + 1);
  }
  // At the rated current the default motor's winding settles just below its class-F limit.
  MotorConfig motor;
  const double rated = steady_state_winding_temperature(motor, 25, motor.rated_current * motor.rated_current);
  EXPECT_GT(rated, 140);
  EXPECT_LT(rated, motor.max_winding_temperature);
  // A loss that outgrows the network: runaway.
  EXPECT_EQ(steady_state_winding_temperature(motor, 25, 1e6), std::numeric_limits<double>::infinity());
  // A winding limit below the steady temperature fails the verdict, naming the temperature.
  const RunResult hot = run_in_memory(default_case({"drive.motor.max_winding_temperature=30"}));
  EXPECT_FALSE(hot.summary.feasible);
  EXPECT_EQ(hot.summary.limiting.rfind("winding_temperature", 0), 0u) << hot.summary.limiting;
}

TEST(Sizing, TheThermalNetworkAtAConstantCurrentFollowsItsClosedForm) {
  // The report's robot held at rest in position mode: each motor's current is its holding current,
  // constant, so the network is linear with constant coefficients, T' = A T + b, solved exactly.
  const CaseConfig c =
      load_case(source_path("tests/simulation/drive-at-rest.toml"),
                {"drive.mode=position", "drive.thermal=true", "simulation.duration=2", "output.interval=0.01",
                 "solver.rtol=1e-9", "drive.motor.winding_time_constant=0.4", "drive.motor.housing_time_constant=3",
                 "drive.motor.resistance_temperature=20", "drive.ambient_temperature=30"});
  const RunResult r = run_in_memory(c);
  ASSERT_TRUE(r.summary.complete) << r.summary.failure;
  const Eigen::MatrixXd t = r.dataset("time"), i = r.dataset("drive/current"),
                        w = r.dataset("drive/winding_temperature");
  for (int m = 0; m < 3; ++m) {
    const MotorConfig& motor = c.drive.motors[m];
    const double i2 = i(i.rows() - 1, m) * i(i.rows() - 1, m);
    ASSERT_NEAR(i(0, m), i(i.rows() - 1, m), 1e-6 * std::abs(i(0, m))) << "the holding current should stay constant";
    const double a = 0.00393, r0 = motor.resistance, g_wh = 1 / motor.winding_thermal_resistance,
                 g_ha = 1 / motor.housing_thermal_resistance;
    const double cw = motor.winding_time_constant * g_wh, ch = motor.housing_time_constant * g_ha;
    Eigen::Matrix2d A;
    A << (i2 * r0 * a - g_wh) / cw, g_wh / cw, g_wh / ch, -(g_wh + g_ha) / ch;
    const Eigen::Vector2d b(i2 * r0 * (1 - a * motor.resistance_temperature) / cw,
                            g_ha * c.drive.ambient_temperature / ch);
    const Eigen::Vector2d steady = -A.inverse() * b, start = Eigen::Vector2d::Constant(c.drive.ambient_temperature);
    const Eigen::EigenSolver<Eigen::Matrix2d> eig(A);
    const Eigen::Matrix2d V = eig.eigenvectors().real(), Vinv = V.inverse();
    const Eigen::Vector2d lambda = eig.eigenvalues().real();
    double worst = 0;
    for (Eigen::Index k = 0; k < t.rows(); ++k) {
      const Eigen::Vector2d exact =
          steady + V * (lambda * t(k, 0)).array().exp().matrix().asDiagonal() * Vinv * (start - steady);
      worst = std::max(worst, std::abs(w(k, m) - exact[0]));
    }
    EXPECT_LT(worst, 1e-5) << "motor " << m + 1;
    EXPECT_GT(w(w.rows() - 1, m) - c.drive.ambient_temperature, 0.05) << "the winding should warm visibly";
    EXPECT_DOUBLE_EQ(r.summary.peak_winding_temperature[m], w.col(m).maxCoeff());
  }
}

TEST(Sizing, InverseDynamicsGivesTheNeedsSizingViewAndAgreesWithTheRunThatFollowsIt) {
  const CaseConfig c = default_case();
  const InverseSummary inverse = run_inverse(c);
  const RunSummary& need = inverse.sizing;
  const RunSummary run = run_in_memory(c).summary;
  EXPECT_TRUE(need.complete && need.drive);
  for (int m = 0; m < 3; ++m) {
    EXPECT_DOUBLE_EQ(need.peak_shaft_torque[m], c.drive.motors[m].torque_constant * inverse.peak_current[m]);
    EXPECT_DOUBLE_EQ(need.peak_shaft_speed[m], c.drive.gearboxes[m].ratio * inverse.peak_rate[m]);
    // The drive tracks the plan to 0.6 mrad: the run's margins are the plan's to a few per cent.
    EXPECT_NEAR(run.rated_torque_margin[m] / need.rated_torque_margin[m], 1.0, 0.03) << m;
    EXPECT_NEAR(run.shaft_speed_margin[m] / need.shaft_speed_margin[m], 1.0, 0.03) << m;
    EXPECT_NEAR(run.steady_state_winding_temperature[m], need.steady_state_winding_temperature[m], 1.0) << m;
  }
  EXPECT_EQ(run.feasible, need.feasible);
}

TEST(Sizing, EveryFieldHasOneNameAndItsValueHasItsKind) {
  std::set<std::string_view> names;
  RunSummary r;
  for (const SummaryField& f : summary_fields()) {
    EXPECT_TRUE(names.insert(f.name).second) << f.name;
    const FieldValue v = f.get(r);
    switch (f.kind) {
      case FieldKind::real:
        EXPECT_TRUE(std::holds_alternative<double>(v)) << f.name;
        break;
      case FieldKind::per_motor:
        EXPECT_TRUE(std::holds_alternative<Vec3>(v)) << f.name;
        break;
      case FieldKind::count:
        EXPECT_TRUE(std::holds_alternative<long>(v)) << f.name;
        break;
      case FieldKind::flag:
        EXPECT_TRUE(std::holds_alternative<bool>(v)) << f.name;
        break;
      case FieldKind::text:
        EXPECT_TRUE(std::holds_alternative<std::string>(v)) << f.name;
        break;
    }
  }
  EXPECT_EQ(&summary_field("feasible"), &summary_field("feasible"));
  EXPECT_THROW(summary_field("no_such_field"), std::out_of_range);
}

}  // namespace
}  // namespace deltasim

namespace deltasim {
namespace {

TEST(Sizing, GearboxRatingsAreJudgedAgainstTheArmTorqueAndItsInertiaIsReflected) {
  const CaseConfig plain = default_case();
  const RunResult unrated = run_in_memory(plain);
  ASSERT_TRUE(unrated.summary.complete);
  EXPECT_TRUE(unrated.summary.gearbox_rated_torque_margin.array().isNaN().all());  // not rated: not judged
  const CaseConfig c = default_case({"drive.gearbox.rated_torque=[20, 30, 30]", "drive.gearbox.peak_torque=60"});
  const RunResult r = run_in_memory(c);
  ASSERT_TRUE(r.summary.complete);
  const Vec3 rated(20, 30, 30);
  for (int m = 0; m < 3; ++m) {
    EXPECT_EQ(r.summary.gearbox_rated_torque_margin[m], rated[m] / r.summary.rms_torque[m]);
    EXPECT_EQ(r.summary.gearbox_peak_torque_margin[m], 60.0 / r.summary.max_abs_torque[m]);
  }
  // Arm 1's RMS torque (18.6 N m) comes nearest to its gearbox's 20 N m: the nearest limit.
  EXPECT_NE(r.summary.limiting.find("gearbox_rms_torque"), std::string::npos) << r.summary.limiting;
  EXPECT_NE(r.summary.limiting.find("arm 1"), std::string::npos) << r.summary.limiting;
  const RunResult tight = run_in_memory(default_case({"drive.gearbox.rated_torque=15"}));
  EXPECT_FALSE(tight.summary.feasible);
  const CaseConfig heavy = default_case({"drive.gearbox.inertia=1e-5"});
  EXPECT_DOUBLE_EQ(build_model(heavy).Jr[0], 50.0 * 50.0 * (2e-5 + 1e-5));
  try {
    default_case({"drive.gearbox.rated_torque=20", "drive.gearbox.peak_torque=10"});
    ADD_FAILURE() << "a peak rating below the rated one was accepted";
  } catch (const CaseError& e) {
    EXPECT_NE(std::string(e.what()).find("drive.gearbox.peak_torque"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace deltasim

namespace deltasim {
namespace {

// requirements.settling_time: the "after settling" figures leave out the start, as much of it as
// the case says; 0 leaves out nothing, so they are the whole run's.
TEST(Sizing, TheSettlingTimeIsTheCasesAndZeroGivesTheWholeRunsFigures) {
  const std::string pd = test::source_path("cases/report-pd.toml");
  const RunSummary whole =
      run_in_memory(load_case(pd, {"simulation.duration=0.3", "requirements.settling_time=0"})).summary;
  EXPECT_EQ(whole.max_settled_tracking_error, whole.max_tracking_error);
  const RunSummary usual = run_in_memory(load_case(pd, {"simulation.duration=0.3"})).summary;
  EXPECT_LT(usual.max_settled_tracking_error, 0.5 * usual.max_tracking_error)
      << "the initial step is left out by default";
  const RunSummary later =
      run_in_memory(load_case(pd, {"simulation.duration=0.3", "requirements.settling_time=0.2"})).summary;
  EXPECT_LE(later.max_settled_tracking_error, usual.max_settled_tracking_error);
  EXPECT_NE(later.rms_settled_tracking_error, usual.rms_settled_tracking_error);
  // A tracking requirement must judge some samples: a settling time as long as the run is refused.
  try {
    load_case(pd, {"simulation.duration=0.3", "requirements.tracking_error=0.01", "requirements.settling_time=0.3"});
    ADD_FAILURE() << "a tracking requirement that judges no sample was taken";
  } catch (const CaseError& e) {
    EXPECT_NE(std::string(e.what()).find("settling_time"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("judge no sample"), std::string::npos) << e.what();
  }
  try {
    load_case(pd, {"requirements.settling_time=-1"});
    ADD_FAILURE() << "a negative settling time was taken";
  } catch (const CaseError& e) {
    EXPECT_NE(std::string(e.what()).find("settling_time"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace deltasim

namespace deltasim {
namespace {

// The CLI's printout is the field table's: every field the table puts on a line is on that line
// (by its label, in its shown unit), unless its value is one the table says to leave out.
TEST(Sizing, ThePrintoutShowsEveryPrintedFieldOnItsLineAndNothingElse) {
  const CaseConfig c = load_case(test::source_path("cases/pick-and-place.toml"), {});
  const RunSummary r = run_in_memory(c).summary;
  ASSERT_TRUE(r.complete) << r.failure;
  const PrintoutContext context{true, true, true, r.t_end / c.trajectory.cycle_time};
  const std::vector<std::string> lines = summary_printout(r, context);
  std::string all;
  for (const std::string& l : lines) all += l + "\n";
  int printed = 0;
  for (const SummaryField& f : summary_fields()) {
    if (f.print.line == PrintLine::none) continue;
    const bool nan = std::holds_alternative<Vec3>(f.get(r)) && std::get<Vec3>(f.get(r)).array().isNaN().all();
    const bool zero = f.print.hide_zero && std::visit(
                                               [](const auto& v) {
                                                 using T = std::decay_t<decltype(v)>;
                                                 if constexpr (std::is_same_v<T, Vec3>)
                                                   return (v.array() == 0).all();
                                                 else if constexpr (std::is_arithmetic_v<T>)
                                                   return v == T{};
                                                 else
                                                   return false;
                                               },
                                               f.get(r));
    const std::string label(f.print.label);
    const bool shown = std::any_of(lines.begin(), lines.end(), [&](const std::string& l) {
      return l.find(", " + label) != std::string::npos || l.find(": " + label) != std::string::npos ||
             l.find(" " + label + ",") != std::string::npos || l.ends_with(" " + label);
    });
    if (nan || zero || (f.kind == FieldKind::text && std::get<std::string>(f.get(r)).empty()))
      EXPECT_FALSE(shown && f.name.starts_with("gearbox")) << f.name << "\n" << all;
    else {
      EXPECT_TRUE(shown) << f.name << " (" << label << ") is not printed\n" << all;
      ++printed;
    }
  }
  EXPECT_GT(printed, 30);
  // Shown units and scales: the tracking error in mrad, the shaft speed in rpm, energies per cycle.
  EXPECT_NE(all.find(fmt::format("max error at the motors {:.4g} mrad", r.max_tracking_error * 1e3)), std::string::npos)
      << all;
  EXPECT_NE(all.find(fmt::format("peak speed ({:.4g}", r.peak_shaft_speed[0] * 60 / (2 * std::numbers::pi))),
            std::string::npos)
      << all;
  EXPECT_NE(all.find(fmt::format("copper {:.4g}", r.copper_loss / context.cycles)), std::string::npos) << all;
  // A line asked for alone; a run without drives has no drive lines.
  const PrintLine verdict[] = {PrintLine::verdict};
  ASSERT_EQ(summary_printout(r, context, verdict).size(), 1u);
  EXPECT_TRUE(summary_printout(r, context, verdict)[0].starts_with("  verdict: feasible"));
  const RunSummary pd =
      run_in_memory(load_case(test::source_path("cases/report-pd.toml"), {"simulation.duration=0.2"})).summary;
  for (const std::string& l : summary_printout(pd, {true, false, false, 0.0}))
    EXPECT_TRUE(l.starts_with("  solver:") || l.starts_with("  constraints:") || l.starts_with("  tracking:") ||
                l.starts_with("  arms:"))
        << l;
}

}  // namespace
}  // namespace deltasim
