// Whole runs: statics stay at rest, energy is conserved in the coast case and its error shrinks
// with the tolerance, KLU and dense agree, the output grid is exact, and failures stop the run
// with a reason instead of spinning or returning garbage.
#include <gtest/gtest.h>

#include <atomic>
#include <tuple>
#include <vector>

#include <fmt/format.h>

#include "deltasim/config/case_file.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/simulation/simulate.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

using test::source_path;

using test::Recorder;

CaseConfig bundled(const std::string& name, const std::vector<std::string>& overrides = {}) {
  return load_case(source_path("cases/" + name), overrides);
}

class RunVariant : public ::testing::TestWithParam<std::string> {};
INSTANTIATE_TEST_SUITE_P(Variants, RunVariant, ::testing::Values("seed", "lumped", "rod"));

TEST_P(RunVariant, HoldingTorqueKeepsTheRobotAtRest) {
  Recorder rec;
  const RunSummary r = simulate(
      bundled("report-coast.toml", {"model.variant=" + GetParam(), "initial.platform_velocity=[0,0,0]"}), &rec);
  ASSERT_TRUE(r.complete) << r.failure;
  for (const Sample& s : rec.samples) {
    EXPECT_LT((s.q - rec.samples.front().q).cwiseAbs().maxCoeff(), 1e-10) << "t = " << s.t;
    EXPECT_LT(s.v.cwiseAbs().maxCoeff(), 1e-9);
  }
}

class RunVariantAndFormulation : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {};
INSTANTIATE_TEST_SUITE_P(All, RunVariantAndFormulation,
                         ::testing::Combine(::testing::Values("seed", "lumped", "rod"),
                                            ::testing::Values("index1", "baumgarte", "ggl", "minimal", "projection")));

TEST_P(RunVariantAndFormulation, CoastConservesEnergyBetterAsTheToleranceTightens) {
  const auto& [variant, formulation] = GetParam();
  std::vector<double> errors;
  for (const char* rtol : {"1e-6", "1e-8", "1e-10"}) {
    const RunSummary r = simulate(
        bundled("report-coast.toml",
                {"model.variant=" + variant, "solver.formulation=" + formulation, std::string("solver.rtol=") + rtol}),
        nullptr);
    ASSERT_TRUE(r.complete) << r.failure;
    errors.push_back(r.max_energy_error);
  }
  // Kinetic energy of the coast is about 0.02 J.
  EXPECT_LT(errors[2], 1e-8);
  EXPECT_LT(errors[1], errors[0]);
  EXPECT_LT(errors[2], errors[1]);
}

TEST(Simulate, KluAndDenseAgree) {
  Recorder klu, dense;
  const RunSummary a = simulate(bundled("report-pd.toml", {"solver.linear_solver=klu"}), &klu);
  const RunSummary b = simulate(bundled("report-pd.toml", {"solver.linear_solver=dense"}), &dense);
  ASSERT_TRUE(a.complete && b.complete);
  ASSERT_EQ(klu.samples.size(), dense.samples.size());
  double worst_phi = 0, worst_p = 0;
  for (std::size_t k = 0; k < klu.samples.size(); ++k) {
    worst_phi = std::max(worst_phi, (klu.samples[k].q - dense.samples[k].q).tail<3>().cwiseAbs().maxCoeff());
    worst_p = std::max(worst_p, (klu.samples[k].q - dense.samples[k].q).head<3>().cwiseAbs().maxCoeff());
  }
  // Roundoff differences shift a few steps; the paths agree inside the integration error
  // (about 7e-9 rad in phi at rtol 1e-8; the platform carries index-1 drift of ~2e-7 m).
  EXPECT_LT(worst_phi, 5e-9);
  EXPECT_LT(worst_p, 3e-7);
  EXPECT_NEAR(static_cast<double>(a.stats.steps), static_cast<double>(b.stats.steps),
              0.05 * static_cast<double>(a.stats.steps));
}

TEST(Simulate, SamplesSitExactlyOnTheOutputGrid) {
  Recorder rec;
  const RunSummary r = simulate(bundled("report-pd.toml", {"simulation.duration=0.25", "output.interval=0.01"}), &rec);
  ASSERT_TRUE(r.complete);
  ASSERT_EQ(rec.samples.size(), 26u);
  for (std::size_t k = 0; k < rec.samples.size(); ++k)
    EXPECT_NEAR(rec.samples[k].t, 0.01 * static_cast<double>(k), 1e-15);
  EXPECT_EQ(rec.samples.back().t, 0.25);
  EXPECT_LT(r.stats.steps, 400);  // the grid does not force steps
}

TEST(Simulate, OutputGridDoesNotShapeTheStepSequence) {
  const RunSummary coarse = simulate(bundled("report-pd.toml", {"output.interval=0.1"}), nullptr);
  const RunSummary fine = simulate(bundled("report-pd.toml", {"output.interval=0.0001"}), nullptr);
  EXPECT_EQ(coarse.stats.steps, fine.stats.steps);
  EXPECT_EQ(coarse.stats.residual_evals, fine.stats.residual_evals);
}

TEST(Simulate, AccuracyImprovesWithTolerance) {
  Recorder ref, loose, tight;
  simulate(bundled("report-pd.toml", {"solver.rtol=1e-12"}), &ref);
  simulate(bundled("report-pd.toml", {"solver.rtol=1e-6"}), &loose);
  simulate(bundled("report-pd.toml", {"solver.rtol=1e-9"}), &tight);
  // Motor angles: the platform position also carries the index-1 constraint drift.
  auto error = [&](const Recorder& r) {
    double e = 0;
    for (std::size_t k = 0; k < r.samples.size(); ++k)
      e = std::max(e, (r.samples[k].q - ref.samples[k].q).tail<3>().cwiseAbs().maxCoeff());
    return e;
  };
  EXPECT_LT(error(tight), 1e-8);
  EXPECT_LT(error(tight), error(loose) / 100);
}

