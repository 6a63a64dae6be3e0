#include "eval/hanging.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace graspflow::eval {

bool on_real_outline(cv::Point2f pixel, const cv::Mat& hem_m, const cv::Mat& depth, const OutlineTruthRule& rule) {
  const int cx = static_cast<int>(std::lround(pixel.x)), cy = static_cast<int>(std::lround(pixel.y));
  const int x0 = std::max(0, cx - rule.radius_px), x1 = std::min(hem_m.cols - 1, cx + rule.radius_px);
  const int y0 = std::max(0, cy - rule.radius_px), y1 = std::min(hem_m.rows - 1, cy + rule.radius_px);
  float nearest = 0;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const float z = depth.at<float>(y, x);
      if (hem_m.at<float>(y, x) >= 0 && z > 0 && (nearest == 0 || z < nearest)) nearest = z;
    }
  if (nearest == 0) return false;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const float h = hem_m.at<float>(y, x), z = depth.at<float>(y, x);
      if (h >= 0 && z > 0 && z <= nearest + rule.near_layer_m && h <= rule.hem_within_m) return true;
    }
  return false;
}

namespace {

int root(std::vector<int>& parent, int i) {
  while (parent[static_cast<size_t>(i)] != i) i = parent[static_cast<size_t>(i)] = parent[static_cast<size_t>(parent[static_cast<size_t>(i)])];
  return i;
}

}  // namespace

int layers_grasped(const sim::ClothMesh& mesh, const vision::VirtualGripper& gripper, cv::Vec3d point,
                   const cv::Matx33d& rotation, const LayerRule& rule) {
  const cv::Matx33d to_gripper = rotation.t();
  std::vector<cv::Vec2d> inside;  // towel coordinates of the surface samples between the fingers
  const double reach = gripper.finger_length_m + gripper.palm_depth_m + gripper.gap_m;
  for (const cv::Vec3i& t : mesh.triangles) {
    const cv::Vec3d& a = mesh.positions[static_cast<size_t>(t[0])];
    const cv::Vec3d& b = mesh.positions[static_cast<size_t>(t[1])];
    const cv::Vec3d& c = mesh.positions[static_cast<size_t>(t[2])];
    // A triangle wholly farther than the gripper reaches cannot be in it.
    if (cv::norm(a - point) > reach + cv::norm(b - a) + cv::norm(c - a)) continue;
    const double longest = std::max({cv::norm(b - a), cv::norm(c - b), cv::norm(a - c)});
    const int n = std::max(1, static_cast<int>(std::ceil(longest / rule.sample_m)));
    const cv::Vec2d& ua = mesh.uv[static_cast<size_t>(t[0])];
    const cv::Vec2d& ub = mesh.uv[static_cast<size_t>(t[1])];
    const cv::Vec2d& uc = mesh.uv[static_cast<size_t>(t[2])];
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const double wb = static_cast<double>(i) / n, wc = static_cast<double>(j) / n, wa = 1 - wb - wc;
        const cv::Vec3d p = wa * a + wb * b + wc * c;
        if (gripper.part(to_gripper * (p - point)) == vision::VirtualGripper::Part::Between)
          inside.push_back(wa * ua + wb * ub + wc * uc);
      }
  }
  // Single linkage on the flat cloth: samples within link_m are one piece.
  std::vector<int> parent(inside.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (size_t i = 0; i < inside.size(); ++i)
    for (size_t j = i + 1; j < inside.size(); ++j)
      if (cv::norm(inside[i] - inside[j]) <= rule.link_m) parent[static_cast<size_t>(root(parent, static_cast<int>(i)))] = root(parent, static_cast<int>(j));
  int pieces = 0;
  for (size_t i = 0; i < inside.size(); ++i) pieces += root(parent, static_cast<int>(i)) == static_cast<int>(i);
  return pieces;
}

}  // namespace graspflow::eval
