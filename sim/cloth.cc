#include "sim/cloth.h"

#include <algorithm>
#include <cmath>
#include <random>


namespace graspflow::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

const char* to_string(Pattern p) {
  switch (p) {
    case Pattern::Plain: return "plain";
    case Pattern::Stripes: return "stripes";
    case Pattern::Checks: return "checks";
  }
  return "?";
}

bool parse_pattern(const std::string& text, Pattern& out) {
  for (Pattern p : {Pattern::Plain, Pattern::Stripes, Pattern::Checks})
    if (text == to_string(p)) return out = p, true;
  return false;
}

const char* to_string(GripKind g) {
  switch (g) {
    case GripKind::Point: return "point";
    case GripKind::Corner: return "corner";
    case GripKind::TwoCorners: return "two_corners";
  }
  return "?";
}

bool parse_grip(const std::string& text, GripKind& out) {
  for (GripKind g : {GripKind::Point, GripKind::Corner, GripKind::TwoCorners})
    if (text == to_string(g)) return out = g, true;
  return false;
}

std::vector<int> held_corners(const GripSpec& grip) {
  switch (grip.kind) {
    case GripKind::Point: return {};
    case GripKind::Corner: return {grip.corner % 4};
    case GripKind::TwoCorners: return {grip.corner % 4, (grip.corner + 1) % 4};
  }
  return {};
}

namespace {
ClothWorldSettings world_settings(const SimSettings& s) {
  ClothWorldSettings w;
  w.time_step_s = s.time_step_s;
  w.air_damping = s.air_damping;
  w.thickness = s.thickness;
  return w;  // gravity along +y: the camera frame's down
}
}  // namespace

ClothSim::ClothSim(const TowelSpec& towel, const GripSpec& grip, const SimSettings& settings, uint64_t seed)
    : world_(std::make_unique<ClothWorld>(world_settings(settings))),
      towel_(towel),
      grip_(grip),
      settings_(settings),
      seed_(seed) {}

ClothSim::~ClothSim() = default;

void ClothSim::drop() {
  ClothWorld& w = *world_;
  std::mt19937_64 rng(seed_);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double spacing = node_spacing(towel_);

  // Where the flat towel starts: an affine map from towel coordinates to the camera frame that
  // puts the grip's point of the cloth at the grip. Held by a point or one corner, the towel
  // starts nearly horizontal at a random heading and falls; by two corners, it starts hanging
  // nearly flat below the edge between them.
  cv::Vec2d grip_uv;
  cv::Vec3d du, dv;  // camera-frame displacement per metre of u and of v
  const cv::Vec3d& g = grip_.position;
  if (grip_.kind == GripKind::TwoCorners) {
    const cv::Vec2d a = corner_uv(towel_, grip_.corner), b = corner_uv(towel_, grip_.corner + 1);
    grip_uv = (a + b) * 0.5;
    const cv::Vec2d along = (b - a) / cv::norm(b - a);
    const cv::Vec2d across(-along[1], along[0]);  // the other towel axis
    const double tilt = (unit(rng) - 0.5) * 0.6;   // out of the vertical plane, rad
    const cv::Vec3d x(1, 0, 0), down(0, std::cos(tilt), std::sin(tilt));
    // The towel point grip_uv + s * along + t * across goes to g + s * x + |t| * down; across
    // points into the towel from the held edge for corner pairs 0-1 and 1-2 and out of it for
    // 2-3 and 3-0, hence the sign.
    const cv::Vec2d centre(towel_.width_m / 2, towel_.length_m / 2);
    const double sign = (centre - grip_uv).dot(across) >= 0 ? 1.0 : -1.0;
    du = x * along[0] + down * (sign * across[0]);
    dv = x * along[1] + down * (sign * across[1]);
  } else {
    grip_uv = grip_.kind == GripKind::Corner ? corner_uv(towel_, grip_.corner) : cv::Vec2d(grip_.point_uv);
    const double heading = unit(rng) * 2 * kPi;
    const double tilt_a = (unit(rng) - 0.5) * 0.5, tilt_b = (unit(rng) - 0.5) * 0.5;
    const cv::Vec3d ex(std::cos(heading), std::tan(tilt_a), std::sin(heading));
    const cv::Vec3d ez(-std::sin(heading), std::tan(tilt_b), std::cos(heading));
    du = ex;
    dv = ez;
  }
  const auto place = [&](cv::Vec2d uv) { return g + du * (uv[0] - grip_uv[0]) + dv * (uv[1] - grip_uv[1]); };

  cloth_ = w.add_cloth(towel_, place({0, 0}), place({towel_.width_m, 0}), place({0, towel_.length_m}),
                       place({towel_.width_m, towel_.length_m}));

  // The fingers hold the cloth within their radius, at least the nearest few nodes.
  const double radius = std::max(grip_.radius_m, spacing * 1.5);
  std::vector<cv::Vec2d> held_uv{grip_uv};
  if (grip_.kind == GripKind::TwoCorners)
    held_uv = {corner_uv(towel_, grip_.corner), corner_uv(towel_, grip_.corner + 1)};
  for (int i = 0; i < w.nodes(cloth_); ++i)
    for (const cv::Vec2d& h : held_uv)
      if (cv::norm(w.uv(cloth_, i) - h) <= radius) {
        w.hold(cloth_, i);
        held_.push_back(i);
        held_offset_.push_back(w.position(cloth_, i) - g);
        break;
      }
  // A random push, as the shake before each attempt in source 000 gives.
  std::normal_distribution<double> push(0.0, 0.3);
  for (int i = 0; i < w.nodes(cloth_); ++i)
    if (!w.held(cloth_, i)) w.set_velocity(cloth_, i, {push(rng), 0, push(rng)});
  step(static_cast<int>(std::lround(settings_.drop_s / settings_.time_step_s)), 0);
}

