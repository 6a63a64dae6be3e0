// Where a camera sits in the robot's base frame, as a stage's parameters: the calibration a
// robot has of its cameras (a hand-eye or a URDF's fixed joint). Stages that put what a camera
// sees into the arms' frame (grasp.filter) or the arms' tools into a camera's image
// (capture.lcm_rgbd's grip) include these six parameters, named and documented once here.
#pragma once

#include <opencv2/core.hpp>

#include "engine/settings.h"

namespace graspflow::vision {

/// Where the camera is in the arm's base frame: base = rotation * camera + translation, the
/// camera's frame being its optical one (x right, y down, z forward; metres).
struct CameraPose {
  cv::Matx33d rotation = cv::Matx33d::eye();
  cv::Vec3d translation;
  cv::Vec3d point(const cv::Vec3d& camera) const { return rotation * camera + translation; }
  cv::Vec3d direction(const cv::Vec3d& camera) const { return rotation * camera; }
  /// A point of the base frame in the camera's optical frame.
  cv::Vec3d to_camera(const cv::Vec3d& base) const { return rotation.t() * (base - translation); }
  /// From the camera body's position and roll/pitch/yaw in the base frame (x forward, y left,
  /// z up), with the optical frame (x right, y down, z forward) fixed to the body as in REP 103.
  static CameraPose from_body(const cv::Vec3d& xyz, double roll, double pitch, double yaw);
};

/// The camera body's pose in the base frame (REP 103's body convention), as parameters.
struct CameraMount {
  double camera_x_m = -0.6;
  double camera_y_m = 0.0;
  double camera_z_m = 1.0;
  double camera_roll_deg = 0;
  double camera_pitch_deg = 0;
  double camera_yaw_deg = 0;
  static void declare(SettingList<CameraMount>& s);
  CameraPose pose() const;
};

}  // namespace graspflow::vision
