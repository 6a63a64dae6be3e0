#include "stages/grasp/outline_points.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace graspflow::vision {

namespace {

/// Which side of the line through `at` along the unit `along` the point `p` lies on: +1, -1,
/// or 0 within 10 degrees of it (an edge that runs on along e1's line, bent by a pixel).
int side(cv::Point2f at, cv::Point2f along, cv::Point2f p) {
  const cv::Point2f d = p - at;
  const float n = std::hypot(d.x, d.y);
  if (n == 0) return 0;
  const float sine = (along.x * d.y - along.y * d.x) / n;
  return sine > 0.17f ? 1 : sine < -0.17f ? -1 : 0;
}

struct Layer {
  int pixels = 0;
  cv::Point2f centroid;
  double depth_m = 0;
};

/// The parts of the window around `at` that the edges cut it into, largest first.
std::vector<Layer> layers_around(const DepthImage& depth, const DepthEdges& edges, cv::Point2f at, int window) {
  const cv::Rect area = cv::Rect(cv::Point(cvRound(at.x) - window / 2, cvRound(at.y) - window / 2), cv::Size(window, window)) &
                        cv::Rect(0, 0, depth.metres.cols, depth.metres.rows);
  cv::Mat cut = cv::Mat::zeros(area.size(), CV_8U);
  for (const auto& e : edges.edges)
    for (const cv::Point& p : e.pixels)
      if (area.contains(p)) cut.at<uint8_t>(p - area.tl()) = 255;
  cv::dilate(cut, cut, cv::Mat());  // a thinned edge leaks diagonally; 3 px wide it does not
  cv::Mat open(area.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < area.height; ++y)
    for (int x = 0; x < area.width; ++x)
      if (!cut.at<uint8_t>(y, x) && depth.metres.at<float>(y + area.y, x + area.x) > 0) open.at<uint8_t>(y, x) = 255;
  cv::Mat labels;
  const int n = cv::connectedComponents(open, labels, 4, CV_32S);
  std::vector<Layer> parts(static_cast<size_t>(std::max(n - 1, 0)));
  for (int y = 0; y < area.height; ++y)
    for (int x = 0; x < area.width; ++x) {
      const int l = labels.at<int>(y, x);
      if (l <= 0) continue;
      Layer& part = parts[static_cast<size_t>(l - 1)];
      ++part.pixels;
      part.centroid += cv::Point2f(static_cast<float>(x + area.x), static_cast<float>(y + area.y));
      part.depth_m += depth.metres.at<float>(y + area.y, x + area.x);
    }
  for (Layer& part : parts) {
    part.centroid /= static_cast<float>(part.pixels);
    part.depth_m /= part.pixels;
  }
  std::sort(parts.begin(), parts.end(), [](const Layer& a, const Layer& b) { return a.pixels > b.pixels; });
  return parts;
}

}  // namespace

