// ARKODE on the task-space ODE (solver.integrator = arkode): sampled control at one step per
// controller sample and more accurate than IDA's restarts, energy conservation on the coasting
// robot, agreement with IDA, limits located by root finding, and the refusals.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "deltasim/config/case_file.hpp"
#include "deltasim/formulation/make_formulation.hpp"
#include "deltasim/integrator/integrator.hpp"
#include "deltasim/model/torque_input.hpp"
#include "deltasim/simulation/simulate.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

using test::Recorder;
using test::source_path;

CaseConfig bundled(const std::string& name, std::vector<std::string> overrides = {}) {
  return load_case(source_path("cases/" + name), overrides);
}

/// Largest |phi - phi_ref| over the samples (same output grid).
double phi_error(const Recorder& run, const Recorder& ref) {
  EXPECT_EQ(run.samples.size(), ref.samples.size());
  double worst = 0;
  for (std::size_t k = 0; k < std::min(run.samples.size(), ref.samples.size()); ++k)
    worst = std::max(worst, (run.samples[k].q.tail<3>() - ref.samples[k].q.tail<3>()).lpNorm<Eigen::Infinity>());
  return worst;
}

TEST(Arkode, SampledTorqueControlTakesOneStepPerSampleAndBeatsIdasRestarts) {
  // report-pd's PD loop at 1 kHz, torque held between samples: the explicit method restarts at
  // full order at each sample; IDA's BDF history across the jump costs it steps and accuracy.
  const std::vector<std::string> sampled = {"input.sample_rate=1000"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> o = sampled;
    o.insert(o.end(), extra.begin(), extra.end());
    return bundled("report-pd.toml", o);
  };
  Recorder ref, ida, ark;
  ASSERT_TRUE(
      simulate(with({"solver.integrator=ida", "solver.formulation=minimal", "solver.rtol=1e-12"}), &ref).complete);
  const RunSummary si = simulate(with({"solver.integrator=ida"}), &ida);
  EXPECT_EQ(resolved_solver(with({})).integrator, IntegratorKind::arkode);  // the default for sampled control
  EXPECT_EQ(resolved_solver(bundled("report-pd.toml")).integrator, IntegratorKind::ida);  // and not otherwise
  // Order 3 under sampled control (the step is the sample interval), 4 otherwise, unless given.
  EXPECT_EQ(resolved_solver(with({})).arkode_order, SolverConfig::kArkodeOrderSampled);
  EXPECT_EQ(resolved_solver(bundled("report-pd.toml", {"solver.integrator=arkode"})).arkode_order,
            SolverConfig::kArkodeOrderContinuous);
  EXPECT_EQ(resolved_solver(with({"solver.integrator=arkode", "solver.arkode_order=5"})).arkode_order, 5);
  EXPECT_FALSE(resolved_solver(bundled("report-pd.toml")).arkode_order.has_value());  // IDA has none
  const RunSummary sa = simulate(with({"solver.integrator=arkode"}), &ark);
  ASSERT_TRUE(si.complete && sa.complete) << si.failure << sa.failure;
  const double samples = 2000;  // 2 s at 1 kHz
  EXPECT_LE(sa.stats.steps, 1.1 * samples) << sa.stats.steps;
  EXPECT_GT(si.stats.steps, 2.5 * samples) << si.stats.steps;  // why ARKODE is there
  const double e_ark = phi_error(ark, ref), e_ida = phi_error(ida, ref);
  EXPECT_LT(e_ark, e_ida) << e_ark << " vs " << e_ida;
  EXPECT_LT(e_ark, 1e-8);
  EXPECT_LT(sa.max_constraint, 1e-14);  // the task-space ODE: no drift
}

