#include "sim/noise.h"

namespace graspflow::sim {

SensorNoise::SensorNoise(cv::Size image, double sigma, uint64_t seed) : sigma_(sigma) {
  if (sigma_ <= 0) return;
  field_ = cv::Mat(image.height + 64, image.width + 64, CV_16SC3);
  cv::RNG rng(seed);
  rng.fill(field_, cv::RNG::NORMAL, 0, sigma_);
}

void SensorNoise::add(cv::Mat& bgr, uint64_t image_seed) const {
  if (sigma_ <= 0 || field_.cols < bgr.cols || field_.rows < bgr.rows) return;
  cv::RNG rng(image_seed);
  const int dx = rng.uniform(0, field_.cols - bgr.cols + 1);
  const int dy = rng.uniform(0, field_.rows - bgr.rows + 1);
  cv::Mat wide;
  bgr.convertTo(wide, CV_16SC3);
  wide += field_(cv::Rect(dx, dy, bgr.cols, bgr.rows));
  wide.convertTo(bgr, CV_8UC3);
}

}  // namespace graspflow::sim
