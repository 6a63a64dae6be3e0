// The gripper behind graspflow-gripper-driver: a parallel two-finger gripper. SimulatedGripper
// ships; a real gripper's backend implements the same calls.
#pragma once

namespace graspflow::drivers {

struct GripperState {
  double width_m = 0;   ///< opening now
  double force_n = 0;   ///< grip force applied now
  bool moving = false;
  bool holding = false; ///< the fingers stopped on something before their target width
};

class GripperBackend {
 public:
  virtual ~GripperBackend() = default;
  /// Moves the fingers to `width_m` (opening, or closing with up to `force_n`) at `speed` m/s.
  virtual void move_to(double width_m, double force_n, double speed) = 0;
  virtual void step(double dt) = 0;
  virtual GripperState state() const = 0;
};

}  // namespace graspflow::drivers
