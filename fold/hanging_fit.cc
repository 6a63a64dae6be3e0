#include "fold/hanging_fit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace graspflow::fold {

namespace {

// The value below which `share` of the weights lie, over bins 0..n-1.
int percentile(const std::vector<int>& counts, double share) {
  long total = 0;
  for (const int c : counts) total += c;
  const double goal = share * static_cast<double>(total);
  long seen = 0;
  for (size_t i = 0; i < counts.size(); ++i) {
    seen += counts[i];
    if (static_cast<double>(seen) >= goal) return static_cast<int>(i);
  }
  return static_cast<int>(counts.size()) - 1;
}

}  // namespace

std::string HangingRectangle::str() const {
  char text[200];
  std::snprintf(text, sizeof text, "%.2f x %.2f m below a %.2f m spread, fit %.2f, hanging %.2f m left and %.2f m right",
                width_m, height_m, spread_m, iou, left_hang_m, right_hang_m);
  return text;
}

void draw_hanging_fit(cv::Mat& bgr, const cv::Mat& mask, const PinholeView& camera, const HangingRectangle& fit,
                      const cv::Vec3d& left_grip, const cv::Vec3d& right_grip) {
  const auto pixel = [&](const cv::Vec3d& p) {
    const cv::Vec3d o = camera.rotation.t() * (p - camera.position);
    return cv::Point(static_cast<int>(std::lround(camera.focal_px * o[0] / o[2] + camera.cx)),
                     static_cast<int>(std::lround(camera.focal_px * o[1] / o[2] + camera.cy)));
  };
  cv::Mat tint(bgr.size(), bgr.type(), cv::Scalar(255, 0, 255));
  cv::Mat blended;
  cv::addWeighted(bgr, 0.7, tint, 0.3, 0, blended);
  blended.copyTo(bgr, mask);
  const int thick = std::max(2, bgr.cols / 400);
  std::vector<cv::Point> box;
  for (const cv::Vec3d& c : fit.corners) box.push_back(pixel(c));
  cv::polylines(bgr, std::vector<std::vector<cv::Point>>{box}, true, cv::Scalar(0, 255, 255), thick, cv::LINE_AA);
  for (const cv::Vec3d& g : {left_grip, right_grip}) cv::circle(bgr, pixel(g), 4 * thick, cv::Scalar(0, 0, 255), thick, cv::LINE_AA);
  cv::putText(bgr, fit.str(), {20, 20 + 12 * thick}, cv::FONT_HERSHEY_SIMPLEX, 0.3 * thick, cv::Scalar(255, 255, 255), thick, cv::LINE_AA);
}