std::vector<FoldVerdict> judge_folds(const DepthImage& depth, const DepthEdges& edges, const OutlineSettings& s) {
  std::vector<FoldVerdict> out;
  const float level = static_cast<float>(std::sin(s.heading_deg * CV_PI / 180));
  for (size_t ji = 0; ji < edges.junctions.size(); ++ji) {
    const DepthJunction& j = edges.junctions[ji];
    if (j.edges.size() != 3) continue;  // condition 1
    FoldVerdict v;
    v.junction = static_cast<int>(ji);
    std::array<cv::Point2f, 3> heading;
    for (int k = 0; k < 3; ++k) heading[k] = edges.edges[j.edges[k]].heading(j.ends[k]);
    // Condition 2: e1 the upward edge nearest the vertical, e3 the downward one of the others.
    int k1 = -1, k3 = -1;
    for (int k = 0; k < 3; ++k)
      if (heading[k].dot(s.up) >= level && (k1 < 0 || heading[k].dot(s.up) > heading[k1].dot(s.up))) k1 = k;
    for (int k = 0; k < 3; ++k)
      if (k != k1 && -heading[k].dot(s.up) >= level && (k3 < 0 || heading[k].dot(s.up) < heading[k3].dot(s.up))) k3 = k;
    if (k1 < 0 || k3 < 0) {
      v.rejected_because = k1 < 0 ? "no edge heads up towards the grip" : "no other edge heads down";
      out.push_back(v);
      continue;
    }
    const int k2 = 3 - k1 - k3;
    v.e1 = j.edges[k1];
    v.e2 = j.edges[k2];
    v.e3 = j.edges[k3];
    // Condition 3: e2 and e3 on one side of e1's line, that side S1 (e3 may run on along the
    // line itself, as a side outline that a fold's edge meets does).
    const int s2_side = side(j.at, heading[k1], j.at + 5 * heading[k2]);
    const int s3_side = side(j.at, heading[k1], j.at + 5 * heading[k3]);
    if (s2_side == 0 || s3_side == -s2_side) {
      v.rejected_because = "e2 and e3 are not on one side of e1";
      out.push_back(v);
      continue;
    }
    // Condition 4: the three largest parts around it, one in S2 and two in S1, in depth order.
    const std::vector<Layer> parts = layers_around(depth, edges, j.at, s.window_px);
    if (parts.size() < 3) {
      v.rejected_because = "fewer than three layers around it";
      out.push_back(v);
      continue;
    }
    std::vector<const Layer*> in_s1, in_s2;
    for (int k = 0; k < 3; ++k) (side(j.at, heading[k1], parts[k].centroid) == s2_side ? in_s1 : in_s2).push_back(&parts[k]);
    if (in_s2.size() != 1 || in_s1.size() != 2) {
      v.rejected_because = "its three layers are not one beyond e1 and two between its edges";
      out.push_back(v);
      continue;
    }
    const auto height = [&](const Layer* l) { return (l->centroid - j.at).dot(s.up); };
    const Layer* upper = height(in_s1[0]) > height(in_s1[1]) ? in_s1[0] : in_s1[1];
    const Layer* lower = upper == in_s1[0] ? in_s1[1] : in_s1[0];
    v.far_m = in_s2[0]->depth_m;
    v.middle_m = lower->depth_m;
    v.near_m = upper->depth_m;
    if (!(v.far_m - v.middle_m >= s.layer_step_m && v.middle_m - v.near_m >= s.layer_step_m))
      v.rejected_because = "its layers are not in a fold's order (beyond e1 farthest, S1's upper one closest)";
    out.push_back(v);
  }
  return out;
}

std::vector<HorizontalEdge> horizontal_edges(const DepthEdges& edges, const OutlineSettings& s) {
  std::vector<HorizontalEdge> out;
  const double limit = std::sin(s.horizontal_deg * CV_PI / 180);
  for (size_t e = 0; e < edges.edges.size(); ++e) {
    const auto& c = edges.edges[e].coarse;
    for (size_t k = 1; k < c.size(); ++k) {
      const cv::Point2f d = c[k] - c[k - 1];
      const double length = std::hypot(d.x, d.y);
      if (length < s.min_horizontal_px) continue;
      if (std::abs(d.dot(s.up)) / length <= limit) out.push_back({static_cast<int>(e), c[k - 1], c[k]});
    }
  }
  return out;
}

double edge_rounding_m(const DepthImage& depth, cv::Point a, cv::Point b) {
  const cv::Point2f d(static_cast<float>(b.x - a.x), static_cast<float>(b.y - a.y));
  const float length = std::hypot(d.x, d.y);
  if (length < 1) return std::nan("");
  const cv::Point2f along = d / length, normal(-along.y, along.x);
  auto reading = [&](cv::Point2f p) {
    const int x = static_cast<int>(std::lround(p.x)), y = static_cast<int>(std::lround(p.y));
    if (x < 0 || y < 0 || x >= depth.metres.cols || y >= depth.metres.rows) return 0.0f;
    return depth.metres.at<float>(y, x);
  };
  auto mean_between = [&](cv::Point2f on, float side, int from, int to) {
    double sum = 0;
    int n = 0;
    for (int k = from; k <= to; ++k) {
      const float z = reading(on + normal * (side * static_cast<float>(k)));
      if (z > 0) {
        sum += z;
        ++n;
      }
    }
    return n > 0 ? sum / n : 0.0;
  };
  std::vector<double> rises;
  for (float t = 0.2f * length; t <= 0.8f * length; t += 1) {
    const cv::Point2f on = cv::Point2f(static_cast<float>(a.x), static_cast<float>(a.y)) + along * t;
    const double far_plus = mean_between(on, 1, 10, 14), far_minus = mean_between(on, -1, 10, 14);
    if (far_plus <= 0 && far_minus <= 0) continue;
    const float side = far_minus <= 0 || (far_plus > 0 && far_plus < far_minus) ? 1.0f : -1.0f;
    const double near = mean_between(on, side, 2, 4), far = side > 0 ? far_plus : far_minus;
    if (near > 0 && far > 0) rises.push_back(near - far);
  }
  if (rises.size() < 3) return std::nan("");
  std::nth_element(rises.begin(), rises.begin() + static_cast<long>(rises.size() / 2), rises.end());
  return rises[rises.size() / 2];
}

}  // namespace graspflow::vision
