// Images and the stereo rig they come from.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/packet.h"

namespace graspflow::vision {

/// One camera's image of a frame: 8-bit BGR, rectified when it comes from a stereo pair.
struct Image {
  cv::Mat bgr;
  std::string source;  ///< the file it was read from, for messages; empty when synthetic
};

/// The rectified stereo geometry shared by both images of every frame.
struct StereoRig {
  cv::Size size;         ///< of the rectified images
  double focal_px = 0;   ///< rectified focal length
  double cx = 0, cy = 0; ///< rectified principal point of the left camera
  double baseline_m = 0; ///< distance between the optical centres
  cv::Mat Q;             ///< 4x4 disparity-to-depth matrix (cv::stereoRectify)

  /// Fills Q from the other fields: disparity d at (x, y) -> (x - cx, y - cy, f, d / b) in
  /// homogeneous coordinates, the matrix cv::stereoRectify gives for a rectified pair whose
  /// principal points agree.
  void set_q_from_geometry() {
    Q = (cv::Mat_<double>(4, 4) << 1, 0, 0, -cx, 0, 1, 0, -cy, 0, 0, 0, focal_px, 0, 0, 1.0 / baseline_m, 0);
  }

  /// Where a point of the left camera's frame (metres) appears in the left image.
  cv::Point2f project(const cv::Vec3d& p) const {
    return {static_cast<float>(focal_px * p[0] / p[2] + cx), static_cast<float>(focal_px * p[1] / p[2] + cy)};
  }
};

/// What a recorded sequence says of a frame beyond its images.
struct FrameInfo {
  int index = 0;               ///< position in the sequence
  double rotation_deg = 0;     ///< the towel's rotation about the vertical axis, if recorded
  bool has_rotation = false;
  /// Where the robot holds the cloth in the left image, from its kinematics (px); empty when
  /// the source does not know.
  std::vector<cv::Point2f> grips;

  /// True when `p` lies within `radius` px of a place the gripper holds.
  bool near_grip(cv::Point2f p, double radius) const {
    for (const cv::Point2f& g : grips)
      if (cv::norm(p - g) < radius) return true;
    return false;
  }
};

}  // namespace graspflow::vision

GRASPFLOW_PORT_TYPE(graspflow::vision::Image, "image")
GRASPFLOW_PORT_TYPE(graspflow::vision::StereoRig, "stereo_rig")
GRASPFLOW_PORT_TYPE(graspflow::vision::FrameInfo, "frame_info")
