// A depth image from an RGB-D camera, registered to its colour image, with the intrinsics
// that turn a pixel and its depth into a 3-D point of the camera's frame (x right, y down,
// z forward, metres).
#pragma once

#include <algorithm>
#include <string>

#include <opencv2/core.hpp>

#include "engine/packet.h"

namespace graspflow::vision {

struct DepthImage {
  cv::Mat metres;  ///< CV_32F; 0 where the sensor gave no reading (a hole)
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::string source;  ///< the file it was read from, for messages

  bool has(int x, int y) const { return metres.at<float>(y, x) > 0; }
  /// The 3-D point seen at pixel (x, y); meaningful only where has(x, y).
  cv::Vec3f point(int x, int y) const {
    const float z = metres.at<float>(y, x);
    return {static_cast<float>((x - cx) * z / fx), static_cast<float>((y - cy) * z / fy), z};
  }
  /// The reading nearest the camera within `radius` px of `p` (a pixel on a depth edge often
  /// sits on a hole or on the far side of the step, and the near side is the surface there);
  /// false where there is none.
  bool nearest_reading(cv::Point p, int radius, cv::Point& at) const {
    float best = 0;
    for (int y = std::max(0, p.y - radius); y <= std::min(metres.rows - 1, p.y + radius); ++y)
      for (int x = std::max(0, p.x - radius); x <= std::min(metres.cols - 1, p.x + radius); ++x) {
        const float z = metres.at<float>(y, x);
        if (z > 0 && (best == 0 || z < best)) {
          best = z;
          at = {x, y};
        }
      }
    return best > 0;
  }
};

}  // namespace graspflow::vision

GRASPFLOW_PORT_TYPE(graspflow::vision::DepthImage, "depth")