Result<HangingRectangle> fit_hanging_rectangle(const cv::Mat& mask, const PinholeView& camera, const cv::Vec3d& left_grip,
                                               const cv::Vec3d& right_grip, double min_z, double cell_m) {
  if (mask.empty() || mask.type() != CV_8U) return Status::error("the foreground mask is empty or not 8-bit");
  cv::Vec3d along = right_grip - left_grip;
  along[2] = 0;
  const double spread = cv::norm(right_grip - left_grip);
  if (cv::norm(along) < 0.05) return Status::refused("grips", "the grips are less than 5 cm apart across");
  along = cv::normalize(along);
  const cv::Vec3d normal(along[1], -along[0], 0);  // horizontal, across the line: the plane is vertical
  const double line_z = (left_grip[2] + right_grip[2]) / 2;

  // The plane's grid: s along the line from the left grip (0.5 m beyond each grip), t down
  // from the line (3 cm above it, where the pinched edge stands, to 1.5 m below). Above that
  // are the fingers and wrists, never the cloth of a towel pulled taut.
  const double reach = 0.5, above = 0.03, below = 1.5;
  const int cols = static_cast<int>(std::ceil((spread + 2 * reach) / cell_m));
  const int rows = static_cast<int>(std::ceil((above + below) / cell_m));
  cv::Mat rays(rows, cols, CV_32S, cv::Scalar(0)), hits(rows, cols, CV_32S, cv::Scalar(0));
  const int step = std::max(1, static_cast<int>(std::lround(mask.cols / 816.0)));
  for (int y = 0; y < mask.rows; y += step) {
    const uchar* m = mask.ptr<uchar>(y);
    for (int x = 0; x < mask.cols; x += step) {
      const cv::Vec3d ray = camera.rotation * cv::Vec3d((x - camera.cx) / camera.focal_px, (y - camera.cy) / camera.focal_px, 1);
      const double facing = ray.dot(normal);
      if (std::abs(facing) < 1e-9) continue;
      const double k = (left_grip - camera.position).dot(normal) / facing;
      if (k <= 0) continue;
      const cv::Vec3d p = camera.position + ray * k;
      if (p[2] < min_z) continue;
      const int c = static_cast<int>(std::floor(((p - left_grip).dot(along) + reach) / cell_m));
      const int r = static_cast<int>(std::floor((line_z - p[2] + above) / cell_m));
      if (c < 0 || c >= cols || r < 0 || r >= rows) continue;
      ++rays.at<int>(r, c);
      if (m[x]) ++hits.at<int>(r, c);
    }
  }
  cv::Mat silhouette(rows, cols, CV_8U, cv::Scalar(0));
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      if (rays.at<int>(r, c) > 0 && 2 * hits.at<int>(r, c) >= rays.at<int>(r, c)) silhouette.at<uchar>(r, c) = 255;
  // The towel is the largest connected part (specks of noise, a finger, the other table go).
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(silhouette, labels, stats, centroids, 8, CV_32S);
  int largest = 0;
  for (int l = 1; l < n; ++l)
    if (largest == 0 || stats.at<int>(l, cv::CC_STAT_AREA) > stats.at<int>(largest, cv::CC_STAT_AREA)) largest = l;
  const int cells = largest ? stats.at<int>(largest, cv::CC_STAT_AREA) : 0;
  if (cells < 100)
    return Status::refused("too_little", "the towel's silhouette in the grips' plane has " + std::to_string(cells) +
                                             " cells of " + std::to_string(cell_m * 100) + " cm (at least 100)");
  std::vector<int> by_col(static_cast<size_t>(cols), 0), by_row(static_cast<size_t>(rows), 0);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      if (labels.at<int>(r, c) == largest) ++by_col[static_cast<size_t>(c)], ++by_row[static_cast<size_t>(r)];
  const int c0 = percentile(by_col, 0.02), c1 = percentile(by_col, 0.98);
  const int r0 = percentile(by_row, 0.02), r1 = std::max(r0, percentile(by_row, 0.98));
  int inside = 0;
  for (int r = r0; r <= r1; ++r)
    for (int c = c0; c <= c1; ++c) inside += labels.at<int>(r, c) == largest;
  const int rectangle = (c1 - c0 + 1) * (r1 - r0 + 1);

  HangingRectangle fit;
  const auto at = [&](double col, double row) {
    return left_grip + along * (col * cell_m - reach) + cv::Vec3d(0, 0, line_z - left_grip[2] - (row * cell_m - above));
  };
  fit.corners[0] = at(c0, r0);
  fit.corners[1] = at(c1 + 1, r0);
  fit.corners[2] = at(c1 + 1, r1 + 1);
  fit.corners[3] = at(c0, r1 + 1);
  fit.spread_m = spread;
  fit.width_m = (c1 - c0 + 1) * cell_m;
  fit.height_m = (r1 - r0 + 1) * cell_m;
  const int line_row = static_cast<int>(std::lround(above / cell_m));
  fit.cells = cells;
  fit.iou = static_cast<double>(inside) / (rectangle + cells - inside);
  // Each side's depth: the lowest silhouette cell in the outer quarter of the rectangle.
  const int quarter = std::max(1, (c1 - c0 + 1) / 4);
  for (auto [from, to, depth] : {std::tuple{c0, c0 + quarter, &fit.left_hang_m}, std::tuple{c1 - quarter, c1 + 1, &fit.right_hang_m}})
    for (int r = rows - 1; r >= 0 && *depth == 0; --r)
      for (int c = std::max(0, from); c < std::min(cols, to); ++c)
        if (labels.at<int>(r, c) == largest) {
          *depth = (r + 1 - line_row) * cell_m;
          break;
        }
  return fit;
}

}  // namespace graspflow::fold
