#include "stages/grasp/filter.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_map>

#include "engine/registry.h"

namespace graspflow::vision {

namespace {

cv::Matx33d rpy_matrix(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch), sp = std::sin(pitch),
               cy = std::cos(yaw), sy = std::sin(yaw);
  return cv::Matx33d(cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
                     sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,  //
                     -sp, cp * sr, cp * cr);
}

std::string fmt(const char* format, double a, double b = 0, double c = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

}  // namespace

CameraPose CameraPose::from_body(const cv::Vec3d& xyz, double roll, double pitch, double yaw) {
  // Optical x (right) is body -y, optical y (down) is body -z, optical z (forward) is body x.
  const cv::Matx33d optical_to_body(0, 0, 1, -1, 0, 0, 0, -1, 0);
  CameraPose pose;
  pose.rotation = rpy_matrix(roll, pitch, yaw) * optical_to_body;
  pose.translation = xyz;
  return pose;
}

std::vector<Box> GripperShape::boxes(const cv::Vec3d& position, const cv::Vec3d& approach,
                                     const cv::Vec3d& closing) const {
  // Tool frame: z along the approach, y along the closing direction; the fingertips end at the
  // grasp point's depth.
  const cv::Vec3d z = cv::normalize(approach), y = cv::normalize(closing), x = y.cross(z);
  const cv::Matx33d axes(x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]);
  const double finger_len = finger_length_m + approach_m;  // swept back over the approach
  std::vector<Box> out;
  for (double side : {-1.0, 1.0}) {
    Box f;
    f.axes = axes;
    f.half = {finger_width_m / 2, finger_thickness_m / 2, finger_len / 2};
    f.center = position + side * (opening_m / 2 + finger_thickness_m / 2) * y - (finger_len / 2) * z;
    out.push_back(f);
  }
  Box palm;
  palm.axes = axes;
  palm.half = {finger_width_m / 2, opening_m / 2 + finger_thickness_m, (palm_depth_m + approach_m) / 2};
  palm.center = position - (finger_length_m + (palm_depth_m + approach_m) / 2) * z;
  out.push_back(palm);
  return out;
}

Contract GraspFilter::contract() {
  Contract c("grasp.filter", "Drops grasps the arm cannot carry out: workspace, table, and collision with the "
             "cloth (libccd), keeping each reason");
  c.implements("design.md, grasp planning (collision and workspace checks)");
  c.input<GraspCandidates>("grasps", "candidates from grasp.corner, camera frame");
  c.optional_input<PointCloud>("points", "the stereo point cloud; without it the cloth is not checked");
  c.optional_input<StereoRig>("rig", "to look only at the image region around each grasp");
  c.optional_input<Foreground>("foreground", "only points on the cloth are obstacles");
  c.output<GraspCandidates>("grasps", "every candidate, checked and in the base frame; feasible first");
  c.param_double("camera_x_m", -0.6, "m", "the camera body's position in the arm's base frame").range(-100, 100);
  c.param_double("camera_y_m", 0.0, "m", "").range(-100, 100);
  c.param_double("camera_z_m", 1.0, "m", "").range(-100, 100);
  c.param_double("camera_roll_deg", 0, "deg", "the camera body's orientation (x forward, y left, z up)")
      .range(-360, 360);
  c.param_double("camera_pitch_deg", 0, "deg", "").range(-360, 360);
  c.param_double("camera_yaw_deg", 0, "deg", "").range(-360, 360);
  c.param_double("workspace_min_x_m", 0.1, "m", "the arm's workspace box in its base frame").range(-100, 100);
  c.param_double("workspace_max_x_m", 1.0, "m", "").range(-100, 100);
  c.param_double("workspace_min_y_m", -0.6, "m", "").range(-100, 100);
  c.param_double("workspace_max_y_m", 0.6, "m", "").range(-100, 100);
  c.param_double("workspace_min_z_m", 0.3, "m", "").range(-100, 100);
  c.param_double("workspace_max_z_m", 1.6, "m", "").range(-100, 100);
  c.param_double("table_z_m", 0.0, "m", "the table's top in the base frame").range(-100, 100);
  c.param_double("opening_m", 0.06, "m", "finger opening before closing").range(0.005, 0.5);
  c.param_double("finger_length_m", 0.05, "m", "").range(0.005, 0.5);
  c.param_double("finger_width_m", 0.02, "m", "").range(0.001, 0.5);
  c.param_double("finger_thickness_m", 0.01, "m", "").range(0.001, 0.5);
  c.param_double("palm_depth_m", 0.03, "m", "the palm behind the fingers").range(0.001, 0.5);
  c.param_double("approach_m", 0.10, "m", "the pre-grasp point's distance back along the approach").range(0, 1);
  c.param_double("clearance_radius_m", 0.05, "m", "cloth within this of the grasp point is what is grasped, "
                 "not an obstacle").range(0, 1);
  c.param_double("voxel_m", 0.01, "m", "the cloth's occupancy cubes").range(0.001, 0.2);
  c.param_int("min_points", 3, "points", "points that make a cube occupied").range(1, 100000);
  c.param_double("min_confidence", 0.5, "", "stereo points less sure than this are not obstacles").range(0, 1);
  c.param_int("max_iterations", 100, "", "GJK iterations at most per test").range(1, 10000);
  c.param_string("arm", "right", "", "the arm the grasps are for");
  return c;
}