TEST(Arkode, SampledDriveLoopStaysWithinTwoAndAHalfStepsPerSample) {
  // The default cycle with its position loop at 1 kHz: the current loop (implicit part) answers
  // each new held reference; the phi error stays at or below the continuous IDA run's.
  const std::vector<std::string> tight = {"solver.integrator=ida", "solver.formulation=minimal", "solver.rtol=1e-10"};
  Recorder ref_s, ref_c, ark, ida_c;
  ASSERT_TRUE(
      simulate(bundled("pick-and-place.toml", {"drive.position_loop.sample_rate=1000", tight[0], tight[1], tight[2]}),
               &ref_s)
          .complete);
  ASSERT_TRUE(simulate(bundled("pick-and-place.toml", tight), &ref_c).complete);
  const RunSummary sa = simulate(
      bundled("pick-and-place.toml", {"drive.position_loop.sample_rate=1000", "solver.integrator=arkode"}), &ark);
  const RunSummary sc = simulate(bundled("pick-and-place.toml"), &ida_c);
  ASSERT_TRUE(sa.complete && sc.complete) << sa.failure << sc.failure;
  EXPECT_LE(sa.stats.steps, 2.5 * 1200) << sa.stats.steps;
  EXPECT_LE(phi_error(ark, ref_s), phi_error(ida_c, ref_c))
      << phi_error(ark, ref_s) << " vs " << phi_error(ida_c, ref_c);
}

TEST(Arkode, ConservesEnergyOnTheCoastingRobot) {
  // No inputs, no friction: kinetic + potential energy is constant up to the integration error.
  for (int order : {4, 5, 8}) {
    const RunSummary r = simulate(
        bundled("report-coast.toml", {"solver.integrator=arkode", "solver.arkode_order=" + std::to_string(order)}),
        nullptr);
    ASSERT_TRUE(r.complete) << r.failure;
    EXPECT_LT(r.max_energy_error, 1e-6) << "order " << order;
    EXPECT_LT(r.max_constraint, 1e-14);
  }
}

TEST(Arkode, LocatesTheCurrentLimitLikeIda) {
  // A current limit below the cycle's peak: the same saturation events, at the same times.
  const std::vector<std::string> o = {"drive.current_loop.current_limit=7", "simulation.duration=0.6"};
  std::vector<std::string> oa = o;
  oa.push_back("solver.integrator=arkode");
  const RunSummary ida = simulate(bundled("pick-and-place.toml", o), nullptr);
  const RunSummary ark = simulate(bundled("pick-and-place.toml", oa), nullptr);
  ASSERT_TRUE(ida.complete && ark.complete) << ida.failure << ark.failure;
  ASSERT_GT(ida.events.size(), 0u);
  ASSERT_EQ(ark.events.size(), ida.events.size());
  for (std::size_t k = 0; k < ida.events.size(); ++k) {
    EXPECT_EQ(ark.events[k].motor, ida.events[k].motor);
    EXPECT_EQ(ark.events[k].engaged, ida.events[k].engaged);
    EXPECT_NEAR(ark.events[k].t, ida.events[k].t, 1e-4) << "event " << k;
  }
}

/// The default case with a weak drive sampled at 1 kHz, 0.4 s: its voltage limits engage, and
/// near t = 0.2 s one releases at a controller sample.
CaseConfig weak_drive(std::vector<std::string> extra) {
  const std::vector<std::string> weak = {"drive.position_loop.sample_rate=1000", "drive.current_loop.current_limit=6",
                                         "drive.current_loop.voltage_limit=20", "simulation.duration=0.4"};
  extra.insert(extra.begin(), weak.begin(), weak.end());
  return bundled("pick-and-place.toml", extra);
}

