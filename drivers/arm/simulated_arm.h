// SimulatedArm: the tool point moves in a straight line to its goal under a speed and an
// acceleration limit (a trapezoidal profile: it brakes so as to stop at the goal), and the
// wrist turns towards its goal orientation at a limited angular speed.
#pragma once

#include "drivers/arm/backend.h"

namespace graspflow::drivers {

struct ArmDynamics {
  double max_speed = 0.5;          ///< m/s
  double max_accel = 1.0;          ///< m/s^2
  double max_angular_speed = 2.0;  ///< rad/s, each wrist angle
  double goal_tolerance = 0.001;   ///< m: at the goal within this
};

class SimulatedArm : public ArmBackend {
 public:
  SimulatedArm(ArmPose start, ArmDynamics dynamics);
  void move_to(const ArmPose& goal, double max_speed) override;
  void hold() override;
  void step(double dt) override;
  ArmState state() const override;

 private:
  ArmDynamics dyn_;
  ArmPose pose_, goal_;
  double speed_ = 0;
  double speed_limit_ = 0;
  bool holding_ = false;
  Vec3 direction_{};  // of the current motion, unit
};

}  // namespace graspflow::drivers
