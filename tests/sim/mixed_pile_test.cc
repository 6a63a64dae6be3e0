// The mixed piles of source 004: the cloth kept out of turned solids, a pile's truth against its
// own pixels and depth, determinism.
#include "sim/mixed_pile.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "rotated_box/box.h"
#include "sim/cloth_world.h"

namespace graspflow::sim {
namespace {

// How far the deepest node of the cloth is inside a solid of the world's kind, metres (0 for
// none): a box's local coordinates, a cylinder's radius and height.
double deepest_inside_box(const ClothMesh& m, const cv::Vec3d& centre, const cv::Vec3d& half, const cv::Matx33d& r) {
  double deepest = 0;
  for (const cv::Vec3d& p : m.positions) {
    const cv::Vec3d l = r.t() * (p - centre);
    double depth = 1e9;
    for (int a = 0; a < 3; ++a) depth = std::min(depth, half[a] - std::abs(l[a]));
    deepest = std::max(deepest, depth);
  }
  return deepest;
}

double deepest_inside_cylinder(const ClothMesh& m, const cv::Vec3d& centre, double radius, double half_height,
                               const cv::Matx33d& r) {
  double deepest = 0;
  for (const cv::Vec3d& p : m.positions) {
    const cv::Vec3d l = r.t() * (p - centre);
    deepest = std::max(deepest, std::min(radius - std::hypot(l[0], l[1]), half_height - std::abs(l[2])));
  }
  return deepest;
}

cv::Matx33d turn(double yaw, double tilt) {
  const cv::Matx33d z(std::cos(yaw), -std::sin(yaw), 0, std::sin(yaw), std::cos(yaw), 0, 0, 0, 1);
  const cv::Matx33d x(1, 0, 0, 0, std::cos(tilt), -std::sin(tilt), 0, std::sin(tilt), std::cos(tilt));
  return z * x;
}

TEST(ClothWorldSolids, AClothDroppedOnTurnedSolidsDrapesOverThemWithoutEnteringThem) {
  ClothWorldSettings settings;
  settings.gravity = {0, 0, 9.81};  // the camera's frame: the table below is at z = 1
  ClothWorld world(settings);
  world.add_box({0, 0, 1.05}, {2, 2, 0.05});
  const cv::Matx33d box_turn = turn(0.6, 0.3), can_turn = turn(-0.4, CV_PI / 2);  // the can lies on its side
  const cv::Vec3d box_centre(-0.06, 0, 0.95), box_half(0.06, 0.03, 0.04);
  const cv::Vec3d can_centre(0.08, 0.02, 0.96);
  world.add_box(box_centre, box_half, box_turn);
  world.add_cylinder(can_centre, 0.04, 0.07, can_turn);
  TowelSpec towel;
  towel.width_m = towel.length_m = 0.36;
  towel.resolution = 24;
  world.add_cloth(towel, {-0.18, -0.18, 0.8}, {0.18, -0.18, 0.8}, {-0.18, 0.18, 0.8}, {0.18, 0.18, 0.8});
  for (int step = 0; step < 360; ++step) world.step();
  const ClothMesh m = world.mesh(0);
  EXPECT_LE(deepest_inside_box(m, box_centre, box_half, box_turn), 1e-6);
  EXPECT_LE(deepest_inside_cylinder(m, can_centre, 0.04, 0.07, can_turn), 1e-6);
  // It lies on them: some of it is held up higher than the box's top...
  double highest = 1e9;
  for (const cv::Vec3d& p : m.positions) highest = std::min(highest, p[2]);
  EXPECT_LT(highest, 0.93);
  // ...and some reaches the table beside them.
  double lowest = 0;
  for (const cv::Vec3d& p : m.positions) lowest = std::max(lowest, p[2]);
  EXPECT_GT(lowest, 0.99);
}

MixedPileView pile(uint64_t seed) {
  std::mt19937_64 rng(seed);
  Result<MixedPileView> v = render_mixed_pile(MixedPileSettings{}, rng);
  EXPECT_TRUE(v.is_ok()) << v.status().message();
  return std::move(*v);
}

TEST(MixedPile, TheSameSeedGivesTheSamePile) {
  const MixedPileView a = pile(11), b = pile(11);
  EXPECT_EQ(cv::norm(a.bgr, b.bgr, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(a.depth_m, b.depth_m, cv::NORM_INF), 0);
  ASSERT_EQ(a.truth.objects.size(), b.truth.objects.size());
  for (size_t i = 0; i < a.truth.objects.size(); ++i) EXPECT_EQ(a.truth.objects[i].box.x, b.truth.objects[i].box.x);
  const MixedPileView c = pile(12);
  EXPECT_GT(cv::norm(a.bgr, c.bgr, cv::NORM_L1), 0);
}

TEST(MixedPile, EachObjectsBoxHoldsItsPixelsAndItsDepthIsAboveTheTable) {
  int objects = 0, towel_pixels = 0, hidden_some = 0;
  for (uint64_t seed : {1, 2, 3}) {
    const MixedPileView v = pile(seed);
    const mixed::PileTruth& t = v.truth;
    ASSERT_GE(t.objects.size(), 3u);
    ASSERT_LE(t.objects.size(), 7u);
    ASSERT_GE(t.towels, 1);
    towel_pixels += cv::countNonZero(v.labels >= kTowelLabel);
    for (size_t i = 0; i < t.objects.size(); ++i) {
      const mixed::PileObject& o = t.objects[i];
      ++objects;
      // Settled on the table (z is down): not through it, not floating far above it.
      EXPECT_LT(o.position[2], t.table_distance_m) << seed << " object " << i;
      EXPECT_GT(o.position[2], t.table_distance_m - 0.25) << seed << " object " << i;
      EXPECT_GE(o.box.w, o.box.h);
      EXPECT_GE(o.box.theta, 0);
      EXPECT_LT(o.box.theta, CV_PI);
      EXPECT_GT(o.pixels, 0);
      EXPECT_NEAR(o.hidden, 1 - static_cast<double>(o.visible_pixels) / o.pixels, 1e-9);
      if (o.hidden > 0.05) ++hidden_some;
      // Every pixel labelled as the object is inside its box (grown by a pixel), and nearly all
      // are nearer the camera than the table.
      const cv::Mat mine = v.labels == static_cast<int>(i + 1);
      EXPECT_EQ(cv::countNonZero(mine), o.visible_pixels);
      rotated_box::Box grown = o.box;
      grown.w += 2;
      grown.h += 2;
      const auto corners = rotated_box::corners(grown);
      const std::vector<cv::Point2f> polygon(corners.begin(), corners.end());
      int outside = 0, above = 0, beneath = 0, measured = 0;
      for (int y = 0; y < mine.rows; ++y)
        for (int x = 0; x < mine.cols; ++x) {
          if (!mine.at<uchar>(y, x)) continue;
          if (cv::pointPolygonTest(polygon, cv::Point2f(x + 0.5f, y + 0.5f), false) < 0) ++outside;
          const float z = v.true_depth.at<float>(y, x);
          if (z < t.table_distance_m - 0.005) ++above;
          if (z > t.table_distance_m + 1e-6) ++beneath;
          if (v.depth_m.at<float>(y, x) > 0) ++measured;
        }
      EXPECT_EQ(outside, 0) << seed << " object " << i;
      // (The few others are its sides' last 5 mm down to the table.)
      EXPECT_GE(above, 0.97 * o.visible_pixels) << seed << " object " << i;
      EXPECT_EQ(beneath, 0) << seed << " object " << i;
      if (o.visible_pixels > 200) {
        EXPECT_GT(measured, o.visible_pixels * 0.8) << "the sensor reads most of it";
      }
    }
  }
  EXPECT_GT(objects, 9);
  EXPECT_GT(towel_pixels, 0);
  EXPECT_GT(hidden_some, 0) << "towels lie over some of the objects";
}

}  // namespace
}  // namespace graspflow::sim
