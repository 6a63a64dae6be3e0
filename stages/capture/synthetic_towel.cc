#include "stages/capture/synthetic_towel.h"

#include <map>
#include <memory>
#include <mutex>

#include "engine/registry.h"
#include "sim/catalogue.h"
#include "stages/opencv_threads.h"
#include "sim/depth_sensor.h"
#include "stages/payload/depth.h"
#include "stages/payload/truth.h"

namespace graspflow::vision {

Contract SyntheticTowelSource::contract() {
  Contract c("capture.synthetic_towel",
             "A towel simulated as cloth, held by a gripper and turned in front of a stereo pair and a green background");
  c.implements("source 000, section IV (16 views of 12 degrees, settling after each) and section V (ground truth)");
  c.output<Image>("left", "the left image, rectified");
  c.output<Image>("right", "the right image, rectified");
  c.output<StereoRig>("rig", "the rectified stereo geometry");
  c.output<FrameInfo>("info", "the view's index, rotation and where the gripper holds the towel");
  c.output<TowelTruth>("truth", "corners in 3-D and both images, held and visible labels, depth, lowest point");
  c.output<DepthImage>("depth", "with depth_camera: a Kinect-like depth image registered to the left camera");
  c.settings<Settings>();
  return c;
}

void SyntheticTowelSource::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::views, "views", "frames", "views taken").range(1, 1000);
  s.add(&Settings::step_deg, "step_deg", "deg", "rotation of the grip between views").range(-90, 90);
  s.add(&Settings::width, "width", "px", "image width").range(64, 8192);
  s.add(&Settings::height, "height", "px", "image height").range(64, 8192);
  s.add(&Settings::focal_px, "focal_px", "px", "focal length at 1632 px width (scaled with width)").range(1, 1e5);
  s.add(&Settings::baseline_m, "baseline_m", "m", "distance between the cameras").range(0.001, 10);
  s.add(&Settings::towel_width_m, "towel_width_m", "m", "the towel's width (source 000: 0.32 to 0.48)").range(0.05, 3);
  s.add(&Settings::towel_length_m, "towel_length_m", "m", "the towel's length (source 000: 0.32 to 0.78)").range(0.05, 3);
  s.add(&Settings::mass_kg, "mass_kg", "kg", "the towel's mass").range(0.001, 20);
  s.add(&Settings::stretch, "stretch", "", "stretch stiffness of the cloth, Bullet's kLST").range(0.01, 1);
  s.add(&Settings::bending_length_m, "bending_length_m", "m", "how stiffly the cloth bends: its bending length in Peirce's "
                 "cantilever test (2 to 4 cm for medium to heavy woven cloth)").range(0.001, 0.5);
  s.add(&Settings::hem, "hem", "", "bending stiffness of the sewn hems along the edges; 0: no hem").range(0.0, 1);
  s.add(&Settings::pattern, "pattern", "", "the towel's pattern").one_of({"plain", "stripes", "checks"});
  s.add(&Settings::colour_a, "colour_a", "", "its first colour (see docs/stages.md for the names)");
  s.add(&Settings::colour_b, "colour_b", "", "its second colour");
  s.add(&Settings::grip, "grip", "", "how it is held: point (before the first corner grasp), corner "
                 "(before the second), two_corners").one_of({"point", "corner", "two_corners"});
  s.add(&Settings::corner, "corner", "", "the held corner (corner, two_corners: with the next one)").range(0, 3);
  s.add(&Settings::grip_u_m, "grip_u_m", "m", "grip point across the towel (point); -1 for a random one").range(-1, 3);
  s.add(&Settings::grip_v_m, "grip_v_m", "m", "grip point along the towel (point); -1 for a random one").range(-1, 3);
  s.add(&Settings::distance_m, "distance_m", "m", "depth of the grip").range(0.2, 20);
  s.add(&Settings::grip_y_m, "grip_y_m", "m", "height of the grip (y points down)").range(-10, 10);
  s.add(&Settings::resolution, "resolution", "nodes", "cloth nodes along the towel's longer side").range(4, 200);
  s.add(&Settings::drop_s, "drop_s", "s", "simulated settling time after the drop").range(0, 60);
  s.add(&Settings::turn_s, "turn_s", "s", "simulated time a turn takes").range(0.01, 60);
  s.add(&Settings::settle_s, "settle_s", "s", "simulated settling time after each turn").range(0, 60);
  s.add(&Settings::thickness, "thickness", "node spacings", "self-collision distance; 0 lets the cloth pass through itself")
      .range(0, 2);
  s.add(&Settings::noise, "noise", "grey levels", "standard deviation of the sensor noise").range(0, 100);
  s.add(&Settings::gripper, "gripper", "", "draw the gripper's fingers and wrist");
  s.add(&Settings::seed, "seed", "", "seed of the drop, the texture and the noise").at_least(0);
  s.add(&Settings::rate, "rate", "frames/s", "pace of the views, as a camera's; 0 for as fast as admitted").range(0, 1000);
  s.add(&Settings::depth_camera, "depth_camera", "",
        "also give a Kinect-like depth image registered to the left camera (sim/depth_sensor.h)");
}

