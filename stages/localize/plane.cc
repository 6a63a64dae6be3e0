#include "stages/localize/plane.h"

#include <cmath>
#include <cstdio>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include "engine/registry.h"
#include "stages/paper_scale.h"

namespace graspflow::vision {

namespace {

cv::Vec3d pixel_ray(const StereoRig& rig, cv::Point2f px) {
  return cv::Vec3d((px.x - rig.cx) / rig.focal_px, (px.y - rig.cy) / rig.focal_px, 1.0);
}

/// Where the ray through `px` meets the plane n . X = n . c; false when parallel or behind.
bool on_plane(const StereoRig& rig, cv::Point2f px, const cv::Vec3d& n, const cv::Vec3d& c, cv::Vec3d& out) {
  const cv::Vec3d r = pixel_ray(rig, px);
  const double denom = n.dot(r);
  if (std::abs(denom) < 1e-9) return false;
  const double t = n.dot(c) / denom;
  if (t <= 0) return false;
  out = r * t;
  return true;
}

}  // namespace

Corner3D localize_corner(const Corner2D& corner, const PointCloud& points, const StereoRig& rig,
                         const PlaneFitSettings& s) {
  Corner3D out;
  out.image = corner;
  // The wedge: p - tip = alpha ray_a + beta ray_b with alpha, beta >= 0.
  const cv::Point2f a = corner.ray_a, b = corner.ray_b;
  const float det = a.x * b.y - a.y * b.x;
  if (std::abs(det) < 1e-6f) {
    out.rejected_because = "degenerate corner (parallel rays)";
    return out;
  }
  const int r = static_cast<int>(std::ceil(s.radius_px));
  const int step = std::max(1, r / 100);  // about 100 x 100 samples at most
  std::vector<Eigen::Vector3d> xyz;
  std::vector<double> weight;
  for (int dy = -r; dy <= r; dy += step) {
    for (int dx = -r; dx <= r; dx += step) {
      if (dx * dx + dy * dy > r * r) continue;
      const int x = static_cast<int>(std::lround(corner.tip.x)) + dx;
      const int y = static_cast<int>(std::lround(corner.tip.y)) + dy;
      if (x < 0 || y < 0 || x >= points.xyz.cols || y >= points.xyz.rows) continue;
      const float px = static_cast<float>(x) - corner.tip.x, py = static_cast<float>(y) - corner.tip.y;
      const float alpha = (px * b.y - py * b.x) / det, beta = (a.x * py - a.y * px) / det;
      if (alpha < 0 || beta < 0) continue;
      if (points.confidence.at<float>(y, x) < s.min_confidence) continue;
      const cv::Vec3f p = points.xyz.at<cv::Vec3f>(y, x);
      if (!std::isfinite(p[2])) continue;
      xyz.emplace_back(p[0], p[1], p[2]);
      weight.push_back(std::exp(-0.5 * (px * px + py * py) / (s.sigma_px * s.sigma_px)) * step * step);
    }
  }
  double total = 0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < xyz.size(); ++i) total += weight[i], centre += weight[i] * xyz[i];
  if (total < s.min_weight) {
    out.rejected_because = "too little weight on confident 3-D points (" + std::to_string(total) + " < " +
                           std::to_string(s.min_weight) + ")";
    return out;
  }
  centre /= total;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < xyz.size(); ++i) {
    const Eigen::Vector3d d = xyz[i] - centre;
    covariance += weight[i] * d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  Eigen::Vector3d n = solver.eigenvectors().col(0);  // smallest eigenvalue first
  if (n.dot(centre) > 0) n = -n;                      // towards the camera
  double outlying = 0;
  for (size_t i = 0; i < xyz.size(); ++i)
    if (std::abs(n.dot(xyz[i] - centre)) > s.outlier_m) outlying += weight[i];
  if (outlying > s.max_outlier_fraction * total) {
    // One wording for every corner it rejects, so that rejections can be counted by reason.
    char why[96];
    std::snprintf(why, sizeof why, "not planar: over %g %% of the weight lies beyond %g cm", 100 * s.max_outlier_fraction,
                  100 * s.outlier_m);
    out.rejected_because = why;
    return out;
  }
  out.normal = cv::Vec3d(n.x(), n.y(), n.z());
  const cv::Vec3d c(centre.x(), centre.y(), centre.z());
  cv::Vec3d end_a, end_b;
  if (!on_plane(rig, corner.tip, out.normal, c, out.tip) ||
      !on_plane(rig, corner.tip + a * std::max(1.0f, corner.side_a), out.normal, c, end_a) ||
      !on_plane(rig, corner.tip + b * std::max(1.0f, corner.side_b), out.normal, c, end_b)) {
    out.rejected_because = "the plane is seen edge-on";
    return out;
  }
  out.ray_a = cv::normalize(end_a - out.tip);
  out.ray_b = cv::normalize(end_b - out.tip);
  out.accepted = true;
  return out;
}

