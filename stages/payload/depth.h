// A depth image from an RGB-D camera, registered to its colour image, with the intrinsics
// that turn a pixel and its depth into a 3-D point of the camera's frame (x right, y down,
// z forward, metres).
#pragma once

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
};

}  // namespace graspflow::vision

GRASPFLOW_PORT_TYPE(graspflow::vision::DepthImage, "depth")
