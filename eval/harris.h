// The Harris baselines of source 000, section V: a thresholded and non-maxima-suppressed
// Harris detector on a binary map (the foreground's edge map, or the thresholded border map).
//
// K is the detector's sensitivity, B the side of the square blocks the response sums over, R
// the radius of the non-maxima suppression; B and R are in px at 3312x4416 like every length
// of the paper. The response is computed at `downscale` of the image (a 1-px edge drawn at a
// quarter of 1632x1224 is still an edge, and blocks of a hundred pixels cost sixteen times
// less), then the peaks are put back in image pixels.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace graspflow::eval {

struct HarrisSetting {
  double k = 0.2;
  double block_px = 250;   ///< B, at 3312x4416
  double radius_px = 600;  ///< R, at 3312x4416
};

struct Peak {
  cv::Point2f position;  ///< image px
  float response = 0;
};

/// Binary map of `points` (image px) at `downscale` of `image`.
cv::Mat point_map(const std::vector<cv::Point2f>& points, cv::Size image, double downscale);
/// The response's local maxima at least R apart, strongest first; the threshold is applied
/// later, so one computation serves every threshold.
std::vector<Peak> harris_peaks(const cv::Mat& map, cv::Size image, double downscale, const HarrisSetting& setting,
                               int max_peaks = 16);

}  // namespace graspflow::eval
