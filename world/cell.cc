#include "world/cell.h"

#include <algorithm>
#include <limits>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "sim/frames.h"
#include "sim/scene.h"

namespace graspflow::world {

namespace {

constexpr double kPi = 3.14159265358979323846;
const cv::Vec3b kGripperColour(70, 70, 70);

// A camera's optical frame (x right, y down, z forward) in the cell: cell = R optical + t.
struct Optical {
  cv::Matx33d rotation;
  cv::Vec3d position;
  cv::Vec3d from_cell(const cv::Vec3d& p) const { return rotation.t() * (p - position); }
};

Optical optical_frame(const CameraSpec& c) {
  const double d = kPi / 180;
  return {sim::rpy_matrix(c.roll_deg * d, c.pitch_deg * d, c.yaw_deg * d) * sim::optical_to_body(), c.position};
}

// A box given in some frame, its corners mapped by `place`, appended as triangles.
template <class Place>
void append_placed_box(const cv::Vec3d& centre, const cv::Vec3d& half, Place place, std::vector<cv::Vec3d>& positions,
                       std::vector<cv::Vec3i>& triangles) {
  const size_t first = positions.size();
  sim::append_box(centre, half, 0, positions, triangles);
  for (size_t i = first; i < positions.size(); ++i) positions[i] = place(positions[i]);
}

}  // namespace

cv::Vec3d optical_to_cell(const CameraSpec& c, const cv::Vec3d& p) {
  const Optical o = optical_frame(c);
  return o.rotation * p + o.position;
}

cv::Matx33d ToolPose::rotation() const { return sim::rpy_matrix(rpy[0], rpy[1], rpy[2]); }

Box grasp_box(const FingerSpec& f, double opening_m) {
  // Between the pads: their width along x, the opening along y, their length back from the
  // tips along -z (the tool point is the middle of the tips), and a cloth's thickness beyond.
  const double beyond = 0.005;
  return {{0, 0, (beyond - f.length_m) / 2}, {f.width_m / 2, opening_m / 2, (f.length_m + beyond) / 2}};
}

cv::Mat sensor_depth(const cv::Mat& true_depth, const CameraSpec& camera, uint64_t seed) {
  // The sensor measures disparity against its projector, f b / z, in steps of a fraction of a
  // pixel: the step in depth is z^2 step / (f b), so far surfaces come back in coarser layers.
  const double fb = camera.focal_px * camera.depth_baseline_m;
  cv::Mat noise(true_depth.size(), CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0, camera.disparity_noise_px);
  cv::Mat out(true_depth.size(), CV_16U, cv::Scalar(0));
  std::vector<bool> shadowed(static_cast<size_t>(true_depth.cols));
  for (int y = 0; y < true_depth.rows; ++y) {
    const float* z = true_depth.ptr<float>(y);
    const float* n = noise.ptr<float>(y);
    uint16_t* o = out.ptr<uint16_t>(y);
    // The projector's shadow: the projector sits depth_baseline_m along the image's +x, so a
    // surface point at x lies on the projector's ray x - f b / z, and a nearer surface to its
    // right whose ray is at or left of that one hides the pattern from it. Scanned right to
    // left, keeping the leftmost ray seen so far: a near edge leaves a hole f b (1/z_near -
    // 1/z_far) px wide on the far surface to its left, as a Kinect's does beside its edges.
    double leftmost_ray = std::numeric_limits<double>::infinity();
    for (int x = true_depth.cols - 1; x >= 0; --x) {
      shadowed[static_cast<size_t>(x)] = false;
      if (!(z[x] > 0)) continue;
      const double ray = x - fb / z[x];
      shadowed[static_cast<size_t>(x)] = ray > leftmost_ray + 0.5;
      leftmost_ray = std::min(leftmost_ray, ray);
    }
    for (int x = 0; x < true_depth.cols; ++x) {
      if (!(z[x] >= camera.min_depth_m && z[x] <= camera.max_depth_m) || shadowed[static_cast<size_t>(x)]) continue;
      const double disparity = std::round((fb / z[x] + n[x]) / camera.disparity_step_px) * camera.disparity_step_px;
      if (disparity <= 0) continue;
      const double measured = fb / disparity;
      if (measured >= camera.min_depth_m && measured <= camera.max_depth_m) o[x] = static_cast<uint16_t>(std::lround(measured * 1000));
    }
  }
  return out;
}

const char* to_string(SceneKind s) {
  return s == SceneKind::Pile ? "pile" : s == SceneKind::Hanging ? "hanging" : "two_corners";
}

bool parse_scene(const std::string& text, SceneKind& out) {
  for (SceneKind s : {SceneKind::Pile, SceneKind::Hanging, SceneKind::TwoCorners})
    if (text == to_string(s)) return out = s, true;
  return false;
}

CellSpec CellSpec::standard() {
  CellSpec s;
  s.towel.resolution = 30;
  // Fingers pointing down (roll pi turns the approach z to -z), jaws closing along y.
  s.grippers[0].name = "left";
  s.grippers[0].start.position = {0.45, 0.3, 1.25};
  s.grippers[0].start.rpy = {kPi, 0, 0};
  s.grippers[1].name = "right";
  s.grippers[1].start.position = {0.45, -0.3, 1.25};
  s.grippers[1].start.rpy = {kPi, 0, 0};
  // 1.3 m in front of the hanging area, 0.35 m below where graspflow fold turns a towel (1.65 m):
  // a towel hung by a corner fits the view, and the tables stay at its bottom edge.
  CameraSpec stereo;
  stereo.name = "stereo";
  stereo.position = {-0.6, 0.05, 1.3};  // the left eye; the pair's middle is at y = 0
  stereo.baseline_m = 0.1;
  CameraSpec top;
  top.name = "top";
  top.position = {0.55, 0.55, 1.9};
  top.pitch_deg = 90;  // looking down
  top.size = {1280, 960};
  top.focal_px = 1000;
  // An RGB-D sensor behind the pile table, looking down at it (sources 003 and 004).
  CameraSpec rgbd;
  rgbd.name = "rgbd";
  rgbd.position = {-0.1, -0.55, 1.55};
  rgbd.pitch_deg = 50;
  rgbd.size = {640, 480};
  rgbd.focal_px = 525;
  rgbd.depth = true;
  // An RGB-D sensor 1.3 m before the hanging area, beside the stereo pair and below it, looking
  // up 15 degrees: source 003's torso-mounted Xtion, before which its robot holds the garment
  // as high as it can. From below every hem, a towel's lowest point is in sight; level with a
  // hem (at 1.3 m) its far end hid behind its near one, and the grasp went to the near end.
  CameraSpec hanging_rgbd = rgbd;
  hanging_rgbd.name = "hanging_rgbd";
  hanging_rgbd.position = {-0.6, -0.2, 1.0};
  hanging_rgbd.pitch_deg = -15;
  s.cameras = {stereo, top, rgbd, hanging_rgbd};
  return s;
}

const CameraSpec* CellSpec::camera(const std::string& name) const {
  for (const CameraSpec& c : cameras)
    if (c.name == name) return &c;
  return nullptr;
}

Cell::Cell(const CellSpec& spec) : spec_(spec), world_([&] {
  sim::ClothWorldSettings physics = spec.physics;
  physics.gravity = {0, 0, -9.81};
  return physics;
}()) {
  for (const TableSpec* t : {&spec_.pile, &spec_.folding})
    world_.add_box(t->box_centre(), t->half_size());
  world_.add_box({0.5, 0, -0.05}, {3, 3, 0.05});  // the floor
  for (const GripperSpec& g : spec_.grippers) {
    Gripper gripper;
    gripper.spec = g;
    gripper.tool = gripper.goal = g.start;
    gripper.opening = gripper.goal_opening = gripper.widest = g.start_opening_m;
    grippers_.push_back(gripper);
  }
  std::mt19937_64 rng(spec_.seed);
  if (spec_.scene == SceneKind::Pile)
    lay_pile(rng);
  else if (spec_.scene == SceneKind::Hanging)
    hang(rng);
  else
    hold_by_two_corners(rng);
  for (int t = 0; t < world_.cloths(); ++t)
    textures_.push_back(sim::towel_texture(spec_.towel, 800, spec_.seed * 7919 + 3 + static_cast<uint64_t>(t)));
  for (size_t c = 0; c < spec_.cameras.size(); ++c)
    noise_.emplace_back(spec_.cameras[c].size, spec_.cameras[c].noise, spec_.seed * 104729 + 11 + c);
  const int steps = static_cast<int>(std::lround(spec_.start_settle_s / spec_.physics.time_step_s));
  for (int i = 0; i < steps; ++i) step();
}

// Each towel falls from drop_height_m above the pile table, roughly flat at a random heading
// and tilt, a little off the table's centre, and crumpled by a random push (as source 000's
// trials start: a towel tossed onto the table); each one a little higher than the last.
void Cell::lay_pile(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> push(0.0, 1.0);
  const sim::TowelSpec& t = spec_.towel;
  for (int k = 0; k < std::max(1, spec_.towels); ++k) {
    const double heading = unit(rng) * 2 * kPi;
    const double tilt_a = (unit(rng) - 0.5) * 0.4, tilt_b = (unit(rng) - 0.5) * 0.4;
    const cv::Vec3d du(std::cos(heading), std::sin(heading), std::tan(tilt_a));
    const cv::Vec3d dv(-std::sin(heading), std::cos(heading), std::tan(tilt_b));
    const cv::Vec3d centre = spec_.pile.centre + cv::Vec3d((unit(rng) - 0.5) * 0.15, (unit(rng) - 0.5) * 0.15,
                                                          spec_.drop_height_m + 0.06 * k);
    const auto place = [&](double u, double v) { return centre + du * (u - t.width_m / 2) + dv * (v - t.length_m / 2); };
    const int c = world_.add_cloth(t, place(0, 0), place(t.width_m, 0), place(0, t.length_m), place(t.width_m, t.length_m));
    for (int i = 0; i < world_.nodes(c); ++i) world_.set_velocity(c, i, cv::Vec3d(push(rng), push(rng), push(rng) * 0.5) * spec_.crumple);
  }
}

// The towel held by the right gripper at a random point of the cloth, hanging in front of the
// stereo pair, as after source 000's first pick from the pile.
void Cell::hang(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const sim::TowelSpec& t = spec_.towel;
  Gripper& g = grippers_[1];
  g.tool.position = g.goal.position = {0.7, 0.0, 1.45};
  const cv::Vec2d grip_uv(t.width_m * (0.1 + 0.8 * unit(rng)), t.length_m * (0.1 + 0.8 * unit(rng)));
  const double heading = unit(rng) * 2 * kPi;
  const cv::Vec3d du(std::cos(heading), std::sin(heading), -0.3), dv(-std::sin(heading), std::cos(heading), -0.3);
  // Between the pads, 2 cm back from their tips.
  const cv::Vec3d at = g.tool.point({0, 0, -0.02});
  const auto place = [&](double u, double v) { return at + du * (u - grip_uv[0]) + dv * (v - grip_uv[1]); };
  const int c = world_.add_cloth(t, place(0, 0), place(t.width_m, 0), place(0, t.length_m), place(t.width_m, t.length_m));
  (void)c;
  grasp(g);  // the jaws close on what lies between them
  g.opening = g.goal_opening = 0;
  g.closed = true;
}

// Held as graspflow fold holds a towel after its second corner: corners 0 and 1 (the width
// side) or, on a coin's throw, 0 and 3 (the length side), each pinched 1 to 2 cm in from its
// tip by a gripper whose fingers point down and close along x, the left gripper at +y; the
// towel hangs in the plane between them, swung a little out of it.
void Cell::hold_by_two_corners(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const sim::TowelSpec& t = spec_.towel;
  const bool width_side = unit(rng) < 0.5;
  const double side = width_side ? t.width_m : t.length_m;
  const double top = 1.65, x = 0.7;
  const double swing = (unit(rng) - 0.5) * 0.4;  // the hanging part leans out of the plane by up to 0.2 m per metre
  // The towel's (u, v) to the cell: along the held side from +y to -y, then down.
  const auto place = [&](double along, double down) {
    return cv::Vec3d(x + swing * down, side / 2 - along, top + 0.02 - down);
  };
  cv::Vec3d p00, pw0, p0l, pwl;  // the towel's corners (0, 0), (W, 0), (0, L), (W, L)
  if (width_side) {
    p00 = place(0, 0), pw0 = place(t.width_m, 0), p0l = place(0, t.length_m), pwl = place(t.width_m, t.length_m);
  } else {
    p00 = place(0, 0), p0l = place(t.length_m, 0), pw0 = place(0, t.width_m), pwl = place(t.length_m, t.width_m);
  }
  world_.add_cloth(t, p00, pw0, p0l, pwl);
  for (int i = 0; i < 2; ++i) {
    Gripper& g = grippers_[static_cast<size_t>(i)];
    const double y = i == 0 ? side / 2 - 0.01 : -side / 2 + 0.01;
    g.tool.position = g.goal.position = {x, y, top};
    g.tool.rpy = g.goal.rpy = {kPi, 0, kPi / 2};  // fingers down, closing along x
    g.opening = g.goal_opening = g.widest = g.spec.fingers.max_opening_m;
    grasp(g);
    g.opening = g.goal_opening = 0;
    g.closed = true;
  }
}

void Cell::set_tool(int index, const ToolPose& pose, double opening_m) {
  Gripper& g = grippers_.at(static_cast<size_t>(index));
  g.goal = pose;
  g.goal_opening = opening_m;
}

std::vector<NodeRef> Cell::nodes_between_jaws(const GripperSpec& gripper, const ToolPose& tool, double opening_m) const {
  std::vector<NodeRef> inside;
  for (int c = 0; c < world_.cloths(); ++c) {
    // The cloth is a sheet between its nodes: a sheet through the box has a node within half
    // a spacing of it, across the pads and along them (the closing direction sweeps anyway).
    Box box = grasp_box(gripper.fingers, opening_m);
    const double half_spacing = sim::node_spacing(world_.towel(c)) / 2;
    box.half[0] += half_spacing;
    box.half[2] += half_spacing;
    for (int i = 0; i < world_.nodes(c); ++i)
      if (box.contains(tool.local(world_.position(c, i)))) inside.push_back({c, i});
  }
  return inside;
}

void Cell::grasp(Gripper& g) {
  g.nodes.clear();
  g.offsets.clear();
  g.gripped_at.clear();
  const auto taken = [&](const NodeRef& n) {
    if (std::find(g.nodes.begin(), g.nodes.end(), n) != g.nodes.end()) return true;
    for (const Gripper& other : grippers_)  // a node another gripper holds stays with it
      if (&other != &g && std::find(other.nodes.begin(), other.nodes.end(), n) != other.nodes.end()) return true;
    return false;
  };
  const auto take = [&](const NodeRef& n) {
    world_.hold(n.towel, n.node);
    g.nodes.push_back(n);
    // Held where it lay in the jaws (squeezing it onto the pads' plane at once jerked the cloth
    // along by centimetres).
    const cv::Vec3d local = g.tool.local(world_.position(n.towel, n.node));
    g.offsets.push_back(local);
    g.gripped_at.push_back(local);
  };
  const std::vector<NodeRef> between = nodes_between_jaws(g.spec, g.tool, std::max(g.widest, g.spec.closed_below_m));

  for (const NodeRef& n : between)
    if (!taken(n)) take(n);
  // The pads pinch a patch of cloth, not a point: with the nodes between them go their grid
  // neighbours, so that a coarse cloth (a node or two in the box) is held as a patch that turns
  // with the tool instead of a pivot it swings about.
  const size_t pinched = g.nodes.size();
  for (size_t k = 0; k < pinched; ++k) {
    const NodeRef n = g.nodes[k];
    const int nx = world_.grid_nx(n.towel), ny = world_.grid_ny(n.towel), ix = n.node % nx, iy = n.node / nx;
    for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
      if (ix + dx < 0 || ix + dx >= nx || iy + dy < 0 || iy + dy >= ny) continue;
      const NodeRef m{n.towel, (iy + dy) * nx + ix + dx};
      if (!taken(m)) take(m);
    }
  }
}

