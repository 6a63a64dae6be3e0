#include "sim/mixed_pile.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include <opencv2/imgproc.hpp>

#include <btBulletDynamicsCommon.h>

#include "sim/catalogue.h"
#include "sim/cloth_world.h"
#include "sim/depth_sensor.h"
#include "sim/render.h"
#include "sim/scene.h"
#include "sim/textures.h"

namespace graspflow::sim {

using mixed::ObjectKind;
using mixed::kObjectKinds;

namespace {

// One convex piece of an object, in the object's frame: a box (half sizes along its axes) or a
// cylinder along its z (radius, radius, half height), placed by `rotation` and `offset`.
struct ObjectPart {
  bool cylinder = false;
  cv::Vec3d half;
  cv::Vec3d offset;
  cv::Matx33d rotation = cv::Matx33d::eye();
};

// An object at rest: its parts in the camera frame, and what the truth says of it in 3-D.
struct PlacedObject {
  ObjectKind kind = ObjectKind::box;
  std::vector<ObjectPart> parts;
  cv::Vec3b colour;
  bool towel_coloured = false;
  cv::Vec3d position;
  cv::Vec4d quaternion;
  cv::Vec3d size_m;
};

btVector3 bt(const cv::Vec3d& v) { return {btScalar(v[0]), btScalar(v[1]), btScalar(v[2])}; }
cv::Vec3d cv3(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
cv::Matx33d cv33(const btMatrix3x3& m) {
  cv::Matx33d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m[i][j];
  return r;
}

// An object as drawn: its parts in its own (unprincipal) frame and its material.
struct DrawnObject {
  ObjectKind kind;
  std::vector<ObjectPart> parts;
  double density_kg_m3;
  cv::Vec3b colour;
  bool towel_coloured;
};

double part_volume(const ObjectPart& p) {
  return p.cylinder ? CV_PI * p.half[0] * p.half[0] * 2 * p.half[2] : 8 * p.half[0] * p.half[1] * p.half[2];
}

// Everyday shapes at everyday sizes (metres): a box from a tea box to a shoe box's width, cans,
// bottles with a neck, cups with a handle.
DrawnObject draw_object(std::mt19937_64& rng, double towel_coloured_share) {
  DrawnObject o;
  o.kind = static_cast<ObjectKind>(std::uniform_int_distribution<int>(0, kObjectKinds - 1)(rng));
  switch (o.kind) {
    case ObjectKind::box: {
      const double a = uniform(rng, 0.07, 0.20), b = uniform(rng, 0.04, std::min(a, 0.12)), c = uniform(rng, 0.025, 0.07);
      o.parts.push_back({false, {a / 2, b / 2, c / 2}, {0, 0, 0}});
      o.density_kg_m3 = uniform(rng, 150, 500);
      break;
    }
    case ObjectKind::can: {
      const double r = uniform(rng, 0.025, 0.045), h = uniform(rng, 0.07, 0.16);
      o.parts.push_back({true, {r, r, h / 2}, {0, 0, 0}});
      o.density_kg_m3 = uniform(rng, 300, 900);
      break;
    }
    case ObjectKind::bottle: {
      const double r = uniform(rng, 0.028, 0.042), h = uniform(rng, 0.12, 0.20);
      const double nr = uniform(rng, 0.011, 0.016), nh = uniform(rng, 0.03, 0.06);
      o.parts.push_back({true, {r, r, h / 2}, {0, 0, 0}});
      o.parts.push_back({true, {nr, nr, nh / 2}, {0, 0, h / 2 + nh / 2}});
      o.density_kg_m3 = uniform(rng, 200, 700);
      break;
    }
    case ObjectKind::cup: {
      const double r = uniform(rng, 0.035, 0.048), h = uniform(rng, 0.07, 0.11);
      o.parts.push_back({true, {r, r, h / 2}, {0, 0, 0}});
      o.parts.push_back({false, {0.012, 0.005, h * 0.3}, {r + 0.011, 0, 0}});  // the handle
      o.density_kg_m3 = uniform(rng, 250, 600);
      break;
    }
  }
  o.towel_coloured = std::bernoulli_distribution(towel_coloured_share)(rng);
  if (o.towel_coloured) {
    const auto& colours = towel_colours();
    o.colour = colours[std::uniform_int_distribution<size_t>(0, colours.size() - 1)(rng)].bgr;
  } else {
    cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(uniform(rng, 0, 180), uniform(rng, 0, 255), uniform(rng, 50, 240)));
    cv::Mat bgr;
    cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
    o.colour = bgr.at<cv::Vec3b>(0, 0);
  }
  return o;
}

// A rotation drawn uniformly (Shoemake's quaternion).
btQuaternion random_rotation(std::mt19937_64& rng) {
  const double u1 = uniform(rng, 0, 1), u2 = uniform(rng, 0, 2 * CV_PI), u3 = uniform(rng, 0, 2 * CV_PI);
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  return btQuaternion(btScalar(a * std::sin(u2)), btScalar(a * std::cos(u2)), btScalar(b * std::sin(u3)),
                      btScalar(b * std::cos(u3)));
}

// The objects dropped together onto the table (at z = table_z) inside walls that keep them in
// view, and left to settle: Bullet's rigid bodies, each a compound of its parts about its
// principal axes.
std::vector<PlacedObject> drop_objects(std::vector<DrawnObject> drawn, double table_z, cv::Vec2d half_view,
                                       std::mt19937_64& rng) {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher(&config);
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world(&dispatcher, &broadphase, &solver, &config);
  world.setGravity(btVector3(0, 0, btScalar(9.81)));
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btDefaultMotionState>> motions;
  std::vector<std::unique_ptr<btRigidBody>> bodies;
  const auto add_static_box = [&](const cv::Vec3d& centre, const cv::Vec3d& half) {
    shapes.push_back(std::make_unique<btBoxShape>(bt(half)));
    motions.push_back(std::make_unique<btDefaultMotionState>(btTransform(btQuaternion::getIdentity(), bt(centre))));
    bodies.push_back(std::make_unique<btRigidBody>(0, motions.back().get(), shapes.back().get()));
    bodies.back()->setFriction(0.7);
    world.addRigidBody(bodies.back().get());
  };
  add_static_box({0, 0, table_z + 0.05}, {2, 2, 0.05});
  // Walls a little inside the view, as a tray's: a can that rolls stays in the picture.
  const double wall_h = 0.15;
  add_static_box({half_view[0] + 0.01, 0, table_z - wall_h}, {0.01, half_view[1] + 0.02, wall_h});
  add_static_box({-half_view[0] - 0.01, 0, table_z - wall_h}, {0.01, half_view[1] + 0.02, wall_h});
  add_static_box({0, half_view[1] + 0.01, table_z - wall_h}, {half_view[0] + 0.02, 0.01, wall_h});
  add_static_box({0, -half_view[1] - 0.01, table_z - wall_h}, {half_view[0] + 0.02, 0.01, wall_h});
  const size_t first_object = bodies.size();
  std::vector<btCompoundShape*> compounds;
  std::vector<double> radius;  // of a sphere round each object's centre of mass
  const auto step = [&](double seconds) {
    for (int k = 0; k < static_cast<int>(seconds * 240); ++k) world.stepSimulation(btScalar(1.0 / 240), 1, btScalar(1.0 / 240));
  };
  // One at a time, each from just above the pile so far, half a second apart: a pile, not a
  // hail of objects from a metre up.
  for (size_t i = 0; i < drawn.size(); ++i) {
    auto compound = std::make_unique<btCompoundShape>();
    std::vector<btScalar> masses;
    for (const ObjectPart& part : drawn[i].parts) {
      std::unique_ptr<btConvexInternalShape> child;
      if (part.cylinder)
        child = std::make_unique<btCylinderShapeZ>(bt(part.half));
      else
        child = std::make_unique<btBoxShape>(bt(part.half));
      child->setMargin(0.002f);  // Bullet's 4 cm default would round a small box off
      compound->addChildShape(btTransform(btQuaternion::getIdentity(), bt(part.offset)), child.get());
      masses.push_back(btScalar(part_volume(part) * drawn[i].density_kg_m3));
      shapes.push_back(std::move(child));
    }
    // The compound about its centre of mass and principal axes, so that it tumbles as it would.
    btTransform principal;
    btVector3 inertia;
    compound->calculatePrincipalAxisTransform(masses.data(), principal, inertia);
    double r = 0;
    for (int c = 0; c < compound->getNumChildShapes(); ++c) {
      compound->updateChildTransform(c, principal.inverse() * compound->getChildTransform(c),
                                     c + 1 == compound->getNumChildShapes());
      r = std::max(r, cv::norm(cv3(compound->getChildTransform(c).getOrigin())) + cv::norm(drawn[i].parts[static_cast<size_t>(c)].half));
    }
    radius.push_back(r);
    btScalar mass = 0;
    for (btScalar m : masses) mass += m;
    double top = table_z;
    for (size_t b = 0; b < i; ++b)
      top = std::min(top, bodies[first_object + b]->getWorldTransform().getOrigin().z() - radius[b]);
    const cv::Vec3d start(uniform(rng, -half_view[0] * 0.55, half_view[0] * 0.55),
                          uniform(rng, -half_view[1] * 0.55, half_view[1] * 0.55), top - r - 0.02);
    motions.push_back(std::make_unique<btDefaultMotionState>(btTransform(random_rotation(rng), bt(start))));
    btRigidBody::btRigidBodyConstructionInfo info(mass, motions.back().get(), compound.get(), inertia);
    info.m_friction = 0.6f;
    info.m_rollingFriction = 0.002f;
    info.m_restitution = 0.1f;
    info.m_linearDamping = 0.05f;
    info.m_angularDamping = 0.2f;
    bodies.push_back(std::make_unique<btRigidBody>(info));
    world.addRigidBody(bodies.back().get());
    compounds.push_back(compound.get());
    shapes.push_back(std::move(compound));
    step(0.5);
  }
  // Settled: every object asleep, or 3 s more of simulated time.
  for (int k = 0; k < 30; ++k) {
    step(0.1);
    bool moving = false;
    for (size_t b = first_object; b < bodies.size(); ++b) moving = moving || bodies[b]->isActive();
    if (!moving) break;
  }
  std::vector<PlacedObject> placed;
  for (size_t i = 0; i < drawn.size(); ++i) {
    const btRigidBody& body = *bodies[first_object + i];
    const btTransform pose = body.getWorldTransform();
    PlacedObject p;
    p.kind = drawn[i].kind;
    p.colour = drawn[i].colour;
    p.towel_coloured = drawn[i].towel_coloured;
    p.position = cv3(pose.getOrigin());
    const btQuaternion q = pose.getRotation();
    p.quaternion = {q.x(), q.y(), q.z(), q.w()};
    cv::Vec3d low(1e9, 1e9, 1e9), high(-1e9, -1e9, -1e9);
    for (int c = 0; c < compounds[i]->getNumChildShapes(); ++c) {
      const btTransform local = compounds[i]->getChildTransform(c);
      const btTransform world_part = pose * local;
      ObjectPart part = drawn[i].parts[static_cast<size_t>(c)];
      part.offset = cv3(world_part.getOrigin());
      part.rotation = cv33(world_part.getBasis());
      p.parts.push_back(part);
      btVector3 a, b;
      compounds[i]->getChildShape(c)->getAabb(local, a, b);
      for (int k = 0; k < 3; ++k) low[k] = std::min(low[k], double(a[k])), high[k] = std::max(high[k], double(b[k]));
    }
    p.size_m = high - low;
    placed.push_back(p);
  }
  for (size_t b = 0; b < bodies.size(); ++b) world.removeRigidBody(bodies[b].get());
  return placed;
}

// A part's surface as triangles, appended.
void append_part(const ObjectPart& part, std::vector<cv::Vec3d>& positions, std::vector<cv::Vec3i>& triangles) {
  const auto at = [&](const cv::Vec3d& local) { return part.offset + part.rotation * local; };
  const int base = static_cast<int>(positions.size());
  if (!part.cylinder) {
    for (int k = 0; k < 8; ++k)
      positions.push_back(at({(k & 1 ? 1 : -1) * part.half[0], (k & 2 ? 1 : -1) * part.half[1], (k & 4 ? 1 : -1) * part.half[2]}));
    const int faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
    for (const auto& f : faces) {
      triangles.emplace_back(base + f[0], base + f[1], base + f[2]);
      triangles.emplace_back(base + f[0], base + f[2], base + f[3]);
    }
    return;
  }
  constexpr int kSides = 28;
  for (int end = 0; end < 2; ++end) {
    const double z = end ? part.half[2] : -part.half[2];
    for (int k = 0; k < kSides; ++k) {
      const double a = 2 * CV_PI * k / kSides;
      positions.push_back(at({part.half[0] * std::cos(a), part.half[0] * std::sin(a), z}));
    }
  }
  positions.push_back(at({0, 0, -part.half[2]}));
  positions.push_back(at({0, 0, part.half[2]}));
  const int bottom = base + 2 * kSides, top = bottom + 1;
  for (int k = 0; k < kSides; ++k) {
    const int a = base + k, b = base + (k + 1) % kSides;
    triangles.emplace_back(a, b, b + kSides);
    triangles.emplace_back(a, b + kSides, a + kSides);
    triangles.emplace_back(bottom, b, a);
    triangles.emplace_back(top, a + kSides, b + kSides);
  }
}

// A plain table top in a colour of its own, faintly mottled, for the tables that are not wood.
cv::Mat plain_table(cv::Size size, std::mt19937_64& rng) {
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(uniform(rng, 0, 180), uniform(rng, 0, 120), uniform(rng, 60, 220)));
  cv::Mat bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const cv::Vec3f base(bgr.at<cv::Vec3b>(0, 0));
  const cv::Mat mottle = smooth_noise(size, 40, rng);
  cv::Mat out(size, CV_32FC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) out.at<cv::Vec3f>(y, x) = base * (1 + 0.05f * mottle.at<float>(y, x));
  return out;
}

}  // namespace

