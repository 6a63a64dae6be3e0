// Sensor noise for rendered images: Gaussian, per pixel and channel, different in every image,
// the same for the same seeds.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

namespace graspflow::sim {

class SensorNoise {
 public:
  SensorNoise() = default;
  /// A field of noise a little larger than `image` (standard deviation `sigma`, grey levels),
  /// drawn once from `seed`.
  SensorNoise(cv::Size image, double sigma, uint64_t seed);
  /// Adds a window of the field, at an offset drawn from `image_seed`, to an 8-bit BGR image.
  /// Drawing millions of normal samples per image would cost more than the rendering.
  void add(cv::Mat& bgr, uint64_t image_seed) const;

 private:
  double sigma_ = 0;
  cv::Mat field_;  // CV_16SC3
};

}  // namespace graspflow::sim
