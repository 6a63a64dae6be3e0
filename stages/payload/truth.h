// Ground truth that a simulated source knows about its frames, for tests and evaluation.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "engine/packet.h"

namespace graspflow::vision {

/// Per towel corner k (the same k in every vector), and the view as a whole.
struct TowelTruth {
  std::vector<cv::Vec3d> corners_3d;       ///< left camera frame, metres
  std::vector<cv::Point2f> corners_left;   ///< in the left image, px
  std::vector<cv::Point2f> corners_right;  ///< in the right image, px (empty if not known)
  /// The positive label of source 000, section V: the corner is seen against the background
  /// (not hidden, not in front of the cloth, not held, inside the image).
  std::vector<bool> visible;
  std::vector<bool> held;  ///< in the gripper's fingers (empty if nothing holds it)
  double rotation_deg = 0;
  cv::Mat depth;  ///< CV_32F depth of the left image, metres, 0 on the background; may be empty
  /// The towel's lowest point (the cloth mesh's node furthest down), left camera frame;
  /// meaningful when has_lowest. A towel hanging level has many: `lowest_points` are the nodes
  /// within 1 cm of its height (a hem hanging level is a lowest point all along).
  cv::Vec3d lowest_point;
  bool has_lowest = false;
  std::vector<cv::Vec3d> lowest_points;
};

}  // namespace graspflow::vision

GRASPFLOW_PORT_TYPE(graspflow::vision::TowelTruth, "towel_truth")