void Cell::move_tools() {
  const double dt = spec_.physics.time_step_s;
  for (Gripper& g : grippers_) {
    const cv::Vec3d to = g.goal.position - g.tool.position;
    const double distance = cv::norm(to), reach = kMaxToolSpeed * dt;
    g.tool.position = distance <= reach ? g.goal.position : g.tool.position + to * (reach / distance);
    // The rotation from the tool's to the goal's, turned at most kMaxToolTurn * dt.
    const cv::Matx33d now = g.tool.rotation(), goal = g.goal.rotation();
    cv::Mat axis_angle;
    cv::Rodrigues(cv::Mat(goal * now.t()), axis_angle);
    cv::Vec3d w(axis_angle.at<double>(0), axis_angle.at<double>(1), axis_angle.at<double>(2));
    const double angle = cv::norm(w), turn = kMaxToolTurn * dt;
    if (angle <= turn) {
      g.tool.rpy = g.goal.rpy;
    } else {
      cv::Mat partial;
      cv::Rodrigues(cv::Mat(w * (turn / angle)), partial);
      g.tool.rpy = sim::rpy_of(cv::Matx33d(partial) * now);
    }
    // The jaws: closing takes what lies between them when the closing began; opening lets go.
    const double previous = g.opening;
    g.opening = g.goal_opening;
    if (!g.closed) {
      // Opening (not holding still: the drivers' status comes at a fifth of the physics rate).
      if (g.opening > previous) g.widest = g.opening;
      if (g.opening < g.spec.closed_below_m) {
        g.closed = true;
        grasp(g);
      }
    } else if (g.opening > g.spec.closed_below_m + 0.005) {
      for (const NodeRef& n : g.nodes) world_.release(n.towel, n.node);
      g.nodes.clear();
      g.offsets.clear();
      g.gripped_at.clear();
      g.closed = false;
      g.widest = g.opening;
    }
    g.targets.resize(g.nodes.size());
    for (size_t k = 0; k < g.nodes.size(); ++k) g.targets[k] = g.tool.point(g.offsets[k]);
    g.slipping = false;
  }
}