Status GraspFilter::open(const Params& p) {
  constexpr double deg = M_PI / 180;
  camera_ = CameraPose::from_body({p.get_double("camera_x_m"), p.get_double("camera_y_m"), p.get_double("camera_z_m")},
                                  p.get_double("camera_roll_deg") * deg, p.get_double("camera_pitch_deg") * deg,
                                  p.get_double("camera_yaw_deg") * deg);
  workspace_min_ = {p.get_double("workspace_min_x_m"), p.get_double("workspace_min_y_m"),
                    p.get_double("workspace_min_z_m")};
  workspace_max_ = {p.get_double("workspace_max_x_m"), p.get_double("workspace_max_y_m"),
                    p.get_double("workspace_max_z_m")};
  for (int i = 0; i < 3; ++i)
    if (workspace_min_[i] >= workspace_max_[i])
      return Status::error(std::string("grasp.filter: workspace_min_") + "xyz"[i] + "_m must be below workspace_max_" +
                           "xyz"[i] + "_m");
  table_z_m_ = p.get_double("table_z_m");
  gripper_.opening_m = p.get_double("opening_m");
  gripper_.finger_length_m = p.get_double("finger_length_m");
  gripper_.finger_width_m = p.get_double("finger_width_m");
  gripper_.finger_thickness_m = p.get_double("finger_thickness_m");
  gripper_.palm_depth_m = p.get_double("palm_depth_m");
  gripper_.approach_m = p.get_double("approach_m");
  clearance_radius_m_ = p.get_double("clearance_radius_m");
  voxel_m_ = p.get_double("voxel_m");
  min_points_ = static_cast<int>(p.get_int("min_points"));
  min_confidence_ = p.get_double("min_confidence");
  max_iterations_ = static_cast<int>(p.get_int("max_iterations"));
  arm_ = p.get_string("arm");
  return Status::ok();
}

std::string GraspFilter::check(const GraspCandidate& g, const PointCloud* cloud, const Foreground* fg,
                               const StereoRig* rig) const {
  const cv::Vec3d pre = g.base_position - gripper_.approach_m * g.base_approach;
  for (const auto& [what, p] : {std::pair{"grasp", g.base_position}, std::pair{"pre-grasp", pre}})
    for (int i = 0; i < 3; ++i)
      if (!(p[i] >= workspace_min_[i] && p[i] <= workspace_max_[i]))
        return std::string("workspace: the ") + what + " point's " + "xyz"[i] +
               fmt(" = %.3f m is outside %.3f to %.3f", p[i], workspace_min_[i], workspace_max_[i]);
  Box table;
  table.half = {50, 50, 0.5};
  table.center = {0, 0, table_z_m_ - 0.5};
  for (const Box& b : gripper_.boxes(g.base_position, g.base_approach, g.base_closing))
    if (intersects(b, table, max_iterations_)) return fmt("table: the gripper reaches below the table's top (z = %.3f m)", table_z_m_);
  if (cloud) return check_cloth(g, *cloud, fg, rig);
  return "";
}

