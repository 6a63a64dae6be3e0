#include "sim/scene.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

namespace graspflow::sim {

namespace {
const cv::Vec3b kBackground(40, 170, 40);  // BGR: the solid green of source 000's backdrop
const cv::Vec3b kGripper(70, 70, 70);
}  // namespace

cv::Mat towel_texture(const TowelSpec& towel, double texels_per_m, uint64_t seed) {
  const int cols = std::max(8, static_cast<int>(std::ceil(towel.width_m * texels_per_m)) + 2);
  const int rows = std::max(8, static_cast<int>(std::ceil(towel.length_m * texels_per_m)) + 2);
  const double band = 0.04 * texels_per_m;  // stripes and checks 4 cm wide
  cv::Mat texture(rows, cols, CV_8UC3);
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> weave(-35, 35);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) {
      bool b = false;
      if (towel.pattern == Pattern::Stripes) b = static_cast<int>(y / band) % 2 == 1;
      if (towel.pattern == Pattern::Checks) b = (static_cast<int>(x / band) + static_cast<int>(y / band)) % 2 == 1;
      const cv::Vec3b base = b ? towel.colour_b : towel.colour_a;
      const int j = weave(rng);
      for (int c = 0; c < 3; ++c) texture.at<cv::Vec3b>(y, x)[c] = cv::saturate_cast<uchar>(base[c] + j);
    }
  cv::GaussianBlur(texture, texture, cv::Size(0, 0), 0.8);
  return texture;
}

bool against_background(const Rendering& seen, const Camera& camera, const cv::Vec3d& corner,
                        const AgainstBackground& rule) {
  if (corner[2] <= 0) return false;
  const cv::Point2d p = camera.project(corner);
  const int x = static_cast<int>(std::lround(p.x)), y = static_cast<int>(std::lround(p.y));
  if (x < 0 || y < 0 || x >= seen.depth.cols || y >= seen.depth.rows) return false;
  // Hidden: every covered pixel next to the tip is much nearer than the tip.
  bool hidden = true;
  for (int dy = -1; dy <= 1 && hidden; ++dy)
    for (int dx = -1; dx <= 1 && hidden; ++dx) {
      const int xx = std::clamp(x + dx, 0, seen.depth.cols - 1), yy = std::clamp(y + dy, 0, seen.depth.rows - 1);
      const float d = seen.depth.at<float>(yy, xx);
      if (d == 0 || d >= corner[2] - rule.occlusion_m) hidden = false;
    }
  if (hidden) return false;
  const double radius = rule.radius_px * std::hypot(seen.depth.cols, seen.depth.rows) / std::hypot(1632.0, 1224.0);
  const int r = std::max(1, static_cast<int>(std::ceil(radius)));
  int inside = 0, background = 0;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      if (dx * dx + dy * dy > radius * radius) continue;
      const int xx = x + dx, yy = y + dy;
      ++inside;
      // Outside the image counts as not background: a corner cut by the frame is not seen whole.
      if (xx >= 0 && yy >= 0 && xx < seen.surface.cols && yy < seen.surface.rows && seen.surface.at<uchar>(yy, xx) == 0)
        ++background;
    }
  return background >= rule.fraction * inside;
}

Scene::Scene(const SceneSpec& spec) : spec_(spec), cloth_(spec.towel, spec.grip, spec.sim, spec.seed) {
  left_.size = spec.rig.size;
  left_.focal_px = spec.rig.focal_px;
  left_.cx = spec.rig.size.width / 2.0;
  left_.cy = spec.rig.size.height / 2.0;
  right_ = left_;
  right_.eye_x = spec.rig.baseline_m;
  texture_ = towel_texture(spec.towel, texels_per_m_, spec.seed * 7919 + 3);
  noise_ = SensorNoise(spec.rig.size, spec.noise, spec.seed * 104729 + 11);
}

void Scene::settle() { cloth_.drop(); }

void Scene::turn(double degrees) { cloth_.turn(degrees); }