TEST(Arkode, ALimitAControllerSampleJumpsAcrossSwitchesAtTheSample) {
  // A weak drive sampled at 1 kHz: near t = 0.2 s arm 1's voltage leaves its limit because the
  // held current reference jumps at a sample, not because anything crosses within a step. A
  // restarted ARKODE starts past that crossing: the driver must switch the mode at the sample,
  // or the arm stays at -20 V and the robot runs off (it once reached a serial singularity).
  Recorder ark, ida;
  const RunSummary a = simulate(weak_drive({"solver.integrator=arkode"}), &ark);
  const RunSummary i =
      simulate(weak_drive({"solver.integrator=ida", "solver.formulation=minimal", "solver.rtol=1e-9"}), &ida);
  ASSERT_TRUE(a.complete) << a.failure;
  ASSERT_TRUE(i.complete) << i.failure;
  EXPECT_LT(phi_error(ark, ida), 1e-4);
  bool released_at_a_sample = false;
  for (const ActuatorEvent& e : a.events) {
    const double samples = e.t * 1000.0;
    if (e.limit == ActuatorEvent::voltage && !e.engaged && std::abs(samples - std::round(samples)) < 1e-9)
      released_at_a_sample = true;
  }
  EXPECT_TRUE(released_at_a_sample);
  ASSERT_EQ(a.events.size(), i.events.size());
  for (std::size_t k = 0; k < a.events.size(); ++k) {
    EXPECT_EQ(a.events[k].motor, i.events[k].motor) << "event " << k;
    EXPECT_EQ(a.events[k].limit, i.events[k].limit) << "event " << k;
    EXPECT_EQ(a.events[k].engaged, i.events[k].engaged) << "event " << k;
    EXPECT_NEAR(a.events[k].t, i.events[k].t, 1e-4) << "event " << k;
  }
}

TEST(Arkode, IdaSwitchesAtTheSampleTooAndRestartsFromConsistentRates) {
  // The same weak drive on IDA's formulations: the switch at a sample restarts IDA with the
  // drive states' rates of the new mode, and a projecting formulation may project right after
  // that restart (IDA has no y' to interpolate there).
  Recorder ref;
  ASSERT_TRUE(
      simulate(weak_drive({"solver.integrator=ida", "solver.formulation=minimal", "solver.rtol=1e-9"}), &ref).complete);
  for (const char* formulation : {"baumgarte", "projection", "index1"}) {
    SCOPED_TRACE(formulation);
    Recorder run;
    const RunSummary r =
        simulate(weak_drive({"solver.integrator=ida", fmt::format("solver.formulation={}", formulation)}), &run);
    ASSERT_TRUE(r.complete) << r.failure;
    EXPECT_LT(phi_error(run, ref), 1e-3);
    EXPECT_GT(r.restarts, 0);
    bool at_a_sample = false;
    for (const ActuatorEvent& e : r.events) {
      const double samples = e.t * 1000.0;
      at_a_sample = at_a_sample || std::abs(samples - std::round(samples)) < 1e-9;
    }
    EXPECT_TRUE(at_a_sample);
  }
}

TEST(Arkode, NeedsTheTaskSpaceOde) {
  // The case file names the conflict at the key; the library refuses a DAE form too.
  EXPECT_THROW(bundled("report-pd.toml", {"solver.integrator=arkode", "solver.formulation=index1"}), CaseError);
  CaseConfig c = bundled("report-pd.toml", {"solver.integrator=arkode"});
  EXPECT_EQ(c.solver.formulation, FormulationKind::minimal);  // chosen for it when not given
  c.solver.formulation = FormulationKind::index1;
  EXPECT_THROW(simulate(c, nullptr), SimulationError);
  EXPECT_THROW(bundled("report-pd.toml", {"solver.integrator=arkode", "solver.arkode_order=9"}), CaseError);
  // Order 2 is explicit only: the drives' additive methods start at 3. The case file says so at
  // its key; a config built in code is refused by the integrator.
  EXPECT_THROW(bundled("pick-and-place.toml", {"solver.integrator=arkode", "solver.arkode_order=2"}), CaseError);
  CaseConfig drives = bundled("pick-and-place.toml", {"solver.integrator=arkode"});
  drives.solver.arkode_order = 2;
  EXPECT_THROW(simulate(drives, nullptr), SimulationError);
}

}  // namespace
}  // namespace deltasim
