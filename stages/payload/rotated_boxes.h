// Objects found in a mixed pile as rotated boxes (source 004): what detect.rotated_boxes gives.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "engine/packet.h"
#include "mixed/average_precision.h"

namespace graspflow::vision {

struct RotatedBoxDetection {
  mixed::Detection detection;  ///< box (image px, the project's form), kind, score
  /// The 3-D point at the box's centre, camera frame, metres: the median reading of the middle
  /// half of the box; has_centre false where the sensor read nothing there.
  cv::Vec3d centre_m{0, 0, 0};
  bool has_centre = false;
};

struct RotatedBoxes {
  std::vector<RotatedBoxDetection> boxes;  ///< best score first
  cv::Size image;
};

}  // namespace graspflow::vision

GRASPFLOW_PORT_TYPE(graspflow::vision::RotatedBoxes, "rotated_boxes")
