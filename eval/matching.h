// Scoring detections against ground truth as source 000, section V does: in each image a
// maximum-cardinality matching between detected and true corners, a pair allowed only within
// a distance; true positives, false positives and false negatives summed over all images.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace graspflow::eval {

/// The most pairs (detection, truth) no farther apart than `max_distance` with each point in
/// at most one pair (augmenting paths; the sets are a few points each).
int max_matching(const std::vector<cv::Point2f>& detections, const std::vector<cv::Point2f>& truths,
                 double max_distance);

struct Counts {
  uint64_t tp = 0, fp = 0, fn = 0;
  void add(const std::vector<cv::Point2f>& detections, const std::vector<cv::Point2f>& truths, double max_distance);
  Counts& operator+=(const Counts& o) {
    tp += o.tp, fp += o.fp, fn += o.fn;
    return *this;
  }
  /// 1 when nothing was detected (no detection was wrong); the paper reports no such case.
  double precision() const { return tp + fp == 0 ? 1.0 : static_cast<double>(tp) / static_cast<double>(tp + fp); }
  double recall() const { return tp + fn == 0 ? 1.0 : static_cast<double>(tp) / static_cast<double>(tp + fn); }
  /// F_beta = (1 + b^2) P R / (b^2 P + R); source 000 uses b = 0.5, weighting precision twice.
  double f_beta(double beta = 0.5) const;
};

}  // namespace graspflow::eval
