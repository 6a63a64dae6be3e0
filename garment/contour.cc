#include "garment/contour.h"

#include <algorithm>
#include <cmath>
#include <queue>

namespace graspflow::garment {

double signed_area2(const std::vector<cv::Point2d>& polygon) {
  double sum = 0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const cv::Point2d& p = polygon[i];
    const cv::Point2d& q = polygon[(i + 1) % polygon.size()];
    sum += p.x * q.y - q.x * p.y;
  }
  return sum;
}

std::vector<cv::Point2d> clockwise(std::vector<cv::Point2d> polygon) {
  if (signed_area2(polygon) < 0) std::reverse(polygon.begin(), polygon.end());
  return polygon;
}

double inner_angle(cv::Point2d a, cv::Point2d b, cv::Point2d c) {
  // With y down, a polygon running clockwise on the image has its inside on the turn from the
  // direction to the next point towards the direction to the previous one, by increasing atan2.
  double angle = std::atan2(a.y - b.y, a.x - b.x) - std::atan2(c.y - b.y, c.x - b.x);
  while (angle < 0) angle += 2 * CV_PI;
  while (angle >= 2 * CV_PI) angle -= 2 * CV_PI;
  return angle;
}

double perimeter(const std::vector<cv::Point2d>& polygon) {
  double sum = 0;
  for (size_t i = 0; i < polygon.size(); ++i) sum += cv::norm(polygon[(i + 1) % polygon.size()] - polygon[i]);
  return sum;
}

std::vector<cv::Point2d> simplify(const std::vector<cv::Point2d>& polygon, int n) {
  const int size = static_cast<int>(polygon.size());
  if (size <= n || n < 3) return polygon;
  // Begin with two points far apart: the farthest from point 0, and the farthest from that one.
  auto farthest_from = [&](int a) {
    int best = a;
    double d = -1;
    for (int i = 0; i < size; ++i)
      if (cv::norm(polygon[i] - polygon[a]) > d) {
        d = cv::norm(polygon[i] - polygon[a]);
        best = i;
      }
    return best;
  };
  const int a = farthest_from(farthest_from(0)), b = farthest_from(a);
  // A span runs from kept point `from` forward to kept point `to`; its worst point is the one
  // farthest from the chord between them.
  struct Span {
    double deviation;
    int from, to, worst;
    bool operator<(const Span& o) const { return deviation != o.deviation ? deviation < o.deviation : worst > o.worst; }
  };
  auto span = [&](int from, int to) {
    Span s{-1, from, to, -1};
    const cv::Point2d p = polygon[from], q = polygon[to];
    const double len = cv::norm(q - p);
    for (int i = (from + 1) % size; i != to; i = (i + 1) % size) {
      const double d = len > 0 ? std::abs((q - p).cross(polygon[i] - p)) / len : cv::norm(polygon[i] - p);
      if (d > s.deviation) {
        s.deviation = d;
        s.worst = i;
      }
    }
    return s;
  };
  std::vector<bool> kept(size, false);
  kept[a] = kept[b] = true;
  std::priority_queue<Span> heap;
  for (const Span& s : {span(a, b), span(b, a)})
    if (s.worst >= 0) heap.push(s);
  for (int count = 2; count < n && !heap.empty(); ++count) {
    const Span s = heap.top();
    heap.pop();
    kept[s.worst] = true;
    for (const Span& t : {span(s.from, s.worst), span(s.worst, s.to)})
      if (t.worst >= 0) heap.push(t);
  }
  std::vector<cv::Point2d> out;
  out.reserve(n);
  for (int i = 0; i < size; ++i)
    if (kept[i]) out.push_back(polygon[i]);
  return out;
}

}  // namespace graspflow::garment