// Two grips on one towel hold it no longer than it is on the flat: when two of their held nodes
// are farther apart than on the flat towel, the cloth slides in both grips, half the excess
// each, and what slides out of a finger box is let go.
void Cell::keep_taut() {
  for (size_t a = 0; a < grippers_.size(); ++a)
    for (size_t b = a + 1; b < grippers_.size(); ++b)
      for (int towel = 0; towel < world_.cloths(); ++towel) {
        Gripper& ga = grippers_[a];
        Gripper& gb = grippers_[b];
        // The pair of held nodes, one in each grip, stretched most beyond their distance on the
        // flat towel: the cloth between them is what goes taut. (The held patches' middles will
        // not do: a grip on a folded towel's corner holds both layers, whose middle on the flat
        // towel lies between them, and the two grips then seemed as good as one place apart.)
        double stretched = 0;
        cv::Vec3d pa, pb;
        for (size_t i = 0; i < ga.nodes.size(); ++i) {
          if (ga.nodes[i].towel != towel) continue;
          const cv::Vec2d ua = world_.uv(towel, ga.nodes[i].node);
          for (size_t j = 0; j < gb.nodes.size(); ++j) {
            if (gb.nodes[j].towel != towel) continue;
            const double excess = cv::norm(ga.targets[i] - gb.targets[j]) - cv::norm(ua - world_.uv(towel, gb.nodes[j].node));
            if (excess > stretched) stretched = excess, pa = ga.targets[i], pb = gb.targets[j];
          }
        }
        const double apart = stretched > 0 ? cv::norm(pa - pb) : 0;
        if (apart < 1e-9) continue;
        const cv::Vec3d slide = (pb - pa) * (stretched / 2 / apart);
        for (auto [g, shift] : {std::pair{&ga, slide}, std::pair{&gb, -slide}}) {
          g->slipping = true;
          std::vector<NodeRef> kept_nodes;
          std::vector<cv::Vec3d> kept_offsets, kept_targets, kept_gripped;
          for (size_t k = 0; k < g->nodes.size(); ++k) {
            cv::Vec3d target = g->targets[k];
            if (g->nodes[k].towel == towel) target += shift;
            const cv::Vec3d local = g->tool.local(target);
            if (g->nodes[k].towel == towel && cv::norm(local - g->gripped_at[k]) > g->spec.fingers.length_m) {
              world_.release(towel, g->nodes[k].node);  // slid a pad's length: out of the grip
              continue;
            }
            kept_nodes.push_back(g->nodes[k]);
            kept_offsets.push_back(local);
            kept_targets.push_back(target);
            kept_gripped.push_back(g->gripped_at[k]);
          }
          g->nodes = std::move(kept_nodes);
          g->offsets = std::move(kept_offsets);
          g->targets = std::move(kept_targets);
          g->gripped_at = std::move(kept_gripped);
        }
      }
}

