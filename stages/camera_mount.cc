#include "stages/camera_mount.h"

#include <cmath>

#include "sim/frames.h"

namespace graspflow::vision {

CameraPose CameraPose::from_body(const cv::Vec3d& xyz, double roll, double pitch, double yaw) {
  CameraPose pose;
  pose.rotation = sim::rpy_matrix(roll, pitch, yaw) * sim::optical_to_body();
  pose.translation = xyz;
  return pose;
}

void CameraMount::declare(SettingList<CameraMount>& s) {
  s.add(&CameraMount::camera_x_m, "camera_x_m", "m", "the camera body's position in the arm's base frame").range(-100, 100);
  s.add(&CameraMount::camera_y_m, "camera_y_m", "m", "").range(-100, 100);
  s.add(&CameraMount::camera_z_m, "camera_z_m", "m", "").range(-100, 100);
  s.add(&CameraMount::camera_roll_deg, "camera_roll_deg", "deg", "the camera body's orientation (x forward, y left, z up)")
      .range(-360, 360);
  s.add(&CameraMount::camera_pitch_deg, "camera_pitch_deg", "deg", "").range(-360, 360);
  s.add(&CameraMount::camera_yaw_deg, "camera_yaw_deg", "deg", "").range(-360, 360);
}

CameraPose CameraMount::pose() const {
  constexpr double deg = M_PI / 180;
  return CameraPose::from_body({camera_x_m, camera_y_m, camera_z_m}, camera_roll_deg * deg, camera_pitch_deg * deg,
                               camera_yaw_deg * deg);
}

}  // namespace graspflow::vision
