#include "rotated_box/overlap.h"

#include <algorithm>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace graspflow::rotated_box {

namespace {

// The intersection's area; 0 for boxes that only touch, or for degenerate boxes.
double intersection_area(const Box& a, const Box& b) {
  if (a.w <= 0 || a.h <= 0 || b.w <= 0 || b.h <= 0) return 0;
  std::vector<cv::Point2f> polygon;
  const int kind = cv::rotatedRectangleIntersection(to_rotated_rect(a), to_rotated_rect(b), polygon);
  if (kind == cv::INTERSECT_NONE || polygon.size() < 3) return 0;
  // OpenCV returns the vertices unordered when one box holds the other: their hull orders them.
  std::vector<cv::Point2f> hull;
  cv::convexHull(polygon, hull);
  return cv::contourArea(hull);
}

}  // namespace

double exact_iou(const Box& a, const Box& b) {
  const double i = intersection_area(a, b);
  const double u = a.w * a.h + b.w * b.h - i;
  return u > 0 ? i / u : 0;
}

double exact_giou(const Box& a, const Box& b) {
  const double i = intersection_area(a, b);
  const double u = a.w * a.h + b.w * b.h - i;
  std::vector<cv::Point2f> points, hull;
  for (const Box* box : {&a, &b})
    for (const cv::Point2d& p : corners(*box)) points.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
  cv::convexHull(points, hull);
  const double c = cv::contourArea(hull);
  if (u <= 0 || c <= 0) return 0;
  return i / u - (c - u) / c;
}

const char* measure_name(Measure m) {
  switch (m) {
    case Measure::riou: return "riou";
    case Measure::ariou: return "ariou";
    case Measure::iou: return "iou";
  }
  return "?";
}

bool parse_measure(const std::string& name, Measure& m) {
  for (Measure candidate : {Measure::riou, Measure::ariou, Measure::iou})
    if (name == measure_name(candidate)) {
      m = candidate;
      return true;
    }
  return false;
}

namespace {
double plain_overlap(Measure m, const Box& p, const Box& g) {
  switch (m) {
    case Measure::riou: return riou(p, g);
    case Measure::ariou: return ariou(p, g);
    case Measure::iou: return exact_iou(p, g);
  }
  return 0;
}
}  // namespace

double overlap(Measure m, const Box& p, const Box& g) {
  const double as_is = plain_overlap(m, p, g);
  return nearly_square(g) ? std::max(as_is, plain_overlap(m, quarter_turned(p), g)) : as_is;
}

}  // namespace graspflow::rotated_box