void Cell::step() {
  move_tools();
  keep_taut();
  for (const Gripper& g : grippers_)
    for (size_t k = 0; k < g.nodes.size(); ++k) world_.steer(g.nodes[k].towel, g.nodes[k].node, g.targets[k]);
  world_.step();
  ++steps_;
}

double Cell::settle(double mm_per_step, double max_s) {
  const double start = simulated_s(), dt = spec_.physics.time_step_s;
  do {
    step();
  } while (simulated_s() - start < max_s && world_.max_speed() * dt * 1000 > mm_per_step);
  return simulated_s() - start;
}

CellTruth Cell::truth() const {
  CellTruth t;
  t.simulated_s = simulated_s();
  for (int c = 0; c < world_.cloths(); ++c) {
    TowelTruth towel;
    towel.mesh = world_.mesh(c);
    towel.width_m = world_.towel(c).width_m;
    towel.length_m = world_.towel(c).length_m;
    t.towels.push_back(std::move(towel));
  }
  for (size_t gi = 0; gi < grippers_.size(); ++gi) {
    GripperTruth gt = gripper(static_cast<int>(gi));
    for (const NodeRef& n : gt.held) {
      TowelTruth& towel = t.towels[static_cast<size_t>(n.towel)];
      for (int k = 0; k < 4; ++k)
        if (towel.mesh.corner_nodes[static_cast<size_t>(k)] == n.node) towel.held_by[static_cast<size_t>(k)] = static_cast<int>(gi);
    }
    t.grippers.push_back(std::move(gt));
  }
  return t;
}

