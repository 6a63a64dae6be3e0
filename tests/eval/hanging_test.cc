// The truth hanging-garment grasps are judged by (eval/hanging.h): the front layer's distance
// to a hem on hand-made truth maps, and the pieces of cloth a gripper closes on in hand-made
// meshes: one sheet, two sheets, a sheet folded in two gripped away from and across its crease.
#include <gtest/gtest.h>

#include <functional>

#include "eval/hanging.h"

namespace graspflow::eval {
namespace {

// 40 x 40 px: left of x = 20 a front layer at 1.00 m, right of it the layer behind at 1.05 m.
struct Maps {
  cv::Mat hem = cv::Mat(40, 40, CV_32F, cv::Scalar(-1));
  cv::Mat depth = cv::Mat(40, 40, CV_32F, cv::Scalar(0));
  Maps(float front_hem_m, float back_hem_m) {
    for (int y = 0; y < 40; ++y)
      for (int x = 0; x < 40; ++x) {
        hem.at<float>(y, x) = x < 20 ? front_hem_m : back_hem_m;
        depth.at<float>(y, x) = x < 20 ? 1.00f : 1.05f;
      }
  }
};

TEST(HangingTruth, AnEdgeIsOnTheOutlineWhenItsFrontLayerIsAHem) {
  const Maps hem_in_front(0.005f, 0.20f);
  EXPECT_TRUE(on_real_outline({20, 20}, hem_in_front.hem, hem_in_front.depth));
  // The front layer 10 cm from any hem (a crease), the hem that shows beside it behind: no.
  const Maps hem_behind(0.10f, 0.0f);
  EXPECT_FALSE(on_real_outline({20, 20}, hem_behind.hem, hem_behind.depth));
  // 2.5 cm from a hem is farther than the grasp area reaches.
  const Maps near_hem(0.025f, 0.2f);
  EXPECT_FALSE(on_real_outline({20, 20}, near_hem.hem, near_hem.depth));
  OutlineTruthRule lenient;
  lenient.hem_within_m = 0.03;
  EXPECT_TRUE(on_real_outline({20, 20}, near_hem.hem, near_hem.depth, lenient));
  // No towel seen there.
  Maps off(0.0f, 0.0f);
  off.hem.setTo(-1);
  EXPECT_FALSE(on_real_outline({20, 20}, off.hem, off.depth));
}

/// A mesh of (n+1) x (n+1) nodes over (s, t) in [0, size]^2, placed by `at`, its towel
/// coordinates (s + u0, t).
sim::ClothMesh sheet(double size, int n, double u0, const std::function<cv::Vec3d(double, double)>& at) {
  sim::ClothMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double s = size * i / n, t = size * j / n;
      m.positions.push_back(at(s, t));
      m.uv.emplace_back(s + u0, t);
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i;
      m.triangles.emplace_back(a, a + 1, a + n + 2);
      m.triangles.emplace_back(a, a + n + 2, a + n + 1);
    }
  return m;
}

sim::ClothMesh joined(sim::ClothMesh a, const sim::ClothMesh& b) {
  const int offset = static_cast<int>(a.positions.size());
  a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
  a.uv.insert(a.uv.end(), b.uv.begin(), b.uv.end());
  for (const cv::Vec3i& t : b.triangles) a.triangles.emplace_back(t[0] + offset, t[1] + offset, t[2] + offset);
  return a;
}

// The gripper at the origin, unturned: approaching along x, closing along y (its fingers at
// y = +-3 cm), 2 cm wide along z; a sheet in the plane y = c lies across its closing.
const vision::VirtualGripper kGripper;
const cv::Matx33d kUnturned = cv::Matx33d::eye();
auto plane_at(double y) {
  return [y](double s, double t) { return cv::Vec3d(s - 0.2, y, t - 0.2); };
}

TEST(HangingTruth, AGraspClosesOnTheSheetsBetweenItsFingers) {
  const sim::ClothMesh one = sheet(0.4, 40, 0, plane_at(0.0));
  EXPECT_EQ(layers_grasped(one, kGripper, {0, 0, 0}, kUnturned), 1);
  // A second sheet of another part of the towel 1.5 cm behind it, also between the fingers.
  const sim::ClothMesh two = joined(one, sheet(0.4, 40, 1.0, plane_at(0.015)));
  EXPECT_EQ(layers_grasped(two, kGripper, {0, 0, 0}, kUnturned), 2);
  // The second sheet beyond a finger (4 cm) is not taken.
  EXPECT_EQ(layers_grasped(joined(one, sheet(0.4, 40, 1.0, plane_at(0.04))), kGripper, {0, 0, 0}, kUnturned), 1);
  // The gripper 10 cm off the sheet closes on nothing.
  EXPECT_EQ(layers_grasped(one, kGripper, {0, 0.1, 0}, kUnturned), 0);
  // Turned a quarter about its approach, the fingers close along z and the sheet runs through
  // them (a placement the graspability test rejects): what lies between them is one piece still.
  const cv::Matx33d about_x(1, 0, 0, 0, 0, -1, 0, 1, 0);
  EXPECT_EQ(layers_grasped(one, kGripper, {0, 0, 0}, about_x), 1);
}

TEST(HangingTruth, ASheetFoldedInTwoIsTwoLayersAwayFromItsCreaseAndOneAcrossIt) {
  // A strip 40 cm long folded at s = 20 cm: the first half at y = -1 cm running +x to the
  // crease at x = 0.1 m, the second half back at y = +1 cm.
  const sim::ClothMesh folded = sheet(0.4, 80, 0, [](double s, double t) {
    return s <= 0.2 ? cv::Vec3d(-0.1 + s, -0.01, t - 0.2) : cv::Vec3d(0.1 - (s - 0.2), 0.01, t - 0.2);
  });
  EXPECT_EQ(layers_grasped(folded, kGripper, {0, 0, 0}, kUnturned), 2);
  // The gripper over the crease takes one connected piece (what the rule counts as one).
  EXPECT_EQ(layers_grasped(folded, kGripper, {0.095, 0, 0}, kUnturned), 1);
}

}  // namespace
}  // namespace graspflow::eval
