// What the towel's outline really is, point by point: a hem (the cloth's own edge) or a fold.
// Border classification (source 000, section III-B) is meant to tell them apart; with the hem
// maps `graspflow synth` writes (eval/dataset.h) it is scored directly, not only through the
// corners built on it.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace graspflow::eval {

enum class Outline : uint8_t {
  Hem,      ///< the cloth seen next to the point is within `hem_within_m` of a hem
  Fold,     ///< all the cloth seen next to it is farther than `fold_beyond_m` from any hem
  Unknown,  ///< in between, or no towel next to it (the gripper)
};

struct OutlineRule {
  double hem_within_m = 0.01;
  double fold_beyond_m = 0.03;
  int radius_px = 2;  ///< the neighbourhood looked at: the mask's outline and the render's differ by a pixel
};

/// The truth at each point, from a hem map (metres along the cloth, -1 where no towel).
std::vector<Outline> label_outline(const std::vector<cv::Point2f>& points, const cv::Mat& hem_m,
                                   const OutlineRule& rule = {});

/// How well scores separate hem points from fold points: for each threshold, the share of each
/// whose score exceeds it, and the counts classified border by the detector itself.
struct OutlineCounts {
  static constexpr float kThresholds[] = {1, 1.5f, 2, 2.5f, 3, 4, 6, 8};
  static constexpr int kLevels = 8;
  uint64_t hem = 0, fold = 0;
  uint64_t hem_border = 0, fold_border = 0;  ///< in B_t
  uint64_t hem_above[kLevels] = {}, fold_above[kLevels] = {};
  void add(Outline truth, float score, bool border);
  /// Of the points classified border, the share on a hem (unknown ones left out).
  double precision() const;
  /// Of the hem points, the share classified border.
  double recall() const;
};

}  // namespace graspflow::eval
