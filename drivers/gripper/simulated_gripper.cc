#include "drivers/gripper/simulated_gripper.h"

#include <algorithm>
#include <cmath>

namespace graspflow::drivers {

// Within this of where they stop, the fingers are there: a step that ends so near snaps to
// it, and state() says they are not moving. One tolerance for both, else a step shorter than it (a loop that came
// round fast) left the fingers "not moving" a hair short of the cloth, and not holding.
constexpr double kThere = 1e-6;

void SimulatedGripper::move_to(double width_m, double force_n, double speed) {
  target_ = width_m;
  commanded_force_ = force_n;
  speed_ = speed;
  if (target_ > width_) {  // opening lets go
    holding_ = false;
    force_ = 0;
  }
}

void SimulatedGripper::step(double dt) {
  const double stop = target_ < object_ && width_ >= object_ ? object_ : target_;
  const double step = speed_ * dt;
  if (std::abs(stop - width_) <= step) {
    width_ = stop;
  } else {
    width_ += stop > width_ ? step : -step;
    if (std::abs(stop - width_) <= kThere) width_ = stop;
  }
  if (width_ == object_ && target_ < object_ && object_ > 0) {
    holding_ = true;
    force_ = commanded_force_;
  }
}

GripperState SimulatedGripper::state() const {
  GripperState s;
  s.width_m = width_;
  s.force_n = force_;
  s.holding = holding_;
  const double stop = target_ < object_ && object_ > 0 ? object_ : target_;
  s.moving = std::abs(width_ - stop) > kThere;
  return s;
}

}  // namespace graspflow::drivers
