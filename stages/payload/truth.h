// Ground truth that a simulated source knows about its frames, for tests and evaluation.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "engine/packet.h"

namespace graspflow::vision {

struct TowelTruth {
  std::vector<cv::Vec3d> corners_3d;      ///< left camera frame, metres
  std::vector<cv::Point2f> corners_left;  ///< in the left image, px
  std::vector<bool> visible;              ///< inside the image and seen against the background
  double rotation_deg = 0;
};

}  // namespace graspflow::vision

GRASPFLOW_PORT_TYPE(graspflow::vision::TowelTruth, "towel_truth")
