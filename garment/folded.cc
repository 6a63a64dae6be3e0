#include "garment/folded.h"

#include <algorithm>
#include <cmath>

#include "garment/contour.h"

namespace graspflow::garment {

namespace {

/// Where a point lies along the closed polygon, as arc length from vertex 0: on the nearest edge.
double arc_position(const std::vector<cv::Point2d>& polygon, cv::Point2d p) {
  double best = 1e300, at = 0, walked = 0;
  for (size_t m = 0; m < polygon.size(); ++m) {
    const cv::Point2d a = polygon[m], b = polygon[(m + 1) % polygon.size()];
    const double len = cv::norm(b - a);
    const double t = len > 0 ? std::clamp((p - a).dot(b - a) / (len * len), 0.0, 1.0) : 0;
    const double d = cv::norm(a + t * (b - a) - p);
    if (d < best) {
      best = d;
      at = walked + t * len;
    }
    walked += len;
  }
  return at;
}

}  // namespace

Result<FoldedModel> folded_model(const GarmentModel& model, const std::vector<cv::Point2d>& observed, const Fold& fold,
                                 double near, int number) {
  const int m = model.vertices();
  if (static_cast<int>(observed.size()) != m)
    return Status::error("a folded model needs the " + std::to_string(m) + " matched vertices, got " +
                         std::to_string(observed.size()));
  if (cv::norm(fold.from - fold.to) <= near) return Status::error("a fold's two ends must lie apart (more than `near`)");
  const double length = perimeter(observed);
  const double f = arc_position(observed, fold.from), t = arc_position(observed, fold.to);
  const double span = std::fmod(t - f + length, length);  // F clockwise to T
  // The vertices that stay: clockwise from T round to F, none of them near either.
  std::vector<int> kept;
  double walked = 0;
  std::vector<double> arc(m);
  for (int v = 0; v < m; ++v) {
    arc[v] = walked;
    walked += cv::norm(observed[(v + 1) % m] - observed[v]);
  }
  auto after_t = [&](int u) { return std::fmod(arc[u] - t + 2 * length, length); };
  std::vector<int> order(m);
  for (int v = 0; v < m; ++v) order[v] = v;
  std::sort(order.begin(), order.end(), [&](int x, int y) { return after_t(x) < after_t(y); });
  for (int v : order) {
    if (std::fmod(arc[v] - f + length, length) < span) break;  // past F: the rest is on the folded part
    const bool close = cv::norm(observed[v] - fold.from) <= near || cv::norm(observed[v] - fold.to) <= near;
    if (!close) kept.push_back(v);
  }
  if (kept.size() + 2 < 3) return Status::error("the fold leaves fewer than three vertices");
  // The folded polygon, clockwise: F, T, then the kept vertices.
  std::vector<cv::Point2d> polygon = {fold.from, fold.to};
  std::vector<std::string> names = {"fold" + std::to_string(number) + "_from", "fold" + std::to_string(number) + "_to"};
  std::vector<bool> is_new = {true, true};
  for (int v : kept) {
    polygon.push_back(observed[v]);
    names.push_back(model.vertex_name(v));
    is_new.push_back(false);
  }
  double angle_var = 1e300, length_var = 1e300;
  for (const Normal& n : model.angle_classes()) angle_var = std::min(angle_var, n.variance);
  for (const Normal& n : model.length_classes()) length_var = std::min(length_var, n.variance);
  const int n = static_cast<int>(polygon.size());
  const double p = perimeter(polygon);
  std::vector<Normal> angles, lengths;
  for (int v = 0; v < n; ++v) {
    const cv::Point2d a = polygon[(v + n - 1) % n], b = polygon[v], c = polygon[(v + 1) % n];
    angles.push_back({inner_angle(a, b, c), is_new[v] ? 2 * angle_var : angle_var});
    lengths.push_back({cv::norm(c - b) / p, is_new[v] || is_new[(v + 1) % n] ? 2 * length_var : length_var});
  }
  FoldedModel out{GarmentModel::unshared(model.category() + "_folded" + std::to_string(number), names, angles, lengths,
                                         model.topology().contour_points),
                  polygon};
  return out;
}

}  // namespace graspflow::garment
