// The trained detector applied to one RGB-D image: Eq. 1 to 5, a score threshold, and rotated
// non-maximum suppression by RIoU (source 004's measure), the boxes in the image's pixels.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "detector/network.h"
#include "mixed/average_precision.h"

namespace graspflow::detector {

struct DetectOptions {
  double score_threshold = 0.25;  ///< objectness times the kind's probability
  /// A detection overlapping a better one by more than this (by `nms_measure`, the better one as
  /// the frame) is dropped.
  double nms_overlap = 0.3;
  rotated_box::Measure nms_measure = rotated_box::Measure::riou;
  int max_detections = 50;
};

/// The kept detections, best first, from the network's raw output for one image
/// ([H, W, A, 6 + kinds]); boxes scaled by `scale` (image px per input px).
std::vector<mixed::Detection> detections_from(const torch::Tensor& raw, const DetectorConfig& config, double scale,
                                              const DetectOptions& options);

/// Rotated NMS over detections sorted best first.
std::vector<mixed::Detection> suppress(std::vector<mixed::Detection> sorted, const DetectOptions& options);

/// The whole of it: input, network (no gradient), detections. `net` must be in eval mode, as
/// load_model gives it: setting the mode here would write the modules' flags from every worker
/// of a parallel stage at once.
std::vector<mixed::Detection> detect(RotatedYolo& net, const cv::Mat& bgr, const cv::Mat& depth_m,
                                     const DetectOptions& options);

}  // namespace graspflow::detector
