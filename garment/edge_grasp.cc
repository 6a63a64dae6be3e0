#include "garment/edge_grasp.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace graspflow::garment {

namespace {

double wrap(double a) {
  while (a > CV_PI) a -= 2 * CV_PI;
  while (a <= -CV_PI) a += 2 * CV_PI;
  return a;
}

}  // namespace

double perpendicular_approach(const std::vector<cv::Point2d>& outline, cv::Point2d point) {
  // The nearest edge; if the point is at one of its ends, the bisector of the two edges there.
  const size_t n = outline.size();
  double best = 1e300;
  size_t edge = 0;
  double at = 0;
  for (size_t m = 0; m < n; ++m) {
    const cv::Point2d a = outline[m], b = outline[(m + 1) % n];
    const double len2 = (b - a).dot(b - a);
    const double t = len2 > 0 ? std::clamp((point - a).dot(b - a) / len2, 0.0, 1.0) : 0;
    const double d = cv::norm(a + t * (b - a) - point);
    if (d < best) {
      best = d;
      edge = m;
      at = t;
    }
  }
  // Clockwise on the image (y down), the inside lies to the right of the direction of travel:
  // the inward normal of direction (dx, dy) is (-dy, dx).
  auto inward = [&](size_t m) {
    const cv::Point2d d = outline[(m + 1) % n] - outline[m];
    const cv::Point2d normal(-d.y, d.x);
    return normal / std::max(1e-12, cv::norm(normal));
  };
  cv::Point2d direction = inward(edge);
  if (at <= 1e-6) direction = inward(edge) + inward((edge + n - 1) % n);
  if (at >= 1 - 1e-6) direction = inward(edge) + inward((edge + 1) % n);
  return std::atan2(direction.y, direction.x);
}

std::vector<EdgeGrasp> edge_grasps(const std::vector<cv::Point2d>& outline, cv::Point2d point,
                                   const EdgeGraspSettings& s) {
  std::vector<cv::Point2f> contour(outline.begin(), outline.end());
  auto inside = [&](cv::Point2d p) { return cv::pointPolygonTest(contour, cv::Point2f(p), false) > 0; };
  const double perpendicular = perpendicular_approach(outline, point);
  std::vector<EdgeGrasp> out;
  const int steps = static_cast<int>(std::lround(360 / s.step_deg));
  for (int k = 0; k < steps; ++k) {
    const double a = wrap(perpendicular + k * 2 * CV_PI / steps);
    const cv::Point2d along(std::cos(a), std::sin(a)), side(-along.y, along.x);
    // The jaws' tip inside the garment; the body, from just behind the point back to its
    // length and across its width, outside it.
    bool valid = inside(point + along * s.bite);
    for (double back = s.body_width / 4; valid && back <= s.body_length; back += s.body_width / 4)
      for (double across : {-0.5, 0.0, 0.5})
        if (inside(point - along * back + side * (across * s.body_width))) {
          valid = false;
          break;
        }
    if (valid) out.push_back({a, std::abs(wrap(a - perpendicular))});
  }
  std::stable_sort(out.begin(), out.end(), [](const EdgeGrasp& x, const EdgeGrasp& y) {
    return x.from_perpendicular_rad < y.from_perpendicular_rad;
  });
  return out;
}

}  // namespace graspflow::garment
