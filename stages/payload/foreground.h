// The foreground of an image and its boundary: E_t of source 000, section III-B.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "engine/packet.h"

namespace graspflow::vision {

/// A point of the boundary between foreground and background, with sub-pixel position.
struct EdgePoint {
  cv::Point2f position;
  cv::Point2f direction;  ///< unit tangent of the boundary
  cv::Point2f inward;     ///< unit normal pointing into the foreground
};

struct Foreground {
  cv::Mat mask;                  ///< CV_8U, 255 on the foreground, 0 elsewhere
  cv::Rect box;                  ///< the mask's bounding box (empty when nothing was found)
  std::vector<EdgePoint> edges;  ///< E_t, in contour order
  double share = 0;              ///< the mask's share of the image, 0..1
  /// How sure the segmentation is of its mask, 0..1 (each stage says how it judges it); 1 for
  /// masks that are given (chroma key on its known colour, masks read from files).
  double confidence = 1;
};

}  // namespace graspflow::vision

GRASPFLOW_PORT_TYPE(graspflow::vision::Foreground, "foreground")