TEST(Simulate, CollapsingStepSizeStopsWithAMessage) {
  // Multipliers in the error test at very tight tolerances: IDA crawls at order 1 (h ~ 3e-7 s).
  const RunSummary r = simulate(bundled("report-pd.toml", {"solver.multipliers_in_error_test=true", "solver.rtol=1e-11",
                                                           "solver.atol_multiplier=1e-12"}),
                                nullptr);
  ASSERT_FALSE(r.complete);
  EXPECT_NE(r.failure.find("step size collapsed"), std::string::npos) << r.failure;
  EXPECT_LT(r.stats.steps, 100000);
}

TEST(Simulate, CollapseMonitorUsesTheConfiguredWindow) {
  // IDA's first steps grow, so their mean is below the largest: a 10-step window that asks for
  // 99 % of the largest step trips as soon as it is full.
  const RunSummary r =
      simulate(bundled("report-pd.toml", {"solver.collapse_window=10", "solver.collapse_fraction=0.99"}), nullptr);
  ASSERT_FALSE(r.complete);
  EXPECT_NE(r.failure.find("the last 10 steps averaged"), std::string::npos) << r.failure;
  EXPECT_EQ(r.stats.steps, 10);
}

TEST(Simulate, DrivingIntoASingularityStopsAtTheMeasureThatTripped) {
  // Large constant torques drive the arms until the forearms become coplanar.
  Recorder rec;
  const RunSummary r =
      simulate(bundled("report-coast.toml", {"input.kind=constant", "input.torque=6.0",
                                             "initial.platform_velocity=[0,0,0]", "simulation.duration=3"}),
               &rec);
  ASSERT_FALSE(r.complete);
  EXPECT_NE(r.failure.find("singularity"), std::string::npos) << r.failure;
  ASSERT_GT(rec.samples.size(), 2u);
  EXPECT_LE(rec.samples.back().t, r.t_end);
  EXPECT_GT(r.t_end, rec.samples.back().t - 1e-3);
  // The stop time is where the measure crosses the margin (1e-3), to bisection accuracy.
  const Model m = build_model(bundled("report-coast.toml").robot, ModelConfig{});
  const SingularityMeasures last = singularity_measures(m, rec.samples.back().q);
  EXPECT_GT(std::min(last.serial.minCoeff(), last.parallel), 1e-3);
  EXPECT_NE(r.failure.find(fmt::format("t = {:.9g} s", r.t_end)), std::string::npos) << r.failure;
}

TEST(Simulate, LongSmoothRunsAreNotMistakenForACollapse) {
  const RunSummary r =
      simulate(bundled("report-coast-long.toml", {"simulation.duration=600", "output.interval=1"}), nullptr);
  EXPECT_TRUE(r.complete) << r.failure;
}

TEST(Simulate, AStopRequestEndsTheRunWithWhatWasComputed) {
  Recorder rec;
  std::atomic<bool> stop{true};
  const RunSummary r = simulate(bundled("report-pd.toml"), &rec, {}, &stop);
  ASSERT_FALSE(r.complete);
  EXPECT_NE(r.failure.find("interrupted"), std::string::npos) << r.failure;
  EXPECT_EQ(r.stats.steps, 1);
  EXPECT_GE(rec.samples.size(), 1u);
}

TEST(Simulate, SampledControlHoldsTheTorqueBetweenSamples) {
  Recorder sampled, continuous;
  const RunSummary a =
      simulate(bundled("report-pd.toml", {"input.sample_rate=1000", "output.interval=1e-4", "simulation.duration=0.2"}),
               &sampled);
  simulate(bundled("report-pd.toml", {"output.interval=1e-4", "simulation.duration=0.2"}), &continuous);
  ASSERT_TRUE(a.complete) << a.failure;
  // Within each 1 ms hold the torque is constant; it changes at the samples.
  int changes = 0;
  for (std::size_t k = 1; k < sampled.samples.size(); ++k) {
    // A controller sample (a multiple of 1 ms) at either end of this output interval.
    const double t_a = sampled.samples[k - 1].t, t_b = sampled.samples[k].t;
    const bool at_sample = std::floor((t_b + 1e-12) / 1e-3) != std::floor((t_a - 1e-12) / 1e-3);
    const double jump = (sampled.samples[k].tau - sampled.samples[k - 1].tau).cwiseAbs().maxCoeff();
    if (!at_sample) {
      EXPECT_EQ(jump, 0.0) << "t = " << sampled.samples[k].t;
    }
    if (jump > 0) ++changes;
  }
  EXPECT_GT(changes, 150);
  // A 1 kHz loop behaves nearly like the continuous one here (the plant's bandwidth is ~10 Hz).
  double worst = 0;
  for (std::size_t k = 0; k < sampled.samples.size(); ++k)
    worst = std::max(worst, (sampled.samples[k].q - continuous.samples[k].q).tail<3>().cwiseAbs().maxCoeff());
  EXPECT_LT(worst, 1e-2);
  EXPECT_GT(worst, 1e-6);  // but not identically
}

TEST(Simulate, StepLimitStopsTheRunWithTheTimeReached) {
  // A step limit far below what the case needs.
  const RunSummary r = simulate(bundled("report-pd.toml", {"solver.max_steps=20"}), nullptr);
  ASSERT_FALSE(r.complete);
  EXPECT_NE(r.failure.find("max_steps"), std::string::npos) << r.failure;
  EXPECT_NE(r.failure.find("t = "), std::string::npos);
  EXPECT_EQ(r.stats.steps, 20);
}

}  // namespace
}  // namespace deltasim
