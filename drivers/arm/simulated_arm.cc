#include "drivers/arm/simulated_arm.h"

#include <algorithm>
#include <cmath>

namespace graspflow::drivers {

namespace {
double distance(const Vec3& a, const Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}
// The shortest signed turn from a to b.
double angle_to(double a, double b) { return std::remainder(b - a, 2 * M_PI); }
}  // namespace

SimulatedArm::SimulatedArm(ArmPose start, ArmDynamics dynamics) : dyn_(dynamics), pose_(start), goal_(start) {}

void SimulatedArm::move_to(const ArmPose& goal, double max_speed) {
  goal_ = goal;
  speed_limit_ = std::min(max_speed, dyn_.max_speed);
  holding_ = false;
}

void SimulatedArm::hold() {
  holding_ = true;
  speed_limit_ = 0;
}

void SimulatedArm::step(double dt) {
  if (dt <= 0) return;
  if (holding_) {
    // Brake along the current direction; once at rest the goal is wherever the arm stopped.
    const double v = std::max(0.0, speed_ - dyn_.max_accel * dt);
    for (int i = 0; i < 3; ++i) pose_.position[i] += direction_[i] * 0.5 * (speed_ + v) * dt;
    speed_ = v;
    goal_ = pose_;
    return;
  }
  const double remaining = distance(pose_.position, goal_.position);
  if (remaining > 1e-9) {
    for (int i = 0; i < 3; ++i) direction_[i] = (goal_.position[i] - pose_.position[i]) / remaining;
    // The fastest speed from which the arm can still stop at the goal, within the limits.
    const double brake = std::sqrt(2 * dyn_.max_accel * remaining);
    const double target = std::min(speed_limit_, brake);
    speed_ = target > speed_ ? std::min(target, speed_ + dyn_.max_accel * dt) : target;
    const double step = std::min(remaining, speed_ * dt);
    for (int i = 0; i < 3; ++i) pose_.position[i] += direction_[i] * step;
    if (step >= remaining) {
      pose_.position = goal_.position;
      speed_ = 0;
    }
  } else {
    speed_ = 0;
  }
  for (int i = 0; i < 3; ++i) {
    const double turn = angle_to(pose_.rpy[i], goal_.rpy[i]);
    const double max_turn = dyn_.max_angular_speed * dt;
    pose_.rpy[i] = std::remainder(pose_.rpy[i] + std::clamp(turn, -max_turn, max_turn), 2 * M_PI);
  }
}

ArmState SimulatedArm::state() const {
  ArmState s;
  s.pose = pose_;
  s.goal = goal_;
  s.speed = speed_;
  bool wrist_there = true;
  for (int i = 0; i < 3; ++i) wrist_there = wrist_there && std::abs(angle_to(pose_.rpy[i], goal_.rpy[i])) < 1e-3;
  s.moving = speed_ > 0 || distance(pose_.position, goal_.position) > dyn_.goal_tolerance || !wrist_there;
  return s;
}

}  // namespace graspflow::drivers
