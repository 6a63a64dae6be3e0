// Dense optical flow from the current frame to the previous one, with its confidence.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

#include "engine/packet.h"

namespace graspflow::vision {

struct FlowField {
  cv::Mat to_previous;   ///< CV_32FC2, full image size: u + F(u) is u's place in the previous frame
  cv::Mat confidence;    ///< CV_32F in [0, 1]: C(u) = exp(-0.2 d(u)), 0 where not computed
  uint64_t previous_seq = 0;  ///< the frame the flow leads to
};

}  // namespace graspflow::vision

GRASPFLOW_PORT_TYPE(graspflow::vision::FlowField, "flow")
