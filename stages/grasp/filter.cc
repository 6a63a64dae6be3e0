#include "stages/grasp/filter.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_map>

#include "engine/registry.h"

namespace graspflow::vision {

namespace {

std::string fmt(const char* format, double a, double b = 0, double c = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

}  // namespace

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
  c.settings<Settings>();
  return c;
}

void GraspFilter::Settings::declare(SettingList<Settings>& s) {
  s.include(&Settings::camera);
  s.add(&Settings::workspace_min_x_m, "workspace_min_x_m", "m", "the arm's workspace box in its base frame").range(-100, 100);
  s.add(&Settings::workspace_max_x_m, "workspace_max_x_m", "m", "").range(-100, 100);
  s.add(&Settings::workspace_min_y_m, "workspace_min_y_m", "m", "").range(-100, 100);
  s.add(&Settings::workspace_max_y_m, "workspace_max_y_m", "m", "").range(-100, 100);
  s.add(&Settings::workspace_min_z_m, "workspace_min_z_m", "m", "").range(-100, 100);
  s.add(&Settings::workspace_max_z_m, "workspace_max_z_m", "m", "").range(-100, 100);
  s.add(&Settings::table_z_m, "table_z_m", "m", "the table's top in the base frame").range(-100, 100);
  s.include(&Settings::gripper);
  s.add(&Settings::clearance_radius_m, "clearance_radius_m", "m", "cloth within this of the grasp point is what is grasped, "
                 "not an obstacle").range(0, 1);
  s.add(&Settings::voxel_m, "voxel_m", "m", "the cloth's occupancy cubes").range(0.001, 0.2);
  s.add(&Settings::min_points, "min_points", "points", "points that make a cube occupied").range(1, 100000);
  s.add(&Settings::min_confidence, "min_confidence", "", "stereo points less sure than this are not obstacles").range(0, 1);
  s.add(&Settings::max_iterations, "max_iterations", "", "GJK iterations at most per test").range(1, 10000);
  s.add(&Settings::arm, "arm", "", "the arm the grasps are for");
  s.rule([](const Settings& w) {
    const double min[3] = {w.workspace_min_x_m, w.workspace_min_y_m, w.workspace_min_z_m};
    const double max[3] = {w.workspace_max_x_m, w.workspace_max_y_m, w.workspace_max_z_m};
    for (int i = 0; i < 3; ++i)
      if (min[i] >= max[i])
        return Status::error(std::string("workspace_min_") + "xyz"[i] + "_m must be below workspace_max_" + "xyz"[i] +
                             "_m");
    return Status::ok();
  });
}

void GripperShape::declare(SettingList<GripperShape>& s) {
  s.add(&GripperShape::opening_m, "opening_m", "m", "finger opening before closing").range(0.005, 0.5);
  s.add(&GripperShape::finger_length_m, "finger_length_m", "m", "").range(0.005, 0.5);
  s.add(&GripperShape::finger_width_m, "finger_width_m", "m", "").range(0.001, 0.5);
  s.add(&GripperShape::finger_thickness_m, "finger_thickness_m", "m", "").range(0.001, 0.5);
  s.add(&GripperShape::palm_depth_m, "palm_depth_m", "m", "the palm behind the fingers").range(0.001, 0.5);
  s.add(&GripperShape::approach_m, "approach_m", "m", "the pre-grasp point's distance back along the approach")
      .range(0, 1);
}

Status GraspFilter::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  camera_ = settings_.camera.pose();
  workspace_min_ = {settings_.workspace_min_x_m, settings_.workspace_min_y_m,
                    settings_.workspace_min_z_m};
  workspace_max_ = {settings_.workspace_max_x_m, settings_.workspace_max_y_m,
                    settings_.workspace_max_z_m};
  return Status::ok();
}

Status GraspFilter::check(const GraspCandidate& g, const PointCloud* cloud, const Foreground* fg,
                          const StereoRig* rig) const {
  const cv::Vec3d pre = g.base_position - settings_.gripper.approach_m * g.base_approach;
  for (const auto& [what, p] : {std::pair{"grasp", g.base_position}, std::pair{"pre-grasp", pre}})
    for (int i = 0; i < 3; ++i)
      if (!(p[i] >= workspace_min_[i] && p[i] <= workspace_max_[i]))
        return Status::error(std::string("workspace: the ") + what + " point's " + "xyz"[i] +
                             fmt(" = %.3f m is outside %.3f to %.3f", p[i], workspace_min_[i], workspace_max_[i]));
  Box table;
  table.half = {50, 50, 0.5};
  table.center = {0, 0, settings_.table_z_m - 0.5};
  for (const Box& b : settings_.gripper.boxes(g.base_position, g.base_approach, g.base_closing))
    if (intersects(b, table, settings_.max_iterations))
      return Status::error(fmt("table: the gripper reaches below the table's top (z = %.3f m)", settings_.table_z_m));
  if (cloud) return check_cloth(g, *cloud, fg, rig);
  return Status::ok();
}

Status GraspFilter::check_cloth(const GraspCandidate& g, const PointCloud& cloud, const Foreground* fg,
                                const StereoRig* rig) const {
  // In the camera frame: the point cloud's own.
  const std::vector<Box> boxes = settings_.gripper.boxes(g.position, g.approach, g.closing);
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
      if (!std::isfinite(p[2]) || (sure && sure[x] < settings_.min_confidence) || (cloth && !cloth[x])) continue;
      const double d = cv::norm(p - g.position);
      if (d > reach || d < settings_.clearance_radius_m) continue;
      ++counts[cv::Vec3i(static_cast<int>(std::floor(p[0] / settings_.voxel_m)), static_cast<int>(std::floor(p[1] / settings_.voxel_m)),
                         static_cast<int>(std::floor(p[2] / settings_.voxel_m)))];
    }
  }
  for (const auto& [key, n] : counts) {
    if (n < settings_.min_points) continue;
    Box cube;
    cube.half = {settings_.voxel_m / 2, settings_.voxel_m / 2, settings_.voxel_m / 2};
    cube.center = (cv::Vec3d(key) + cv::Vec3d(0.5, 0.5, 0.5)) * settings_.voxel_m;
    for (size_t b = 0; b < boxes.size(); ++b)
      if (intersects(boxes[b], cube, settings_.max_iterations))
        return Status::error(std::string("cloth: the ") + (b < 2 ? "finger" : "palm") +
                             fmt(" meets the cloth at (%.3f, %.3f, %.3f) m, camera frame", cube.center[0],
                                 cube.center[1], cube.center[2]));
  }
  return Status::ok();
}

Status GraspFilter::process(FrameContext& frame) {
  GraspCandidates grasps = frame.in<GraspCandidates>("grasps");
  const PointCloud* cloud = frame.in_optional<PointCloud>("points");
  const StereoRig* rig = frame.in_optional<StereoRig>("rig");
  const Foreground* fg = frame.in_optional<Foreground>("foreground");
  for (GraspCandidate& g : grasps) {
    g.opening_m = settings_.gripper.opening_m;
    g.arm = settings_.arm;
    g.base_position = camera_.point(g.position);
    g.base_approach = camera_.direction(g.approach);
    g.base_closing = camera_.direction(g.closing);
    const Status verdict = check(g, cloud, fg, rig);
    g.rejected_because = verdict.message();
    g.checked = true;
    g.feasible = verdict.is_ok();
  }
  std::stable_sort(grasps.begin(), grasps.end(), [](const auto& a, const auto& b) {
    return a.feasible != b.feasible ? a.feasible : a.score > b.score;
  });
  frame.out("grasps", std::move(grasps));
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::GraspFilter)