std::string GraspFilter::check_cloth(const GraspCandidate& g, const PointCloud& cloud, const Foreground* fg,
                                     const StereoRig* rig) const {
  // In the camera frame: the point cloud's own.
  const std::vector<Box> boxes = gripper_.boxes(g.position, g.approach, g.closing);
  double reach = 0;
  for (const Box& b : boxes) reach = std::max(reach, cv::norm(b.center - g.position) + b.bounding_radius());
  cv::Rect roi(0, 0, cloud.xyz.cols, cloud.xyz.rows);
  if (rig && g.position[2] > reach) {
    // The image region that can see the reach sphere: the sphere's projection, grown generously.
    const cv::Point2f c = rig->project(g.position);
    const int r = static_cast<int>(std::ceil(rig->focal_px * reach / (g.position[2] - reach)));
    roi &= cv::Rect(static_cast<int>(c.x) - r, static_cast<int>(c.y) - r, 2 * r + 1, 2 * r + 1);
  }
  struct KeyHash {
    size_t operator()(const cv::Vec3i& k) const {
      return (static_cast<size_t>(k[0]) * 73856093u) ^ (static_cast<size_t>(k[1]) * 19349663u) ^
             (static_cast<size_t>(k[2]) * 83492791u);
    }
  };
  std::unordered_map<cv::Vec3i, int, KeyHash> counts;
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    const auto* row = cloud.xyz.ptr<cv::Vec3f>(y);
    const float* sure = cloud.confidence.empty() ? nullptr : cloud.confidence.ptr<float>(y);
    const uint8_t* cloth = fg && fg->mask.size() == cloud.xyz.size() ? fg->mask.ptr<uint8_t>(y) : nullptr;
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
      const cv::Vec3d p = row[x];
      if (!std::isfinite(p[2]) || (sure && sure[x] < min_confidence_) || (cloth && !cloth[x])) continue;
      const double d = cv::norm(p - g.position);
      if (d > reach || d < clearance_radius_m_) continue;
      ++counts[cv::Vec3i(static_cast<int>(std::floor(p[0] / voxel_m_)), static_cast<int>(std::floor(p[1] / voxel_m_)),
                         static_cast<int>(std::floor(p[2] / voxel_m_)))];
    }
  }
  for (const auto& [key, n] : counts) {
    if (n < min_points_) continue;
    Box cube;
    cube.half = {voxel_m_ / 2, voxel_m_ / 2, voxel_m_ / 2};
    cube.center = (cv::Vec3d(key) + cv::Vec3d(0.5, 0.5, 0.5)) * voxel_m_;
    for (size_t b = 0; b < boxes.size(); ++b)
      if (intersects(boxes[b], cube, max_iterations_))
        return std::string("cloth: the ") + (b < 2 ? "finger" : "palm") +
               fmt(" meets the cloth at (%.3f, %.3f, %.3f) m, camera frame", cube.center[0], cube.center[1],
                   cube.center[2]);
  }
  return "";
}

Status GraspFilter::process(FrameContext& frame) {
  GraspCandidates grasps = frame.in<GraspCandidates>("grasps");
  const PointCloud* cloud = frame.in_optional<PointCloud>("points");
  const StereoRig* rig = frame.in_optional<StereoRig>("rig");
  const Foreground* fg = frame.in_optional<Foreground>("foreground");
  for (GraspCandidate& g : grasps) {
    g.opening_m = gripper_.opening_m;
    g.arm = arm_;
    g.base_position = camera_.point(g.position);
    g.base_approach = camera_.direction(g.approach);
    g.base_closing = camera_.direction(g.closing);
    g.rejected_because = check(g, cloud, fg, rig);
    g.checked = true;
    g.feasible = g.rejected_because.empty();
  }
  std::stable_sort(grasps.begin(), grasps.end(), [](const auto& a, const auto& b) {
    return a.feasible != b.feasible ? a.feasible : a.score > b.score;
  });
  frame.out("grasps", std::move(grasps));
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::GraspFilter)
