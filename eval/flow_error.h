// How far an estimated optical flow is from the true one (a data set written with
// `graspflow synth --flow-truth`): the end-point error |F - F_true| in pixels, as a histogram so
// that sequences add up and a median comes out. Border classification (source 000, section
// III-B) carries its score along the flow, so the error that matters most is the one on the
// band E'_t next to the outline, which `graspflow eval` scores apart from the rest of the towel.
#pragma once

#include <array>
#include <cstdint>

#include <opencv2/core.hpp>

namespace graspflow::eval {

class FlowError {
 public:
  static constexpr double kBinPx = 0.05;
  static constexpr int kBins = 1000;  ///< up to 50 px; larger errors go in the last bin

  /// Adds the pixels where `where` is set and the truth is defined (CV_32FC2 both, CV_8U mask).
  /// A pixel the estimate leaves undefined (NaN) is counted as missing, not as an error.
  void add(const cv::Mat& estimate, const cv::Mat& truth, const cv::Mat& where);
  void add(const FlowError& other);

  uint64_t pixels() const { return pixels_; }   ///< scored: truth and estimate defined
  uint64_t missing() const { return missing_; }  ///< truth defined, estimate not
  double mean_px() const { return pixels_ ? sum_px_ / static_cast<double>(pixels_) : 0; }
  /// The q-quantile of the error, to the bin width; errors past the last bin count as 50 px.
  double quantile_px(double q) const;
  /// The share of scored pixels whose error exceeds `px`, to the bin width.
  double share_above(double px) const;

 private:
  std::array<uint64_t, kBins> bins_{};
  uint64_t pixels_ = 0, missing_ = 0;
  double sum_px_ = 0;
};

}  // namespace graspflow::eval
