// SimulatedGripper: fingers that move at a set speed; closing, they stop on an object of
// `object_width_m` (the cloth between them) when the target is narrower than it, and then
// press with the commanded force: the gripper is holding. With object_width_m = 0 there is
// nothing to hold.
#pragma once

#include "drivers/gripper/backend.h"

namespace graspflow::drivers {

class SimulatedGripper : public GripperBackend {
 public:
  SimulatedGripper(double width_m, double object_width_m) : width_(width_m), target_(width_m), object_(object_width_m) {}
  void move_to(double width_m, double force_n, double speed) override;
  void step(double dt) override;
  GripperState state() const override;

 private:
  double width_, target_, object_;
  double force_ = 0, commanded_force_ = 0, speed_ = 0.05;
  bool holding_ = false;
};

}  // namespace graspflow::drivers