Result<sim::SceneSpec> SyntheticTowelSource::scene_spec(const Settings& settings) {
  sim::SceneSpec spec;
  spec.rig.size = cv::Size(static_cast<int>(settings.width), static_cast<int>(settings.height));
  spec.rig.focal_px = settings.focal_px * spec.rig.size.width / 1632.0;
  spec.rig.baseline_m = settings.baseline_m;
  sim::TowelSpec& t = spec.towel;
  t.width_m = settings.towel_width_m;
  t.length_m = settings.towel_length_m;
  t.mass_kg = settings.mass_kg;
  t.stretch = settings.stretch;
  t.bending_length_m = settings.bending_length_m;
  t.hem = settings.hem;
  t.resolution = static_cast<int>(settings.resolution);
  sim::parse_pattern(settings.pattern, t.pattern);
  for (auto [key, name, colour] : {std::tuple{"colour_a", &settings.colour_a, &t.colour_a},
                                    std::tuple{"colour_b", &settings.colour_b, &t.colour_b}}) {
    if (!sim::find_colour(*name, *colour)) {
      std::string names;
      for (const auto& c : sim::towel_colours()) names += (names.empty() ? "" : ", ") + c.name;
      return Status::error(std::string("parameter '") + key + "': unknown colour '" + *name + "' (one of: " + names +
                           ")");
    }
  }
  spec.seed = static_cast<uint64_t>(settings.seed);
  sim::GripKind kind;
  sim::parse_grip(settings.grip, kind);
  spec.grip = sim::random_grip(kind, t, spec.seed);
  spec.grip.corner = static_cast<int>(settings.corner);
  const double u = settings.grip_u_m, v = settings.grip_v_m;
  if (u >= 0) spec.grip.point_uv.x = u;
  if (v >= 0) spec.grip.point_uv.y = v;
  if (kind == sim::GripKind::Point &&
      (spec.grip.point_uv.x > t.width_m || spec.grip.point_uv.y > t.length_m))
    return Status::error("the grip point (" + std::to_string(spec.grip.point_uv.x) + ", " +
                         std::to_string(spec.grip.point_uv.y) + ") m is off the towel");
  spec.grip.position = cv::Vec3d(0, settings.grip_y_m, settings.distance_m);
  spec.sim.drop_s = settings.drop_s;
  spec.sim.turn_s = settings.turn_s;
  spec.sim.settle_s = settings.settle_s;
  spec.sim.thickness = settings.thickness;
  spec.noise = settings.noise;
  spec.gripper = settings.gripper;
  return spec;
}

StereoRig rig_of(const sim::Scene& scene) {
  StereoRig rig;
  const sim::Camera& left = scene.left_camera();
  rig.size = left.size;
  rig.focal_px = left.focal_px;
  rig.cx = left.cx;
  rig.cy = left.cy;
  rig.baseline_m = scene.right_camera().eye_x - left.eye_x;
  rig.set_q_from_geometry();
  return rig;
}

