// Graspability (source 003, section 4.3.3): Eq. 7 on hand-made gripper contents, the virtual
// gripper on a hand-made sheet, the fast layer test, and the exhaustive search finding the one
// free orientation in a cloud built to leave only one.
#include <gtest/gtest.h>

#include <cmath>

#include "stages/grasp/graspability.h"

namespace graspflow::vision {
namespace {

TEST(Graspability, Eq7RanksTheClothCentredAndInTheGraspAreaBest) {
  EXPECT_DOUBLE_EQ(graspability_cost(0.03, 0.06, 10, 10), 0.0) << "centred (md = gap / 2), all in the grasp area";
  EXPECT_DOUBLE_EQ(graspability_cost(0.0, 0.06, 5, 10), 0.875) << "touching a finger, half in the grasp area";
  EXPECT_DOUBLE_EQ(graspability_cost(0.015, 0.06, 0, 10), 0.625);
  EXPECT_DOUBLE_EQ(graspability_cost(0.02, 0.06, 3, 0), 1.0) << "nothing between the fingers: nothing to grasp";
}

/// A sheet in the plane y = `y` (metres), x from -0.03 to 0.1 and z from -0.1 to 0.1, 1 mm apart.
std::vector<cv::Vec3f> sheet(float y) {
  std::vector<cv::Vec3f> pts;
  for (float x = -0.03f + 0.0075f; x <= 0.1f; x += 0.001f)
    for (float z = -0.1f; z <= 0.1f; z += 0.001f) pts.emplace_back(x, y, z);
  return pts;
}

TEST(Graspability, TheVirtualGripperAcrossASheetIsFreeAndAlongItCollides) {
  const VirtualGripper g;  // gap 6 cm, fingers 5 cm long, 2 cm wide
  const Graspability cloud(sheet(0.01f));
  // Approaching along x, closing along y: the sheet between the fingers, 1 cm off centre.
  const GraspTrial across = cloud.trial(g, {0, 0, 0}, cv::Matx33d::eye());
  ASSERT_TRUE(across.free);
  EXPECT_NEAR(across.md, 0.02, 0.001);
  EXPECT_GT(across.fp, 0);
  EXPECT_NEAR(static_cast<double>(across.ga) / across.fp, 0.5, 0.05) << "the first 1.5 cm of 3 cm between the fingers";
  EXPECT_NEAR(across.cost, 1 - 0.75 * 0.02 / 0.03 - 0.25 * 0.5, 0.02);
  // Turned a quarter about the approach: the fingers close along z, into the sheet.
  const cv::Matx33d quarter(1, 0, 0, 0, 0, -1, 0, 1, 0);
  EXPECT_FALSE(cloud.trial(g, {0, 0, 0}, quarter).free);
}

TEST(Graspability, TheFastTestSeesALayerCloseBehind) {
  std::vector<cv::Vec3f> two = sheet(0.0f), back = sheet(0.02f);
  two.insert(two.end(), back.begin(), back.end());
  const cv::Vec3f view(0, 1, 0);  // looking along y: the second layer 2 cm behind the first
  EXPECT_FALSE(Graspability(two).no_layer_behind({0.05f, 0.f, 0.f}, view));
  EXPECT_TRUE(Graspability(sheet(0.0f)).no_layer_behind({0.05f, 0.f, 0.f}, view));
  EXPECT_TRUE(Graspability(two).no_layer_behind({0.05f, 0.f, 0.f}, view, 0.015)) << "a layer 2 cm back is past 1.5 cm";
}

double angle_deg(const cv::Matx33d& a, const cv::Matx33d& b) {
  const cv::Matx33d d = a.t() * b;
  return std::acos(std::clamp((d(0, 0) + d(1, 1) + d(2, 2) - 1) / 2, -1.0, 1.0)) * 180 / CV_PI;
}

TEST(Graspability, TheExhaustiveSearchFindsTheOneFreeOrientationInACloudCarvedForIt) {
  const VirtualGripper g;
  // The one orientation on the 18-degree grid the cloud leaves free.
  const auto grid = Graspability::orientations(18);
  EXPECT_EQ(grid.size(), 20u * 11u * 10u);
  const cv::Matx33d R0 = grid[3 * 110 + 6 * 10 + 2];  // yaw 54, pitch 18, roll 36 degrees
  // Obstacles everywhere within 10 cm, 4 mm apart, but where the gripper at R0 would be (and
  // 3 mm around it); a little cloth in its grasp area.
  std::vector<cv::Vec3f> pts;
  const cv::Matx33d Rt = R0.t();
  const double margin = 0.003;
  for (float x = -0.1f; x <= 0.1f; x += 0.004f)
    for (float y = -0.1f; y <= 0.1f; y += 0.004f)
      for (float z = -0.1f; z <= 0.1f; z += 0.004f) {
        const cv::Vec3d l = Rt * cv::Vec3d(x, y, z);
        const double gx = l[0] - g.grasp_depth_m / 2;
        const bool in_gripper = gx <= margin && gx >= -(g.finger_length_m + g.palm_depth_m) - margin &&
                                std::abs(l[1]) <= g.gap_m / 2 + g.finger_thickness_m + margin &&
                                std::abs(l[2]) <= g.finger_width_m / 2 + margin;
        if (!in_gripper) pts.emplace_back(x, y, z);
      }
  for (int k = -3; k <= 3; ++k) {  // the cloth: a strip in the grasp area, across the fingers' width
    const cv::Vec3d p = R0 * cv::Vec3d(0, 0.002 * k, 0.002 * k);
    pts.emplace_back(static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2]));
  }
  const Graspability cloud(pts);
  const auto free = cloud.free_orientations(g, {0, 0, 0});
  ASSERT_FALSE(free.empty()) << "R0 is free";
  for (const GraspTrial& t : free) EXPECT_LT(angle_deg(t.rotation, R0), 1.0) << "only R0 is free";
  EXPECT_GT(free.front().fp, 0);
  EXPECT_LT(free.front().cost, 0.5) << "the strip is near the middle of the gap and in the grasp area";
}

}  // namespace
}  // namespace graspflow::vision