Result<MixedPileView> render_mixed_pile(const MixedPileSettings& settings, std::mt19937_64& rng) {
  if (settings.min_objects < 1 || settings.max_objects < settings.min_objects)
    return Status::error("a mixed pile needs 1 <= min_objects <= max_objects");
  if (settings.towels && (settings.min_towels < 0 || settings.max_towels < settings.min_towels))
    return Status::error("a mixed pile needs 0 <= min_towels <= max_towels");
  MixedPileView view;
  view.truth.table_distance_m = uniform(rng, 0.72, 0.78);
  const double table_z = view.truth.table_distance_m;
  Camera lens;
  lens.size = settings.size;
  lens.focal_px = settings.focal_px;
  lens.cx = (settings.size.width - 1) / 2.0;
  lens.cy = (settings.size.height - 1) / 2.0;
  view.intrinsics = cv::Matx33d(lens.focal_px, 0, lens.cx, 0, lens.focal_px, lens.cy, 0, 0, 1);
  // The tray's walls 4 cm inside what the camera sees of the table.
  const cv::Vec2d half_view(settings.size.width / 2.0 * table_z / lens.focal_px - 0.04,
                            settings.size.height / 2.0 * table_z / lens.focal_px - 0.04);

  const int object_count = std::uniform_int_distribution<int>(settings.min_objects, settings.max_objects)(rng);
  std::vector<DrawnObject> drawn;
  for (int i = 0; i < object_count; ++i) drawn.push_back(draw_object(rng, settings.towel_coloured_share));
  const std::vector<PlacedObject> placed = drop_objects(drawn, table_z, half_view, rng);

  // The towels fall onto the settled objects.
  std::vector<ClothMesh> towels;
  std::vector<TowelSpec> towel_specs;
  if (settings.towels) {
    const int towel_count = std::uniform_int_distribution<int>(settings.min_towels, settings.max_towels)(rng);
    ClothWorldSettings cloth_settings;
    cloth_settings.gravity = {0, 0, 9.81};
    cloth_settings.friction = 0.6;
    ClothWorld world(cloth_settings);
    world.add_box({0, 0, table_z + 0.05}, {2, 2, 0.05});
    // Each object grown by a towel's thickness: the cloth's nodes keep out of it, and its
    // triangles between them then clear a box's corner instead of letting it poke through.
    const double thickness = 0.006;
    for (const PlacedObject& o : placed)
      for (const ObjectPart& part : o.parts) {
        if (part.cylinder)
          world.add_cylinder(part.offset, part.half[0] + thickness, part.half[2] + thickness, part.rotation);
        else
          world.add_box(part.offset, part.half + cv::Vec3d::all(thickness), part.rotation);
      }
    for (int j = 0; j < towel_count; ++j) {
      TowelSpec towel = random_towel(rng());
      // Hand towels and tea towels: a pile in a tray holds nothing larger.
      towel.width_m = uniform(rng, 0.22, 0.36);
      towel.length_m = uniform(rng, towel.width_m, 0.48);
      towel.mass_kg = 0.5 * towel.width_m * towel.length_m + 0.02;
      towel.resolution = 22;
      // Over one of the objects, turned at random, flat 15 to 30 cm above the table.
      const PlacedObject& under = placed[std::uniform_int_distribution<size_t>(0, placed.size() - 1)(rng)];
      const cv::Vec3d centre(under.position[0] + uniform(rng, -0.08, 0.08), under.position[1] + uniform(rng, -0.08, 0.08),
                             table_z - uniform(rng, 0.15, 0.30) - 0.03 * j);
      const double yaw = uniform(rng, 0, CV_PI);
      const cv::Vec3d u(std::cos(yaw) * towel.width_m / 2, std::sin(yaw) * towel.width_m / 2, 0);
      const cv::Vec3d v(-std::sin(yaw) * towel.length_m / 2, std::cos(yaw) * towel.length_m / 2, 0);
      const int c = world.add_cloth(towel, centre - u - v, centre + u - v, centre - u + v, centre + u + v);
      // A toss, not a lay: a little spin and sideways drift, so that the towel folds as it lands.
      const cv::Vec3d drift(uniform(rng, -0.4, 0.4), uniform(rng, -0.4, 0.4), 0);
      const double spin = uniform(rng, -4, 4), lift = uniform(rng, 0, 2.5);
      for (int n = 0; n < world.nodes(c); ++n) {
        const cv::Vec3d r = world.position(c, n) - centre;
        world.set_velocity(c, n, drift + cv::Vec3d(-spin * r[1], spin * r[0], -lift * cv::norm(r)));
      }
      towel_specs.push_back(towel);
    }
    for (int step = 0; step < static_cast<int>(1.6 / cloth_settings.time_step_s); ++step) world.step();
    for (int j = 0; j < world.cloths(); ++j) towels.push_back(world.mesh(j));
  }
  view.truth.towels = static_cast<int>(towels.size());

  // The surfaces: the table, the objects, the towels.
  const double table_half = 1.0;
  const std::vector<cv::Vec3d> table_positions{{-table_half, -table_half, table_z}, {table_half, -table_half, table_z},
                                               {table_half, table_half, table_z}, {-table_half, table_half, table_z}};
  const std::vector<cv::Vec3i> table_triangles{{0, 1, 2}, {0, 2, 3}};
  const std::vector<cv::Vec2d> table_uv{{0, 0}, {2 * table_half, 0}, {2 * table_half, 2 * table_half}, {0, 2 * table_half}};
  const double table_texels_per_m = 700;
  const cv::Size table_texture_size(static_cast<int>(2 * table_half * table_texels_per_m) + 2,
                                    static_cast<int>(2 * table_half * table_texels_per_m) + 2);
  cv::Mat table_texture;
  (std::bernoulli_distribution(0.5)(rng) ? wood(table_texture_size, rng) : plain_table(table_texture_size, rng))
      .convertTo(table_texture, CV_8UC3);
  std::vector<Surface> surfaces(1);
  surfaces[0].positions = &table_positions;
  surfaces[0].triangles = &table_triangles;
  surfaces[0].uv = &table_uv;
  surfaces[0].texture = &table_texture;
  surfaces[0].texels_per_m = table_texels_per_m;
  std::vector<std::vector<cv::Vec3d>> object_positions(placed.size());
  std::vector<std::vector<cv::Vec3i>> object_triangles(placed.size());
  for (size_t i = 0; i < placed.size(); ++i) {
    for (const ObjectPart& part : placed[i].parts) append_part(part, object_positions[i], object_triangles[i]);
    Surface s;
    s.positions = &object_positions[i];
    s.triangles = &object_triangles[i];
    s.colour = placed[i].colour;
    surfaces.push_back(s);
  }
  std::vector<cv::Mat> towel_textures;
  const double towel_texels_per_m = 600;
  for (size_t j = 0; j < towels.size(); ++j) towel_textures.push_back(towel_texture(towel_specs[j], towel_texels_per_m, rng()));
  for (size_t j = 0; j < towels.size(); ++j) {
    Surface s;
    s.positions = &towels[j].positions;
    s.triangles = &towels[j].triangles;
    s.uv = &towels[j].uv;
    s.texture = &towel_textures[j];
    s.texels_per_m = towel_texels_per_m;
    surfaces.push_back(s);
  }
  Lighting light;
  light.towards_light = {uniform(rng, -0.5, 0.5), uniform(rng, -0.5, 0.5), -1.0};
  light.ambient = uniform(rng, 0.4, 0.55);
  light.diffuse = uniform(rng, 0.5, 0.65);
  const Rendering seen = render(surfaces, lens, light, cv::Vec3b(0, 0, 0));

  // The labels, and each object's truth.
  view.labels = cv::Mat(settings.size, CV_8U, cv::Scalar(0));
  const int first_towel = 1 + static_cast<int>(placed.size());
  for (int y = 0; y < seen.surface.rows; ++y)
    for (int x = 0; x < seen.surface.cols; ++x) {
      const int s = seen.surface.at<uchar>(y, x) - 1;  // the index in `surfaces`
      if (s >= 1 && s < first_towel) view.labels.at<uchar>(y, x) = static_cast<uchar>(s);
      if (s >= first_towel) view.labels.at<uchar>(y, x) = static_cast<uchar>(kTowelLabel + s - first_towel);
    }
  const cv::Rect image(cv::Point(0, 0), settings.size);
  for (size_t i = 0; i < placed.size(); ++i) {
    mixed::PileObject t;
    t.kind = placed[i].kind;
    t.position = placed[i].position;
    t.quaternion = placed[i].quaternion;
    t.size_m = placed[i].size_m;
    t.colour = placed[i].colour;
    t.towel_coloured = placed[i].towel_coloured;
    std::vector<cv::Point2f> projected;
    for (const cv::Vec3d& p : object_positions[i]) {
      const cv::Point2d q = lens.project(p);
      projected.emplace_back(static_cast<float>(q.x), static_cast<float>(q.y));
    }
    t.box = rotated_box::from_rotated_rect(cv::minAreaRect(projected));
    t.in_view = image.contains(cv::Point(static_cast<int>(std::floor(t.box.x)), static_cast<int>(std::floor(t.box.y))));
    // Alone on the table, how many pixels it would cover; in the scene, how many it does.
    const Rendering alone = render({surfaces[0], surfaces[i + 1]}, lens, light, cv::Vec3b(0, 0, 0));
    t.pixels = cv::countNonZero(alone.surface == 2);
    t.visible_pixels = cv::countNonZero(view.labels == static_cast<int>(i + 1));
    t.hidden = t.pixels > 0 ? 1 - static_cast<double>(t.visible_pixels) / t.pixels : 1;
    view.truth.objects.push_back(t);
  }

  // The camera: optics and sensor noise on the colour; the Kinect's model on the depth.
  cv::Mat image32;
  seen.bgr.convertTo(image32, CV_32FC3);
  cv::GaussianBlur(image32, image32, cv::Size(0, 0), 0.6);
  cv::Mat noise(settings.size, CV_32FC3);
  cv::RNG noise_rng(rng());  // not OpenCV's global one: the same seed, the same image
  noise_rng.fill(noise, cv::RNG::NORMAL, 0, 2.5);
  image32 += noise;
  image32.convertTo(view.bgr, CV_8UC3);
  view.true_depth = seen.depth;
  view.depth_m = DepthSensorModel{}.measure(seen.depth, rng());
  return view;
}

}  // namespace graspflow::sim