Pose Scene::pose() const { return Pose{cloth_.mesh(), cloth_.rotation_deg()}; }

std::vector<cv::Vec3d> Scene::grip_points(const Pose& pose) const {
  std::vector<cv::Vec3d> grips;
  if (spec_.grip.kind == GripKind::TwoCorners) {
    for (int k : held_corners(spec_.grip))
      grips.push_back(pose.mesh.positions[static_cast<size_t>(pose.mesh.corner_nodes[k])]);
  } else {
    grips.push_back(spec_.grip.position);
  }
  return grips;
}

std::vector<Surface> Scene::surfaces(const Pose& pose, std::vector<cv::Vec3d>& gripper_positions,
                                     std::vector<cv::Vec3i>& gripper_triangles) const {
  const ClothMesh& mesh = pose.mesh;
  std::vector<Surface> out(1);
  out[0].positions = &mesh.positions;
  out[0].triangles = &mesh.triangles;
  out[0].uv = &mesh.uv;
  out[0].texture = &texture_;
  out[0].texels_per_m = texels_per_m_;
  if (!spec_.gripper) return out;
  // Fingers around each held place and a wrist rising out of the top of the image.
  const std::vector<cv::Vec3d> grips = grip_points(pose);
  const double yaw = pose.rotation_deg;
  for (const cv::Vec3d& g : grips) {
    append_box(g + cv::Vec3d(0, -0.015, 0), {0.02, 0.03, 0.012}, yaw, gripper_positions, gripper_triangles);
    append_box(g + cv::Vec3d(0, -0.045 - 0.5, 0), {0.0125, 0.5, 0.0125}, yaw, gripper_positions, gripper_triangles);
  }
  Surface gripper;
  gripper.positions = &gripper_positions;
  gripper.triangles = &gripper_triangles;
  gripper.colour = kGripper;
  out.push_back(gripper);
  return out;
}

cv::Mat Scene::finish(const cv::Mat& rendered, uint64_t noise_seed) const {
  cv::Mat image;
  if (spec_.blur_px > 0)
    cv::GaussianBlur(rendered, image, cv::Size(0, 0), spec_.blur_px);
  else
    image = rendered.clone();
  noise_.add(image, noise_seed);
  return image;
}

View Scene::render_view(const Pose& pose, int index) const {
  const ClothMesh& mesh = pose.mesh;
  std::vector<cv::Vec3d> gripper_positions;
  std::vector<cv::Vec3i> gripper_triangles;
  const std::vector<Surface> scene = surfaces(pose, gripper_positions, gripper_triangles);
  const Lighting light;
  const Rendering left = render(scene, left_, light, kBackground, spec_.truth_maps);
  const Rendering right = render(scene, right_, light, kBackground);
  View view;
  const uint64_t base = spec_.seed * 1000003ull + static_cast<uint64_t>(index) * 2;
  view.left = finish(left.bgr, base);
  view.right = finish(right.bgr, base + 1);
  view.truth.rotation_deg = pose.rotation_deg;
  view.truth.depth = left.depth;
  if (spec_.truth_maps) {
    view.truth.hem_m = cv::Mat(left.uv.size(), CV_32F, cv::Scalar(-1));
    view.truth.cloth_uv = cv::Mat(left.uv.size(), CV_32FC2, cv::Scalar::all(std::nanf("")));
  }
  for (int y = 0; y < view.truth.hem_m.rows; ++y) {  // none without truth_maps
    const auto* uv = left.uv.ptr<cv::Vec2f>(y);
    const uchar* id = left.surface.ptr<uchar>(y);
    float* hem = view.truth.hem_m.ptr<float>(y);
    auto* cloth = view.truth.cloth_uv.ptr<cv::Vec2f>(y);
    for (int x = 0; x < left.uv.cols; ++x) {
      if (id[x] != 1 || !std::isfinite(uv[x][0])) continue;  // surface 0 is the towel
      cloth[x] = uv[x];
      hem[x] = std::max(0.0f, std::min({uv[x][0], static_cast<float>(spec_.towel.width_m) - uv[x][0], uv[x][1],
                                        static_cast<float>(spec_.towel.length_m) - uv[x][1]}));
    }
  }
  const std::vector<int> held = held_corners(spec_.grip);
  for (int k = 0; k < 4; ++k) {
    CornerTruth& c = view.truth.corners[static_cast<size_t>(k)];
    c.position = mesh.positions[static_cast<size_t>(mesh.corner_nodes[static_cast<size_t>(k)])];
    c.left = left_.project(c.position);
    c.right = right_.project(c.position);
    c.held = std::find(held.begin(), held.end(), k) != held.end();
    c.in_image = c.left.x >= 0 && c.left.y >= 0 && c.left.x < left_.size.width && c.left.y < left_.size.height;
    c.against_background = !c.held && against_background(left, left_, c.position);
  }
  for (const cv::Vec3d& g : grip_points(pose)) view.grips_left.push_back(left_.project(g));
  return view;
}

