// The model/data split of the actuators: a DriveSystem is const once built and each run keeps its
// own ActuatorState, so two states on one DriveSystem switch, sample and evaluate independently,
// also on two threads at once.
#include <gtest/gtest.h>

#include <array>
#include <string>
#include <thread>
#include <vector>

#include "deltasim/config/case_file.hpp"
#include "deltasim/formulation/make_formulation.hpp"
#include "deltasim/model/drive_system.hpp"
#include "deltasim/model/initial_pose.hpp"
#include "deltasim/simulation/case.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

struct Drives {
  CaseConfig config;
  Model model;
  MechanicalPose pose;
  DriveSystem drives;
  explicit Drives(const std::vector<std::string>& overrides)
      : config(load_case(test::source_path("cases/pick-and-place.toml"), overrides)),
        model(build_model(config)),
        pose(resolve_initial_pose(model, config.initial)),
        drives(model, config.drive, config.trajectory, pose.q) {}

  /// Every limit engaged on its upper side.
  void engage_every_limit(ActuatorState& s) const {
    std::vector<int> crossed(static_cast<std::size_t>(drives.root_count()), 0);
    for (std::size_t k = 0; k < crossed.size(); k += 2) crossed[k] = 1;
    std::vector<ActuatorEvent> events;
    ASSERT_TRUE(drives.switch_modes(s, 0.1, pose.q, pose.v, nullptr, crossed.data(), events));
  }
};

/// The residual, the Jacobian and the root functions of `f` at the times `ts` (at its initial
/// values), one after the other, as one vector.
std::vector<double> evaluations(const Formulation& f, const InitialValues& iv, const std::vector<double>& ts) {
  const int n = f.size();
  std::vector<double> out;
  Eigen::VectorXd r(n), g(f.root_count());
  Eigen::MatrixXd J(n, n);
  for (double t : ts) {
    f.residual(t, iv.y.data(), iv.yp.data(), r.data());
    J.setZero();
    f.jacobian(t, iv.y.data(), iv.yp.data(), 10.0, J);
    f.roots(t, iv.y.data(), g.data());
    out.insert(out.end(), r.data(), r.data() + n);
    out.insert(out.end(), J.data(), J.data() + J.size());
    out.insert(out.end(), g.data(), g.data() + g.size());
  }
  return out;
}

TEST(ActuatorState, TwoStatesOnOneDriveSystemSwitchAndEvaluateIndependently) {
  const Drives d({"solver.formulation=index1"});
  ActuatorState a = d.drives.initial_state(), b = d.drives.initial_state();
  const auto fa = make_formulation(d.model, {d.drives, a}, d.config.solver);
  const auto fb = make_formulation(d.model, {d.drives, b}, d.config.solver);
  const InitialValues iv = fa->initial_values(d.pose, 0.0);
  const std::vector<double> ts = {0.1, 0.37, 0.37, 0.1};
  const std::vector<double> free = evaluations(*fa, iv, ts);

  d.engage_every_limit(b);
  EXPECT_EQ(a.current_mode, (std::array<int, 3>{})) << "switching one state changed the other";
  EXPECT_EQ(a.voltage_mode, (std::array<int, 3>{}));
  EXPECT_EQ(b.voltage_mode, (std::array<int, 3>{1, 1, 1}));
  // Interleaved at different times (each state has its own reference cache): a gives what it gave
  // alone, b what a fresh state with the same switching gives, and the two differ.
  const std::vector<double> limited = evaluations(*fb, iv, {0.37});
  EXPECT_EQ(evaluations(*fa, iv, ts), free);
  ActuatorState c = d.drives.initial_state();
  d.engage_every_limit(c);
  EXPECT_EQ(evaluations(*make_formulation(d.model, {d.drives, c}, d.config.solver), iv, {0.37}), limited);
  EXPECT_NE(limited, evaluations(*fa, iv, {0.37}));
}

TEST(ActuatorState, TwoStatesOnOneDriveSystemHoldTheirOwnSamples) {
  const Drives d({"drive.position_loop.sample_rate=1000", "solver.formulation=index1"});
  ActuatorState a = d.drives.initial_state(), b = d.drives.initial_state(), alone = d.drives.initial_state();
  Vec6 q = d.pose.q;
  q[kArms] += 1e-3;  // at the second sample b's controller sees motor 1 off its reference
  for (ActuatorState* s : {&a, &b, &alone}) d.drives.sample(*s, 0.0, d.pose.q, d.pose.v, nullptr);
  d.drives.sample(b, 1e-3, q, d.pose.v, nullptr);
  d.drives.sample(a, 1e-3, d.pose.q, d.pose.v, nullptr);
  EXPECT_NE(a.held_reference[0], b.held_reference[0]);
  EXPECT_NE(a.held_integrator[0], b.held_integrator[0]);
  EXPECT_EQ(a.held_reference[1], b.held_reference[1]);
  d.drives.sample(alone, 1e-3, d.pose.q, d.pose.v, nullptr);
  EXPECT_EQ(a.held_reference, alone.held_reference);
  EXPECT_EQ(a.held_integrator, alone.held_integrator);
}

TEST(ActuatorState, RunsOnTwoThreadsShareOneDriveSystem) {
  // Two runs' worth of evaluations at once on one const DriveSystem, one state free and one with
  // every limit engaged, each over its own times: each gives what it gives on its own.
  const Drives d({"solver.formulation=index1"});
  std::vector<double> ta, tb;
  for (int k = 0; k < 200; ++k) ta.push_back(1e-3 * k), tb.push_back(1.2 - 1e-3 * k);
  ActuatorState a = d.drives.initial_state(), b = d.drives.initial_state();
  d.engage_every_limit(b);
  const auto fa = make_formulation(d.model, {d.drives, a}, d.config.solver);
  const auto fb = make_formulation(d.model, {d.drives, b}, d.config.solver);
  const InitialValues iv = fa->initial_values(d.pose, 0.0);
  std::vector<double> on_a, on_b;
  std::thread run_a([&] { on_a = evaluations(*fa, iv, ta); });
  std::thread run_b([&] { on_b = evaluations(*fb, iv, tb); });
  run_a.join();
  run_b.join();
  EXPECT_EQ(on_a, evaluations(*fa, iv, ta));
  EXPECT_EQ(on_b, evaluations(*fb, iv, tb));
}

}  // namespace
}  // namespace deltasim
