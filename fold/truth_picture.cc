#include "fold/truth_picture.h"

#include <array>

#include <opencv2/imgproc.hpp>

namespace graspflow::fold {

cv::Mat draw_towel_truth(const graspflow_msgs::towel_truth_t& towel, const TruthView& view,
                         const std::string& caption) {
  const double s = view.px_per_m;
  const int top_w = static_cast<int>((view.high[0] - view.low[0]) * s),
            top_h = static_cast<int>((view.high[1] - view.low[1]) * s);
  const cv::Vec2d axis = cv::normalize(view.side_axis);
  // The side view spans the top view's box along the axis (its corners' extent).
  double a_min = 1e9, a_max = -1e9;
  for (const double x : {view.low[0], view.high[0]})
    for (const double y : {view.low[1], view.high[1]}) {
      const double a = cv::Vec2d(x, y).dot(axis);
      a_min = std::min(a_min, a), a_max = std::max(a_max, a);
    }
  const int side_w = static_cast<int>((a_max - a_min) * s),
            side_h = static_cast<int>((view.ceiling_z - view.floor_z) * s);
  const int margin = 30;
  cv::Mat image(margin + std::max(top_h, side_h), top_w + side_w + 10, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::rectangle(image, {0, margin}, {top_w - 1, margin + top_h - 1}, cv::Scalar(200, 200, 200), 1);
  cv::rectangle(image, {top_w + 10, margin}, {top_w + 10 + side_w - 1, margin + side_h - 1}, cv::Scalar(200, 200, 200),
                1);
  // From above: x to the right, y downwards (as the top camera shows the table).
  const auto above = [&](const cv::Vec3d& p) {
    return cv::Point(static_cast<int>((p[0] - view.low[0]) * s), margin + static_cast<int>((p[1] - view.low[1]) * s));
  };
  const auto beside = [&](const cv::Vec3d& p) {
    return cv::Point(top_w + 10 + static_cast<int>((cv::Vec2d(p[0], p[1]).dot(axis) - a_min) * s),
                     margin + static_cast<int>((view.ceiling_z - p[2]) * s));
  };
  // The quarters, by towel coordinates: (u < w/2, v < l/2) and so on, corner k's quarter in
  // corner k's colour.
  const std::array<cv::Scalar, 4> colour{cv::Scalar(40, 40, 220), cv::Scalar(40, 170, 40), cv::Scalar(220, 90, 30),
                                         cv::Scalar(30, 170, 230)};
  const int nx = towel.nx, ny = towel.ny;
  const auto node = [&](int ix, int iy) {
    const auto& n = towel.nodes.at(static_cast<size_t>(iy * nx + ix));
    return cv::Vec3d(n[0], n[1], n[2]);
  };
  const auto quarter = [&](int ix, int iy) {
    const bool right = 2 * ix >= nx - 1, far = 2 * iy >= ny - 1;
    return far ? (right ? 2 : 3) : (right ? 1 : 0);
  };
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix) {
      const cv::Scalar c = colour[static_cast<size_t>(quarter(ix, iy))];
      for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{0, 1}}) {
        if (ix + dx >= nx || iy + dy >= ny) continue;
        cv::line(image, above(node(ix, iy)), above(node(ix + dx, iy + dy)), c, 1, cv::LINE_AA);
        cv::line(image, beside(node(ix, iy)), beside(node(ix + dx, iy + dy)), c, 1, cv::LINE_AA);
      }
    }
  for (int k = 0; k < 4; ++k) {
    const cv::Vec3d p(towel.corners[k][0], towel.corners[k][1], towel.corners[k][2]);
    for (const cv::Point& at : {above(p), beside(p)}) {
      cv::circle(image, at, 7, colour[static_cast<size_t>(k)], cv::FILLED, cv::LINE_AA);
      cv::putText(image, std::to_string(k), at + cv::Point(-4, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                  cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    }
  }
  cv::putText(image, caption, {4, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return image;
}

}  // namespace graspflow::fold
