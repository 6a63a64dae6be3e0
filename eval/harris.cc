#include "eval/harris.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace graspflow::eval {

namespace {
double paper_scale(cv::Size image) { return std::hypot(image.width, image.height) / std::hypot(3312.0, 4416.0); }
}  // namespace

cv::Mat point_map(const std::vector<cv::Point2f>& points, cv::Size image, double downscale) {
  const cv::Size size(std::max(1, static_cast<int>(std::lround(image.width * downscale))),
                      std::max(1, static_cast<int>(std::lround(image.height * downscale))));
  cv::Mat map(size, CV_32F, cv::Scalar(0));
  for (const cv::Point2f& p : points) {
    const int x = static_cast<int>(p.x * downscale), y = static_cast<int>(p.y * downscale);
    if (x >= 0 && y >= 0 && x < size.width && y < size.height) map.at<float>(y, x) = 1.0f;
  }
  return map;
}

std::vector<Peak> harris_peaks(const cv::Mat& map, cv::Size image, double downscale, const HarrisSetting& setting,
                               int max_peaks) {
  const double scale = paper_scale(image) * downscale;
  const int block = std::max(2, static_cast<int>(std::lround(setting.block_px * scale)));
  const double radius = setting.radius_px * scale;
  cv::Mat response;
  cv::cornerHarris(map, response, block, 3, setting.k, cv::BORDER_CONSTANT);
  // Candidates: positive responses, strongest first; a candidate within R of a stronger peak
  // already taken is suppressed.
  std::vector<std::pair<float, int>> candidates;
  for (int y = 0; y < response.rows; ++y) {
    const float* r = response.ptr<float>(y);
    for (int x = 0; x < response.cols; ++x)
      if (r[x] > 0) candidates.emplace_back(r[x], y * response.cols + x);
  }
  std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  std::vector<Peak> peaks;
  std::vector<cv::Point2f> taken;
  for (const auto& [value, index] : candidates) {
    const cv::Point2f p(static_cast<float>(index % response.cols), static_cast<float>(index / response.cols));
    bool suppressed = false;
    for (const cv::Point2f& t : taken)
      if (cv::norm(p - t) < radius) {
        suppressed = true;
        break;
      }
    if (suppressed) continue;
    taken.push_back(p);
    peaks.push_back({cv::Point2f(static_cast<float>((p.x + 0.5) / downscale), static_cast<float>((p.y + 0.5) / downscale)),
                     value});
    if (static_cast<int>(peaks.size()) >= max_peaks) break;
  }
  return peaks;
}

}  // namespace graspflow::eval
