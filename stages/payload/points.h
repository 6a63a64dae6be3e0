// Dense 3-D points from stereo, in the left rectified camera's frame, metres.
#pragma once

#include <opencv2/core.hpp>

#include "engine/packet.h"

namespace graspflow::vision {

struct PointCloud {
  cv::Mat disparity;   ///< CV_32F px; NaN where no consistent match was found
  cv::Mat xyz;         ///< CV_32FC3; NaN where disparity is
  cv::Mat confidence;  ///< CV_32F in [0, 1]; 0 where disparity is NaN
};

}  // namespace graspflow::vision

GRASPFLOW_PORT_TYPE(graspflow::vision::PointCloud, "points")
