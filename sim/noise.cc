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
  // A saturating add row by row, in place: converting the image to 16 bits and back cost
  // three times as long as the rest of a frame's finish.
  const int values = bgr.cols * 3;
  for (int y = 0; y < bgr.rows; ++y) {
    uchar* p = bgr.ptr<uchar>(y);
    const short* n = field_.ptr<short>(y + dy) + dx * 3;
    for (int i = 0; i < values; ++i) p[i] = cv::saturate_cast<uchar>(p[i] + n[i]);
  }
}

}  // namespace graspflow::sim
