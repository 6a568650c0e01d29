// Torque inputs: each kind gives the torque its definition says, with the derivatives the
// Jacobian needs.
#include <gtest/gtest.h>

#include <cmath>

#include "deltasim/model/statics.hpp"
#include "deltasim/model/torque_input.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

TEST(TorqueInput, EveryKindFollowsItsDefinition) {
  const Model m = test::report_model(Variant::lumped);
  const Vec6 q0 = *pose_from_angles(m, Vec3(0.5, 0.5, 0.5));
  InputConfig in;
  in.motors[0].kind = InputKind::constant;
  in.motors[0].torque = -1.25;
  in.motors[1].kind = InputKind::sinusoid;
  in.motors[1].offset = 0.5;
  in.motors[1].amplitude = 2.0;
  in.motors[1].frequency = 3.0;
  in.motors[1].phase = 0.25;
  in.motors[2].kind = InputKind::table;
  in.motors[2].table_time = {0.0, 1.0, 3.0};
  in.motors[2].table_torque = {0.0, 2.0, -2.0};
  const TorqueInput input(m, in, q0);
  const ActuatorState s = input.initial_state();
  const Vec6 v = Vec6::Zero();
  for (double t : {0.0, 0.3, 1.0, 2.0, 3.5}) {
    EXPECT_EQ(input.motor(s, 0, t, q0, v, nullptr).value, -1.25);
    EXPECT_NEAR(input.motor(s, 1, t, q0, v, nullptr).value, 0.5 + 2.0 * std::sin(2 * M_PI * 3.0 * t + 0.25), 1e-14);
  }
  EXPECT_NEAR(input.motor(s, 2, 0.5, q0, v, nullptr).value, 1.0, 1e-14);
  EXPECT_NEAR(input.motor(s, 2, 2.0, q0, v, nullptr).value, 0.0, 1e-14);
  EXPECT_NEAR(input.motor(s, 2, 3.5, q0, v, nullptr).value, -2.0, 1e-14);  // held after the last row
}

TEST(TorqueInput, PdTracksItsReferenceWithHoldingFeedForward) {
  const Model m = test::report_model(Variant::lumped);
  const Vec6 q0 = *pose_from_angles(m, Vec3(0.5, 0.5, 0.5));
  InputConfig in;
  for (auto& c : in.motors) {
    c.kind = InputKind::pd;
    c.kp = 200;
    c.kd = 5;
    c.amplitude = 0.2;
    c.frequency = 1;
  }
  const TorqueInput input(m, in, q0);
  const ActuatorState s = input.initial_state();
  const double hold = static_equilibrium(m, q0).torque[0];
  Vec6 q = q0, v = Vec6::Zero();
  q[3] = 0.45;
  v[3] = 0.3;
  const double t = 0.1, w = 2 * M_PI;
  const double ref = 0.5 + 0.2 * std::sin(w * t), ref_rate = 0.2 * w * std::cos(w * t);
  const MotorTorque tau = input.motor(s, 0, t, q, v, nullptr);
  EXPECT_NEAR(tau.value, hold + 200 * (ref - 0.45) + 5 * (ref_rate - 0.3), 1e-12);
  EXPECT_EQ(tau.d_angle, -200);
  EXPECT_EQ(tau.d_rate, -5);
  EXPECT_NEAR(input.reference(s, 0, t), ref, 1e-15);
  // At the initial pose and t = 0 with zero amplitude the torque is exactly the holding torque.
  for (auto& c : in.motors) c.amplitude = 0;
  const TorqueInput still(m, in, q0);
  EXPECT_NEAR(still.motor(still.initial_state(), 1, 0.0, q0, Vec6::Zero(), nullptr).value, hold, 1e-15);
}

}  // namespace
}  // namespace deltasim
