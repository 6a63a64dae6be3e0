#include "sim/textures.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace graspflow::sim {

double uniform(std::mt19937_64& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

cv::Mat smooth_noise(cv::Size size, double cell, std::mt19937_64& rng) {
  const cv::Size grid(static_cast<int>(size.width / cell) + 3, static_cast<int>(size.height / cell) + 3);
  cv::Mat coarse(grid, CV_32F);
  std::normal_distribution<float> normal(0, 1);
  for (int y = 0; y < grid.height; ++y)
    for (int x = 0; x < grid.width; ++x) coarse.at<float>(y, x) = normal(rng);
  cv::Mat fine;
  cv::resize(coarse, fine, cv::Size(static_cast<int>(grid.width * cell), static_cast<int>(grid.height * cell)), 0, 0,
             cv::INTER_CUBIC);
  return fine(cv::Rect(cv::Point(static_cast<int>(cell), static_cast<int>(cell)), size)).clone();
}

cv::Mat wood(cv::Size size, std::mt19937_64& rng) {
  const cv::Vec3f base(static_cast<float>(uniform(rng, 45, 75)), static_cast<float>(uniform(rng, 95, 130)),
                       static_cast<float>(uniform(rng, 150, 195)));
  const cv::Mat warp = smooth_noise(size, 90, rng), fine = smooth_noise(size, 3, rng);
  cv::Mat out(size, CV_32FC3);
  int top = -static_cast<int>(uniform(rng, 0, 150));
  while (top < size.height) {
    const int height = static_cast<int>(uniform(rng, 130, 210));
    const float tint = static_cast<float>(uniform(rng, 0.85, 1.12));
    const double period = uniform(rng, 5, 12), bend = uniform(rng, 10, 30), phase = uniform(rng, 0, 2 * CV_PI);
    for (int y = std::max(0, top); y < std::min(size.height, top + height); ++y) {
      const float* w = warp.ptr<float>(y);
      const float* f = fine.ptr<float>(y);
      cv::Vec3f* o = out.ptr<cv::Vec3f>(y);
      const bool joint = y - top < 2;
      for (int x = 0; x < size.width; ++x) {
        const double grain = std::sin(2 * CV_PI * (y - top + bend * w[x]) / period + phase);
        const float shade = joint ? 0.45f : tint * static_cast<float>(0.86 + 0.07 * grain + 0.03 * f[x]);
        o[x] = base * shade;
      }
    }
    top += height;
  }
  const int knots = std::uniform_int_distribution<int>(0, 3)(rng);
  for (int k = 0; k < knots; ++k) {
    const cv::Point c(static_cast<int>(uniform(rng, 0, size.width)), static_cast<int>(uniform(rng, 0, size.height)));
    const cv::Size axes(static_cast<int>(uniform(rng, 10, 25)), static_cast<int>(uniform(rng, 5, 10)));
    cv::ellipse(out, c, axes, 0, 0, 360, cv::Scalar(base[0] * 0.55, base[1] * 0.55, base[2] * 0.55), cv::FILLED,
                cv::LINE_AA);
  }
  cv::GaussianBlur(out, out, cv::Size(3, 3), 0);
  return out;
}

cv::Vec3f cloth_colour(std::mt19937_64& rng) {
  double hue = uniform(rng, 0, 180 - 23);
  if (hue >= 5) hue += 23;
  const bool grey = std::bernoulli_distribution(0.2)(rng);
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(hue, grey ? uniform(rng, 0, 25) : uniform(rng, 70, 230),
                                        grey ? uniform(rng, 40, 235) : uniform(rng, 60, 230)));
  cv::Mat bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
  return {static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2])};
}

}  // namespace graspflow::sim
