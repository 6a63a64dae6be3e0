#include "sim/depth_sensor.h"

#include <cmath>
#include <random>

namespace graspflow::sim {

cv::Mat DepthSensorModel::measure(const cv::Mat& truth, uint64_t seed) const {
  CV_Assert(truth.type() == CV_32F);
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal(0.f, 1.f);
  std::uniform_real_distribution<float> uniform(0.f, 1.f);
  cv::Mat out(truth.size(), CV_32F, cv::Scalar(0));
  for (int y = 0; y < truth.rows; ++y) {
    const float* t = truth.ptr<float>(y);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < truth.cols; ++x) {
      const float z = t[x];
      if (!(z >= min_m && z <= max_m) || uniform(rng) < dropout) continue;
      // The shadow beside a near edge: a pixel on the far side of a step sees no pattern.
      bool shadowed = false;
      for (int dx = 1; dx <= edge_hole_px && !shadowed; ++dx)
        for (int side : {-1, 1}) {
          const int xn = x + side * dx;
          if (xn >= 0 && xn < truth.cols && t[xn] > 0 && z - t[xn] > edge_jump_m) shadowed = true;
        }
      if (shadowed) continue;
      const float noisy = z + static_cast<float>(sigma(z)) * normal(rng);
      o[x] = std::round(noisy * 1000.f) / 1000.f;  // whole millimetres
    }
  }
  return out;
}

}  // namespace graspflow::sim