cv::Mat Scene::flow_truth(const Pose& current, const ViewTruth& current_truth, const Pose& previous,
                          const ViewTruth& previous_truth) const {
  // The renderer interpolates a per-node attribute perspective-correctly, which is exact for
  // anything linear over a triangle: render the current pose carrying each node's previous
  // position (x, y in one pass, z in another) and every pixel gets its cloth point's position
  // in the previous view.
  std::vector<cv::Vec3d> gripper_positions;
  std::vector<cv::Vec3i> gripper_triangles;
  std::vector<Surface> scene = surfaces(current, gripper_positions, gripper_triangles);
  const size_t nodes = previous.mesh.positions.size();
  std::vector<cv::Vec2d> xy(nodes), z(nodes);
  for (size_t i = 0; i < nodes; ++i) {
    const cv::Vec3d& p = previous.mesh.positions[i];
    xy[i] = {p[0], p[1]};
    z[i] = {p[2], 0};
  }
  scene[0].texture = nullptr;
  scene[0].uv = &xy;
  const Rendering seen_xy = render(scene, left_, Lighting{}, kBackground, true);
  scene[0].uv = &z;
  const Rendering seen_z = render(scene, left_, Lighting{}, kBackground, true);

  // A cloth point was seen in the previous view where the previous view shows that same point:
  // its towel coordinates there agree within a few pixels' footprint on the cloth (z / f a
  // pixel, seen square on). A point hidden behind another layer shows another place.
  constexpr double kSameClothPixels = 4;
  const cv::Mat& before = previous_truth.cloth_uv;
  cv::Mat flow(left_.size, CV_32FC2, cv::Scalar::all(std::nanf("")));
  for (int y = 0; y < flow.rows; ++y) {
    const auto* p = seen_xy.uv.ptr<cv::Vec2f>(y);
    const auto* pz = seen_z.uv.ptr<cv::Vec2f>(y);
    const uchar* id = seen_xy.surface.ptr<uchar>(y);
    const auto* uv = current_truth.cloth_uv.ptr<cv::Vec2f>(y);
    auto* f = flow.ptr<cv::Vec2f>(y);
    for (int x = 0; x < flow.cols; ++x) {
      if (id[x] != 1 || !std::isfinite(p[x][0]) || !(pz[x][0] > 0)) continue;
      const cv::Point2d q = left_.project(cv::Vec3d(p[x][0], p[x][1], pz[x][0]));
      const int qx = static_cast<int>(std::lround(q.x)), qy = static_cast<int>(std::lround(q.y));
      if (qx < 0 || qy < 0 || qx >= before.cols || qy >= before.rows) continue;
      const cv::Vec2f there = before.at<cv::Vec2f>(qy, qx);
      const double footprint_m = pz[x][0] / left_.focal_px;
      if (!(cv::norm(there - uv[x]) <= kSameClothPixels * footprint_m)) continue;  // NaN there: not the towel
      f[x] = cv::Vec2f(static_cast<float>(q.x - x), static_cast<float>(q.y - y));
    }
  }
  return flow;
}

}  // namespace graspflow::sim
