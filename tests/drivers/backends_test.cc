// The drivers' simulated arm and gripper.
#include <gtest/gtest.h>

#include <algorithm>

#include "drivers/arm/simulated_arm.h"
#include "drivers/gripper/simulated_gripper.h"

namespace graspflow {
namespace {

TEST(SimulatedArm, ReachesItsGoalWithinItsSpeedAndAccelerationLimits) {
  drivers::ArmDynamics dyn;
  dyn.max_speed = 0.4;
  dyn.max_accel = 1.0;
  drivers::SimulatedArm arm({{0, 0, 0}, {0, 0, 0}}, dyn);
  arm.move_to({{0.5, 0, 0}, {0, 0, 0.5}}, 1.0);  // asks for more speed than the arm allows
  double t = 0, prev_speed = 0, top = 0;
  while (arm.state().moving && t < 10) {
    arm.step(0.002);
    t += 0.002;
    const double v = arm.state().speed;
    top = std::max(top, v);
    EXPECT_LE(v, 0.4 + 1e-9);
    EXPECT_LE(v - prev_speed, 1.0 * 0.002 + 1e-9);
    prev_speed = v;
  }
  EXPECT_NEAR(arm.state().pose.position[0], 0.5, 1e-9);
  EXPECT_NEAR(arm.state().pose.rpy[2], 0.5, 1e-3);
  EXPECT_NEAR(top, 0.4, 1e-6);
  // 0.4 s each to speed up and to brake (0.08 m each), 0.34 m cruising at 0.4 m/s (0.85 s):
  // 1.65 s in all.
  EXPECT_NEAR(t, 1.65, 0.02);
}

TEST(SimulatedArm, HoldBrakesToAStopShortOfTheGoal) {
  drivers::SimulatedArm arm({{0, 0, 0}, {0, 0, 0}}, {});
  arm.move_to({{1, 0, 0}, {0, 0, 0}}, 0.5);
  for (int i = 0; i < 250; ++i) arm.step(0.002);
  arm.hold();
  for (int i = 0; i < 1000; ++i) arm.step(0.002);
  const auto s = arm.state();
  EXPECT_EQ(s.speed, 0);
  EXPECT_FALSE(s.moving);
  EXPECT_LT(s.pose.position[0], 0.5);
  EXPECT_EQ(s.goal.position[0], s.pose.position[0]);
}

TEST(SimulatedGripper, ClosingOnClothHoldsItWithTheCommandedForce) {
  drivers::SimulatedGripper gripper(0.08, 0.004);
  gripper.move_to(0.0, 15, 0.05);
  for (int i = 0; i < 1000; ++i) gripper.step(0.002);
  auto s = gripper.state();
  EXPECT_TRUE(s.holding);
  EXPECT_FALSE(s.moving);
  EXPECT_NEAR(s.width_m, 0.004, 1e-9);
  EXPECT_EQ(s.force_n, 15);
  gripper.move_to(0.06, 0, 0.05);
  for (int i = 0; i < 1000; ++i) gripper.step(0.002);
  s = gripper.state();
  EXPECT_FALSE(s.holding);
  EXPECT_NEAR(s.width_m, 0.06, 1e-9);

  // Steps shorter than the fingers' tolerance (a driver loop that came round fast): at no
  // step do they say they stopped before they hold.
  drivers::SimulatedGripper fine(0.01, 0.004);
  fine.move_to(0.0, 15, 0.05);
  for (int i = 0; i < 20000; ++i) {
    fine.step(1e-5);  // 0.5 um a step
    const auto st = fine.state();
    ASSERT_TRUE(st.moving || st.holding) << "step " << i << ": stopped at " << st.width_m << " m, not holding";
  }
  EXPECT_TRUE(fine.state().holding);

  drivers::SimulatedGripper empty(0.08, 0.0);
  empty.move_to(0.0, 15, 0.05);
  for (int i = 0; i < 1000; ++i) empty.step(0.002);
  EXPECT_FALSE(empty.state().holding);
  EXPECT_EQ(empty.state().width_m, 0.0);
}

}  // namespace
}  // namespace graspflow
