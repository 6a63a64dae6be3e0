#include "eval/flow_error.h"

#include <algorithm>
#include <cmath>

namespace graspflow::eval {

void FlowError::add(const cv::Mat& estimate, const cv::Mat& truth, const cv::Mat& where) {
  CV_Assert(estimate.type() == CV_32FC2 && truth.type() == CV_32FC2 && where.type() == CV_8U);
  CV_Assert(estimate.size() == truth.size() && truth.size() == where.size());
  for (int y = 0; y < truth.rows; ++y) {
    const auto* e = estimate.ptr<cv::Vec2f>(y);
    const auto* t = truth.ptr<cv::Vec2f>(y);
    const uchar* w = where.ptr<uchar>(y);
    for (int x = 0; x < truth.cols; ++x) {
      if (!w[x] || !std::isfinite(t[x][0]) || !std::isfinite(t[x][1])) continue;
      if (!std::isfinite(e[x][0]) || !std::isfinite(e[x][1])) {
        ++missing_;
        continue;
      }
      const double d = std::hypot(e[x][0] - t[x][0], e[x][1] - t[x][1]);
      ++bins_[static_cast<size_t>(std::min<double>(kBins - 1, std::floor(d / kBinPx)))];
      ++pixels_;
      sum_px_ += d;
    }
  }
}

void FlowError::add(const FlowError& other) {
  for (int i = 0; i < kBins; ++i) bins_[static_cast<size_t>(i)] += other.bins_[static_cast<size_t>(i)];
  pixels_ += other.pixels_;
  missing_ += other.missing_;
  sum_px_ += other.sum_px_;
}

double FlowError::quantile_px(double q) const {
  if (pixels_ == 0) return 0;
  const double rank = q * static_cast<double>(pixels_);
  uint64_t below = 0;
  for (int i = 0; i < kBins; ++i) {
    below += bins_[static_cast<size_t>(i)];
    if (static_cast<double>(below) >= rank) return (i + 1) * kBinPx;  // the bin's upper edge
  }
  return kBins * kBinPx;
}

double FlowError::share_above(double px) const {
  if (pixels_ == 0) return 0;
  uint64_t above = 0;
  for (int i = static_cast<int>(std::ceil(px / kBinPx - 1e-9)); i < kBins; ++i)
    above += bins_[static_cast<size_t>(std::max(0, i))];
  return static_cast<double>(above) / static_cast<double>(pixels_);
}

}  // namespace graspflow::eval
