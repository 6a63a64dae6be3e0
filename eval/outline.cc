#include "eval/outline.h"

#include <algorithm>
#include <cmath>

namespace graspflow::eval {

std::vector<Outline> label_outline(const std::vector<cv::Point2f>& points, const cv::Mat& hem_m,
                                   const OutlineRule& rule) {
  std::vector<Outline> out;
  out.reserve(points.size());
  for (const cv::Point2f& p : points) {
    const int cx = static_cast<int>(std::lround(p.x)), cy = static_cast<int>(std::lround(p.y));
    float nearest = -1;
    for (int y = std::max(0, cy - rule.radius_px); y <= std::min(hem_m.rows - 1, cy + rule.radius_px); ++y)
      for (int x = std::max(0, cx - rule.radius_px); x <= std::min(hem_m.cols - 1, cx + rule.radius_px); ++x) {
        const float h = hem_m.at<float>(y, x);
        if (h >= 0 && (nearest < 0 || h < nearest)) nearest = h;
      }
    out.push_back(nearest < 0                      ? Outline::Unknown
                  : nearest <= rule.hem_within_m   ? Outline::Hem
                  : nearest > rule.fold_beyond_m   ? Outline::Fold
                                                   : Outline::Unknown);
  }
  return out;
}

void OutlineCounts::add(Outline truth, float score, bool border) {
  if (truth == Outline::Unknown) return;
  const bool hem_point = truth == Outline::Hem;
  ++(hem_point ? hem : fold);
  if (border) ++(hem_point ? hem_border : fold_border);
  for (int k = 0; k < kLevels; ++k)
    if (std::isfinite(score) && score > kThresholds[k]) ++(hem_point ? hem_above[k] : fold_above[k]);
}

double OutlineCounts::precision() const {
  const uint64_t b = hem_border + fold_border;
  return b == 0 ? 1.0 : static_cast<double>(hem_border) / static_cast<double>(b);
}

double OutlineCounts::recall() const {
  return hem == 0 ? 1.0 : static_cast<double>(hem_border) / static_cast<double>(hem);
}

}  // namespace graspflow::eval