GripperTruth Cell::gripper(int index) const {
  const Gripper& g = grippers_.at(static_cast<size_t>(index));
  GripperTruth gt{g.spec.name, g.tool, g.opening, g.closed, g.nodes, g.slipping, 0.0};
  for (size_t k = 0; k < g.nodes.size(); ++k) gt.slid_m = std::max(gt.slid_m, cv::norm(g.offsets[k] - g.gripped_at[k]));
  return gt;
}

int Cell::camera_index(const std::string& name) const {
  for (size_t i = 0; i < spec_.cameras.size(); ++i)
    if (spec_.cameras[i].name == name) return static_cast<int>(i);
  return -1;
}

CameraImages Cell::render(int index, int64_t frame) const {
  const CameraSpec& cam = spec_.cameras.at(static_cast<size_t>(index));
  const Optical optical = optical_frame(cam);
  const auto to_camera = [&](const cv::Vec3d& p) { return optical.from_cell(p); };

  std::vector<sim::ClothMesh> meshes;
  for (int c = 0; c < world_.cloths(); ++c) {
    meshes.push_back(world_.mesh(c));
    for (cv::Vec3d& p : meshes.back().positions) p = to_camera(p);
  }
  std::vector<cv::Vec3d> tables_at, grippers_at;
  std::vector<cv::Vec3i> tables_tri, grippers_tri;
  for (const TableSpec* t : {&spec_.pile, &spec_.folding})
    append_placed_box(t->box_centre(), t->half_size(), to_camera, tables_at, tables_tri);
  for (const Gripper& g : grippers_) {
    const FingerSpec& f = g.spec.fingers;
    const auto on_tool = [&](const cv::Vec3d& p) { return to_camera(g.tool.point(p)); };
    for (double side : {-1.0, 1.0})  // the fingers, outside the opening
      append_placed_box({0, side * (g.opening / 2 + f.thickness_m / 2), -f.length_m / 2},
                        {f.width_m / 2, f.thickness_m / 2, f.length_m / 2}, on_tool, grippers_at, grippers_tri);
    const double palm = g.opening / 2 + f.thickness_m;
    append_placed_box({0, 0, -f.length_m - 0.015}, {0.03, palm, 0.015}, on_tool, grippers_at, grippers_tri);
    append_placed_box({0, 0, -f.length_m - 0.03 - 0.12}, {0.03, 0.03, 0.12}, on_tool, grippers_at, grippers_tri);  // the wrist
  }
  std::vector<sim::Surface> surfaces;
  for (size_t c = 0; c < meshes.size(); ++c) {
    sim::Surface s;
    s.positions = &meshes[c].positions;
    s.triangles = &meshes[c].triangles;
    s.uv = &meshes[c].uv;
    s.texture = &textures_[c];
    s.texels_per_m = 800;
    surfaces.push_back(s);
  }
  sim::Surface tables;
  tables.positions = &tables_at;
  tables.triangles = &tables_tri;
  tables.colour = spec_.pile.colour;
  surfaces.push_back(tables);
  sim::Surface grippers;
  grippers.positions = &grippers_at;
  grippers.triangles = &grippers_tri;
  grippers.colour = kGripperColour;
  surfaces.push_back(grippers);

  sim::Camera eye;
  eye.size = cam.size;
  eye.focal_px = cam.focal_px;
  eye.cx = cam.size.width / 2.0;
  eye.cy = cam.size.height / 2.0;
  const auto finish = [&](const cv::Mat& rendered, uint64_t seed) {
    cv::Mat image;
    // A 3x3 kernel: at the optics' sigma of 0.7 px the weights beyond it are under 2 % of the
    // centre's, and OpenCV's 5x5 took a tenth of the frame's budget.
    if (cam.blur_px > 0)
      cv::GaussianBlur(rendered, image, cam.blur_px <= 0.8 ? cv::Size(3, 3) : cv::Size(0, 0), cam.blur_px);
    else
      image = rendered.clone();
    noise_[static_cast<size_t>(index)].add(image, seed);
    return image;
  };
  const uint64_t seed = spec_.seed * 1000003ull + static_cast<uint64_t>(frame) * 2;
  CameraImages out;
  const sim::Rendering seen = sim::render(surfaces, eye, sim::Lighting{}, spec_.background);
  out.left = finish(seen.bgr, seed);
  if (cam.depth) out.depth = sensor_depth(seen.depth, cam, seed + 7);
  if (cam.baseline_m > 0) {
    eye.eye_x = cam.baseline_m;
    out.right = finish(sim::render(surfaces, eye, sim::Lighting{}, spec_.background).bgr, seed + 1);
  }
  return out;
}

}  // namespace graspflow::world