Contract PlaneLocalize::contract() {
  Contract c("localize.plane", "Each corner placed in 3-D by a Gaussian-weighted plane fit, or rejected");
  c.implements("source 000, section III-D");
  c.input<Corners2D>("corners", "the 2-D corners");
  c.input<PointCloud>("points", "the stereo points");
  c.input<StereoRig>("rig", "the rectified geometry");
  c.optional_input<Image>("image", "the left image, only to draw the result on for debug_dir");
  c.output<Corners3D>("corners", "every corner, accepted or with the reason it was rejected");
  c.settings<Settings>();
  DebugImages::declare(c);
  return c;
}

void PlaneLocalize::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::radius_px, "radius_px", "px at 3312x4416", "points within this distance of the tip are used")
      .range(1, 10000);
  s.add(&Settings::sigma_px, "sigma_px", "px at 3312x4416", "the Gaussian weight's width, centred on the tip")
      .range(1, 10000);
  s.add(&Settings::min_confidence, "min_confidence", "", "stereo confidence a point needs").range(0, 1);
  s.add(&Settings::min_weight, "min_weight", "", "total weight needed (about: full-weight points)").range(0, 1e9);
  s.add(&Settings::outlier_m, "outlier_m", "m", "a point further from the plane is an outlier").range(0, 1);
  s.add(&Settings::max_outlier_fraction, "max_outlier_fraction", "", "largest share of the weight on outliers").range(0, 1);
}

Status PlaneLocalize::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  at_paper_size_.radius_px = settings_.radius_px;
  at_paper_size_.sigma_px = settings_.sigma_px;
  at_paper_size_.min_confidence = settings_.min_confidence;
  at_paper_size_.min_weight = settings_.min_weight;
  at_paper_size_.outlier_m = settings_.outlier_m;
  at_paper_size_.max_outlier_fraction = settings_.max_outlier_fraction;
  return debug_.open(p);
}

Status PlaneLocalize::process(FrameContext& frame) {
  const auto& corners = frame.in<Corners2D>("corners");
  const auto& points = frame.in<PointCloud>("points");
  const auto& rig = frame.in<StereoRig>("rig");
  PlaneFitSettings s = at_paper_size_;
  const double scale = paper_scale(points.xyz.size());
  s.radius_px *= scale;
  s.sigma_px *= scale;
  Corners3D out;
  for (const Corner2D& c : corners) out.push_back(localize_corner(c, points, rig, s));
  const Image* image = frame.in_optional<Image>("image");
  if (debug_.enabled() && image) {
    // Accepted corners in yellow with their normal (5 cm, projected); rejected ones in blue with why.
    cv::Mat picture = image->bgr.clone();
    for (const Corner3D& c : out) {
      const cv::Scalar colour = c.accepted ? cv::Scalar(0, 255, 255) : cv::Scalar(255, 0, 0);
      cv::circle(picture, c.image.tip, 24, colour, 6);
      if (c.accepted) cv::line(picture, c.image.tip, rig.project(c.tip + 0.05 * c.normal), colour, 6);
      else cv::putText(picture, c.rejected_because.substr(0, 40), c.image.tip + cv::Point2f(14, 0),
                       cv::FONT_HERSHEY_SIMPLEX, 0.8, colour, 2);
    }
    debug_.png("localized", frame.seq(), picture);
  }
  frame.out("corners", std::move(out));
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::PlaneLocalize)
