#include "mixed/draw.h"

#include <cmath>
#include <cstdio>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace graspflow::mixed {

cv::Scalar kind_colour(ObjectKind kind) {
  static const cv::Scalar colours[kObjectKinds] = {{40, 200, 255}, {255, 160, 40}, {80, 220, 80}, {220, 80, 220}};
  return colours[static_cast<int>(kind)];
}

void draw_box(cv::Mat& bgr, const rotated_box::Box& b, const cv::Scalar& colour, int thickness) {
  std::vector<cv::Point> poly;
  for (const cv::Point2d& p : rotated_box::corners(b)) poly.emplace_back(cv::Point(p));
  cv::polylines(bgr, poly, true, colour, thickness, cv::LINE_AA);
  const cv::Point2d centre(b.x, b.y), along(std::cos(b.theta) * b.w / 2, std::sin(b.theta) * b.w / 2);
  cv::line(bgr, centre, centre + along, colour, thickness, cv::LINE_AA);
}

void draw_detection(cv::Mat& bgr, const Detection& d) {
  const cv::Scalar colour = kind_colour(d.kind);
  draw_box(bgr, d.box, colour, 2);
  char label[48];
  std::snprintf(label, sizeof label, "%s %.2f", to_string(d.kind), d.score);
  cv::putText(bgr, label, cv::Point(static_cast<int>(d.box.x) - 20, static_cast<int>(d.box.y) - 6),
              cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, cv::LINE_AA);
}

}  // namespace graspflow::mixed