void ClothSim::turn(double degrees) {
  const int turning = std::max(1, static_cast<int>(std::lround(settings_.turn_s / settings_.time_step_s)));
  step(turning, degrees / (turning * settings_.time_step_s));
  step(static_cast<int>(std::lround(settings_.settle_s / settings_.time_step_s)), 0);
}

void ClothSim::step(int steps, double turn_rate_deg_per_s) {
  ClothWorld& w = *world_;
  const double dt = settings_.time_step_s;
  for (int s = 0; s < steps; ++s) {
    // The held nodes go where the grip's rotation puts them at the end of this step.
    rotation_deg_ += turn_rate_deg_per_s * dt;
    const double r = rotation_deg_ * kPi / 180, c = std::cos(r), sn = std::sin(r);
    for (size_t k = 0; k < held_.size(); ++k) {
      // About the vertical (y) axis through the grip; the same sense as capture.flat_towel.
      const cv::Vec3d& o = held_offset_[k];
      w.steer(cloth_, held_[k], grip_.position + cv::Vec3d(o[0] * c - o[2] * sn, o[1], o[0] * sn + o[2] * c));
    }
    w.step();
    simulated_s_ += dt;
  }
}

double ClothSim::cantilever_bending_length(const TowelSpec& towel, double overhang_m, const SimSettings& settings,
                                           double settle_s) {
  // The strip: the towel's cloth at its node spacing and weight per area, lying along +z (y
  // down), its first two rows of nodes held: the clamp, its edge at z = 0.
  const double spacing = node_spacing(towel);
  TowelSpec strip = towel;
  strip.hem = 0;
  const int cells = std::max(2, static_cast<int>(std::lround(overhang_m / spacing))) + 1;
  strip.width_m = 2 * spacing;
  strip.length_m = cells * spacing;
  strip.resolution = cells + 1;
  strip.mass_kg = towel.mass_kg / (towel.width_m * towel.length_m) * strip.width_m * strip.length_m;
  ClothWorldSettings flat = world_settings(settings);
  flat.thickness = 0;
  ClothWorld w(flat);
  const int strip_cloth = w.add_cloth(strip, {0, 0, -spacing}, {strip.width_m, 0, -spacing},
                                      {0, 0, strip.length_m - spacing}, {strip.width_m, 0, strip.length_m - spacing});
  const int nx = w.grid_nx(strip_cloth), ny = w.grid_ny(strip_cloth);
  for (int i = 0; i < 2 * nx; ++i) w.hold(strip_cloth, i);
  const int steps = static_cast<int>(std::lround(settle_s / settings.time_step_s));
  for (int s = 0; s < steps; ++s) w.step();
  double y = 0, z = 0;  // the free end, summed over its nodes (the angle needs no mean)
  for (int i = (ny - 1) * nx; i < ny * nx; ++i) {
    y += w.position(strip_cloth, i)[1];
    z += w.position(strip_cloth, i)[2];
  }
  const double theta = std::atan2(y, z), overhang = strip.length_m - spacing;
  return overhang * std::cbrt(std::cos(theta / 2) / (8 * std::tan(theta)));
}

uint64_t ClothSim::self_contacts() const { return world_->self_contacts(); }
double ClothSim::max_speed() const { return world_->max_speed(); }
double ClothSim::mean_speed() const { return world_->mean_speed(); }
ClothMesh ClothSim::mesh() const { return world_->mesh(cloth_); }

}  // namespace graspflow::sim
