#include "stages/grasp/graspability.h"

#include <algorithm>
#include <cmath>

namespace graspflow::vision {

double graspability_cost(double md_m, double gap_m, int ga, int fp) {
  if (fp <= 0 || gap_m <= 0) return 1;
  return 1 - 0.75 * md_m / (gap_m / 2) - 0.25 * static_cast<double>(ga) / fp;
}

Graspability::Graspability(std::vector<cv::Vec3f> cloud) : cloud_(std::move(cloud)) {
  if (cloud_.empty()) return;
  data_ = cv::Mat(static_cast<int>(cloud_.size()), 3, CV_32F, cloud_.data());
  index_ = std::make_unique<cv::flann::Index>(data_, cv::flann::KDTreeIndexParams(1));
}

std::vector<cv::Vec3f> Graspability::near(cv::Vec3d c, double radius) const {
  std::vector<cv::Vec3f> out;
  if (!index_) return out;
  const cv::Mat query = (cv::Mat_<float>(1, 3) << static_cast<float>(c[0]), static_cast<float>(c[1]),
                         static_cast<float>(c[2]));
  cv::Mat indices, dists;
  // Exact: a single tree searched without a limit on the leaves checked.
  const int n = index_->radiusSearch(query, indices, dists, static_cast<float>(radius * radius),
                                     static_cast<int>(cloud_.size()), cv::flann::SearchParams(-1));
  out.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) out.push_back(cloud_[static_cast<size_t>(indices.at<int>(0, i))]);
  return out;
}

bool Graspability::no_layer_behind(cv::Vec3f point, cv::Vec3f view, double layer_m, double radius_m) const {
  for (const cv::Vec3f& q : near(point, layer_m + radius_m)) {
    const cv::Vec3f d = q - point;
    const float behind = d.dot(view);
    if (behind > 0.005f && behind <= layer_m && cv::norm(d - behind * view) <= radius_m) return false;
  }
  return true;
}

namespace {

double reach(const VirtualGripper& g) {
  const double x = g.finger_length_m + g.palm_depth_m + g.grasp_depth_m;
  const double y = g.gap_m / 2 + g.finger_thickness_m, z = g.finger_width_m / 2;
  return std::sqrt(x * x + y * y + z * z);
}

/// The verdict on points already near the gripper.
GraspTrial place(const VirtualGripper& g, const std::vector<cv::Vec3f>& pts, cv::Vec3d point, const cv::Matx33d& R) {
  GraspTrial t;
  t.point = point;
  t.rotation = R;
  const cv::Matx33d Rt = R.t();
  const double half = g.gap_m / 2;
  double md = half;
  for (const cv::Vec3f& p : pts) {
    const cv::Vec3d l = Rt * (cv::Vec3d(p[0], p[1], p[2]) - point);
    const VirtualGripper::Part part = g.part(l);
    if (part == VirtualGripper::Part::Outside) continue;
    if (part == VirtualGripper::Part::Body) return t;
    ++t.fp;
    if (g.in_grasp_area(l)) ++t.ga;
    md = std::min(md, half - std::abs(l[1]));
  }
  t.free = true;
  t.md = t.fp > 0 ? md : 0;
  t.cost = graspability_cost(t.md, g.gap_m, t.ga, t.fp);
  return t;
}

}  // namespace

GraspTrial Graspability::trial(const VirtualGripper& g, cv::Vec3d point, const cv::Matx33d& rotation) const {
  return place(g, near(point, reach(g)), point, rotation);
}

std::vector<cv::Matx33d> Graspability::orientations(double step_deg) {
  std::vector<cv::Matx33d> out;
  const double s = step_deg * CV_PI / 180;
  const int full = static_cast<int>(std::lround(360 / step_deg)), half = static_cast<int>(std::lround(180 / step_deg));
  for (int iy = 0; iy < full; ++iy)
    for (int ip = 0; ip <= half; ++ip)
      for (int ir = 0; ir < half; ++ir) {  // a half turn of roll: the fingers swapped are the same gripper
        const double yaw = iy * s, pitch = -CV_PI / 2 + ip * s, roll = ir * s;
        const cv::Matx33d Rz(std::cos(yaw), -std::sin(yaw), 0, std::sin(yaw), std::cos(yaw), 0, 0, 0, 1);
        const cv::Matx33d Ry(std::cos(pitch), 0, std::sin(pitch), 0, 1, 0, -std::sin(pitch), 0, std::cos(pitch));
        const cv::Matx33d Rx(1, 0, 0, 0, std::cos(roll), -std::sin(roll), 0, std::sin(roll), std::cos(roll));
        out.push_back(Rz * Ry * Rx);
      }
  return out;
}

std::vector<GraspTrial> Graspability::free_orientations(const VirtualGripper& g, cv::Vec3d point, double step_deg) const {
  const std::vector<cv::Vec3f> pts = near(point, reach(g));
  std::vector<GraspTrial> out;
  for (const cv::Matx33d& R : orientations(step_deg)) {
    GraspTrial t = place(g, pts, point, R);
    if (t.free && t.fp > 0) out.push_back(t);  // free, and the cloth between the fingers
  }
  std::stable_sort(out.begin(), out.end(), [](const GraspTrial& a, const GraspTrial& b) { return a.cost < b.cost; });
  return out;
}

std::optional<GraspTrial> Graspability::check(const VirtualGripper& g, cv::Vec3d candidate, cv::Vec3d along,
                                              double spacing_m, double step_deg) const {
  const double n = cv::norm(along);
  const cv::Vec3d dir = n > 0 ? along * (1 / n) : cv::Vec3d(1, 0, 0);
  std::optional<GraspTrial> best;
  for (int k = 0; k < 4; ++k) {
    const auto found = free_orientations(g, candidate + (k - 1.5) * spacing_m * dir, step_deg);
    if (!found.empty() && (!best || found.front().cost < best->cost)) best = found.front();
  }
  return best;
}

}  // namespace graspflow::vision