TowelTruth truth_of(const sim::View& view, const sim::Pose& pose) {
  TowelTruth truth;
  // The lowest node: furthest along the camera's y, which points down (the cameras look level).
  for (const cv::Vec3d& p : pose.mesh.positions)
    if (!truth.has_lowest || p[1] > truth.lowest_point[1]) {
      truth.lowest_point = p;
      truth.has_lowest = true;
    }
  for (const cv::Vec3d& p : pose.mesh.positions)
    if (p[1] >= truth.lowest_point[1] - 0.01) truth.lowest_points.push_back(p);
  truth.rotation_deg = view.truth.rotation_deg;
  truth.depth = view.truth.depth;
  for (const sim::CornerTruth& c : view.truth.corners) {
    truth.corners_3d.push_back(c.position);
    truth.corners_left.emplace_back(static_cast<float>(c.left.x), static_cast<float>(c.left.y));
    truth.corners_right.emplace_back(static_cast<float>(c.right.x), static_cast<float>(c.right.y));
    truth.visible.push_back(c.against_background);
    truth.held.push_back(c.held);
  }
  return truth;
}

namespace {

/// The simulated sequences of this process, by every parameter that shapes them: a benchmark
/// or a test that runs the same graph again renders the same poses without simulating the
/// cloth again (the simulation is deterministic, so this changes no pixel). A few at most.
std::shared_ptr<const std::vector<sim::Pose>> simulated_poses(const Params& p, const SyntheticTowelSource::Settings& settings,
                                                              sim::Scene& scene) {
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const std::vector<sim::Pose>>> cache;
  std::string key;
  for (const auto& [name, value] : p.values())
    if (name != "rate" && name != "depth_camera") key += name + "=" + format_param(value) + ";";
  {
    std::lock_guard lock(mutex);
    if (auto it = cache.find(key); it != cache.end()) return it->second;
  }
  const int views = static_cast<int>(settings.views);
  const double step = settings.step_deg;
  auto poses = std::make_shared<std::vector<sim::Pose>>();
  scene.settle();
  for (int k = 0; k < views; ++k) {
    if (k > 0) scene.turn(step);
    poses->push_back(scene.pose());
  }
  std::lock_guard lock(mutex);
  if (cache.size() >= 4) cache.clear();
  cache[key] = poses;
  return poses;
}

}  // namespace

Status SyntheticTowelSource::open(const Params& p) {
  const auto settings = read_settings<Settings>(p);
  use_engine_threads_only();
  auto spec = scene_spec(settings);
  if (!spec) return spec.status();
  pacer_ = SourcePacer(settings.rate);
  scene_ = std::make_unique<sim::Scene>(*spec);
  rig_ = rig_of(*scene_);
  poses_ = simulated_poses(p, settings, *scene_);
  depth_camera_ = settings.depth_camera;
  seed_ = static_cast<uint64_t>(settings.seed);
  produced_ = 0;
  return Status::ok();
}

Status SyntheticTowelSource::process(FrameContext& frame) {
  if (produced_ >= static_cast<int>(poses_->size()) || !pacer_.wait(frame)) {
    frame.end_of_stream();
    return Status::ok();
  }
  const int k = produced_++;
  sim::View view = scene_->render_view((*poses_)[static_cast<size_t>(k)], k);
  frame.out("left", Image{view.left, ""});
  frame.out("right", Image{view.right, ""});
  frame.out("rig", rig_);
  FrameInfo info;
  info.index = k;
  info.rotation_deg = view.truth.rotation_deg;
  info.has_rotation = true;
  for (const cv::Point2d& g : view.grips_left) info.grips.emplace_back(g);
  frame.out("info", info);
  frame.out("truth", truth_of(view, (*poses_)[static_cast<size_t>(k)]));
  if (depth_camera_) {
    DepthImage depth;
    depth.metres = sim::DepthSensorModel{}.measure(view.truth.depth, seed_ * 1000003 + static_cast<uint64_t>(k));
    depth.fx = depth.fy = rig_.focal_px;
    depth.cx = rig_.cx;
    depth.cy = rig_.cy;
    frame.out("depth", std::move(depth));
  }
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::SyntheticTowelSource)
