// The arm behind graspflow-arm-driver. The driver validates every command before it gets here;
// a backend only moves. SimulatedArm ships; a real robot's backend implements the same four
// calls (and its step() reads the robot's state instead of integrating it).
#pragma once

#include <array>

namespace graspflow::drivers {

using Vec3 = std::array<double, 3>;

struct ArmPose {
  Vec3 position{};  ///< tool point, base frame, metres
  Vec3 rpy{};       ///< tool orientation, radians
};

struct ArmState {
  ArmPose pose;
  ArmPose goal;
  double speed = 0;  ///< m/s of the tool point
  bool moving = false;
};

class ArmBackend {
 public:
  virtual ~ArmBackend() = default;
  /// Starts a motion to `goal` at up to `max_speed` (m/s), replacing any motion under way.
  virtual void move_to(const ArmPose& goal, double max_speed) = 0;
  /// Brings the arm to rest where it is, as fast as its limits allow, and keeps it there.
  virtual void hold() = 0;
  /// Advances by dt seconds (simulation) or reads the robot (real backends).
  virtual void step(double dt) = 0;
  virtual ArmState state() const = 0;
};

}  // namespace graspflow::drivers
