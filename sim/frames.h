// The robot's frame conventions, shared by everything that turns poses into rotations: ROS's
// REP 103 (a body's x forward, y left, z up; a camera's optical frame x right, y down, z
// forward) and roll, pitch and yaw as arm_status_t carries them, R = Rz(yaw) Ry(pitch) Rx(roll).
#pragma once

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>

namespace graspflow::sim {

inline cv::Matx33d rpy_matrix(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch), sp = std::sin(pitch),
               cy = std::cos(yaw), sy = std::sin(yaw);
  return cv::Matx33d(cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
                     sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,  //
                     -sp, cp * sr, cp * cr);
}

/// Roll, pitch and yaw of a rotation (the inverse of rpy_matrix, pitch in [-pi/2, pi/2]).
inline cv::Vec3d rpy_of(const cv::Matx33d& r) {
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  return {std::atan2(r(2, 1), r(2, 2)), pitch, std::atan2(r(1, 0), r(0, 0))};
}

/// A camera's optical axes in its body's: optical x (right) is body -y, optical y (down) is
/// body -z, optical z (forward) is body x.
inline cv::Matx33d optical_to_body() { return cv::Matx33d(0, 0, 1, -1, 0, 0, 0, -1, 0); }

}  // namespace graspflow::sim
