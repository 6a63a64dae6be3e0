#include "fold/judge.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

namespace graspflow::fold {

namespace {
std::string cm(double m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f cm", 100 * m);
  return buf;
}
}  // namespace

FoldVerdict judge_quarter_fold(const std::vector<cv::Vec3d>& positions, const std::array<int, 4>& corner_nodes,
                               double width_m, double length_m, const StackArea& stack, const FoldTest& test) {
  FoldVerdict v;
  if (positions.empty()) {
    v.why = "the towel has no nodes";
    return v;
  }
  for (int c : corner_nodes)
    if (c < 0 || static_cast<size_t>(c) >= positions.size()) {
      v.why = "a corner node that does not exist";
      return v;
    }
  // The measures first, so that a verdict that fails says them all: the footprint (millimetres
  // for OpenCV's float geometry), and where the corners are against the corner nearest them.
  std::vector<cv::Point2f> top;
  top.reserve(positions.size());
  for (const cv::Vec3d& p : positions) top.emplace_back(static_cast<float>(p[0] * 1000), static_cast<float>(p[1] * 1000));
  const cv::RotatedRect box = cv::minAreaRect(top);
  v.side_a_m = std::min(box.size.width, box.size.height) / 1000.0;
  v.side_b_m = std::max(box.size.width, box.size.height) / 1000.0;
  const double want_a = std::min(width_m, length_m) / 2, want_b = std::max(width_m, length_m) / 2;
  cv::Vec2d centre(0, 0);
  for (int c : corner_nodes) centre += cv::Vec2d(positions[c][0], positions[c][1]) / 4.0;
  cv::Point2f box_corners[4];
  box.points(box_corners);
  double best = 1e300;
  for (const cv::Point2f& q : box_corners) {
    const cv::Vec2d p(q.x / 1000.0, q.y / 1000.0);
    const double d = cv::norm(p - centre);
    if (d < best) best = d, v.target = p;
  }
  for (int k = 0; k < 4; ++k)
    v.corner_error_m[k] = cv::norm(cv::Vec2d(positions[corner_nodes[k]][0], positions[corner_nodes[k]][1]) - v.target);
  // 1. On the stack, lying flat.
  for (size_t i = 0; i < positions.size(); ++i) {
    const cv::Vec3d& p = positions[i];
    if (p[0] < stack.x_min - test.slack_m || p[0] > stack.x_max + test.slack_m || p[1] < stack.y_min - test.slack_m ||
        p[1] > stack.y_max + test.slack_m) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "node %zu at (%.2f, %.2f) m is off the stack area", i, p[0], p[1]);
      v.why = buf;
      return v;
    }
    if (p[2] > stack.surface_z + test.max_height_m) {
      v.why = "node " + std::to_string(i) + " is " + cm(p[2] - stack.surface_z) + " above the stack's surface (at most " +
              cm(test.max_height_m) + ")";
      return v;
    }
  }
  // 2. A W/2 x L/2 footprint.
  if (std::abs(v.side_a_m - want_a) > test.size_tol_m || std::abs(v.side_b_m - want_b) > test.size_tol_m) {
    v.why = "the folded towel covers " + cm(v.side_a_m) + " x " + cm(v.side_b_m) + ", a quarter fold " + cm(want_a) +
            " x " + cm(want_b) + " (within " + cm(test.size_tol_m) + ")";
    return v;
  }
  // 3. The corners together at the footprint's corner nearest them.
  for (int k = 0; k < 4; ++k)
    if (v.corner_error_m[k] > test.corner_tol_m) {
      v.why = "corner " + std::to_string(k) + " lies " + cm(v.corner_error_m[k]) +
              " from where a quarter fold puts it (at most " + cm(test.corner_tol_m) + ")";
      return v;
    }
  v.folded = true;
  return v;
}

}  // namespace graspflow::fold
