// Border classification: the score S_t and the border points B_t (source 000, Eq. 1).
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/packet.h"
#include "stages/payload/foreground.h"

namespace graspflow::vision {

struct BorderMap {
  cv::Mat score;                   ///< CV_32F S_t: 0 outside E'_t
  std::vector<EdgePoint> points;   ///< B_t: the edge points classified as border
  /// Per point of E_t (the foreground's edges, in their order): the disk average of S that
  /// was compared with the threshold; NaN where the disk held no foreground.
  std::vector<float> edge_score;
  /// Per point of E_t: 1 where it is in B_t.
  std::vector<uint8_t> edge_border;
};

}  // namespace graspflow::vision

GRASPFLOW_PORT_TYPE(graspflow::vision::BorderMap, "border")
