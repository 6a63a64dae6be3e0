// localize.plane's acceptance and rejection, and grasp.corner's modes, on built point clouds.
#include <gtest/gtest.h>

#include "stages/grasp/corner.h"
#include "stages/localize/plane.h"
#include "stages/payload/foreground.h"

namespace graspflow::vision {
namespace {

StereoRig rig() {
  StereoRig r;
  r.size = cv::Size(640, 480);
  r.focal_px = 500;
  r.cx = 320;
  r.cy = 240;
  r.baseline_m = 0.1;
  return r;
}

/// Every pixel sees the plane z = depth + slope * x, with confidence 1; `bumps` lifts a
/// checkerboard of patches off it by 1 cm.
PointCloud plane_cloud(double depth, double slope, bool bumps) {
  const StereoRig r = rig();
  PointCloud pc;
  pc.xyz = cv::Mat(r.size, CV_32FC3);
  pc.confidence = cv::Mat(r.size, CV_32F, cv::Scalar(1));
  for (int y = 0; y < r.size.height; ++y)
    for (int x = 0; x < r.size.width; ++x) {
      const double rx = (x - r.cx) / r.focal_px, ry = (y - r.cy) / r.focal_px;
      double z = depth / (1 - slope * rx);  // the ray meets z = depth + slope * X
      if (bumps && ((x / 8 + y / 8) % 2 == 0)) z -= 0.01;
      pc.xyz.at<cv::Vec3f>(y, x) = cv::Vec3f(static_cast<float>(rx * z), static_cast<float>(ry * z), static_cast<float>(z));
    }
  return pc;
}

Corner2D corner_at(cv::Point2f tip) {
  Corner2D c;
  c.tip = tip;
  c.ray_a = cv::Point2f(1, 0);
  c.ray_b = cv::Point2f(0, 1);
  c.side_a = c.side_b = c.size = 120;
  return c;
}

PlaneFitSettings settings() {
  PlaneFitSettings s;
  s.radius_px = 80;
  s.sigma_px = 40;
  return s;
}

TEST(LocalizePlane, AcceptsAPlaneAndPutsTheTipOnIt) {
  const Corner3D c = localize_corner(corner_at({300, 200}), plane_cloud(1.0, 0.3, false), rig(), settings());
  ASSERT_TRUE(c.accepted) << c.rejected_because;
  const double rx = (300 - 320) / 500.0, ry = (200 - 240) / 500.0, z = 1.0 / (1 - 0.3 * rx);
  EXPECT_LT(cv::norm(c.tip - cv::Vec3d(rx * z, ry * z, z)), 1e-3);
  // The plane z = 1 + 0.3 x has normal (0.3, 0, -1) / |.|, towards the camera.
  const cv::Vec3d n = cv::normalize(cv::Vec3d(0.3, 0, -1));
  EXPECT_GT(c.normal.dot(n), 0.9999);
  EXPECT_NEAR(c.ray_a.dot(c.normal), 0, 1e-6);
}

TEST(LocalizePlane, RejectsPointsOffThePlaneWithTheReason) {
  const Corner3D c = localize_corner(corner_at({300, 200}), plane_cloud(1.0, 0.0, true), rig(), settings());
  EXPECT_FALSE(c.accepted);
  EXPECT_NE(c.rejected_because.find("not planar"), std::string::npos) << c.rejected_because;
}

TEST(LocalizePlane, RejectsTooLittleConfidentWeight) {
  PointCloud pc = plane_cloud(1.0, 0.0, false);
  pc.confidence.setTo(0.2);  // below min_confidence everywhere
  const Corner3D c = localize_corner(corner_at({300, 200}), pc, rig(), settings());
  EXPECT_FALSE(c.accepted);
  EXPECT_NE(c.rejected_because.find("too little weight"), std::string::npos) << c.rejected_because;
}

GraspCandidates grasps(const Corners3D& corners, const std::string& mode, const Foreground* fg) {
  CornerGrasp stage;
  const Contract contract = CornerGrasp::contract();
  Params p = Params::defaults(contract.params);
  p.set("mode", mode);
  EXPECT_TRUE(stage.open(p).is_ok());
  std::vector<std::vector<Packet>> in(contract.inputs.size());
  in[0].push_back(Packet::make(corners, 0, Clock::now()));
  in[1].push_back(fg ? Packet::make(*fg, 0, Clock::now()) : Packet());
  FrameContext ctx(contract, 0, Clock::now(), std::move(in), nullptr);
  EXPECT_TRUE(stage.process(ctx).is_ok());
  return ctx.outputs()[0].empty() ? GraspCandidates{} : ctx.outputs()[0].get<GraspCandidates>();
}

Corner3D flat_corner(cv::Point2f tip_px, float size) {
  Corner3D c;
  c.image = corner_at(tip_px);
  c.image.size = size;
  c.tip = cv::Vec3d(0, 0, 1);
  c.ray_a = cv::Vec3d(1, 0, 0);
  c.ray_b = cv::Vec3d(0, 1, 0);
  c.normal = cv::Vec3d(0, 0, -1);
  c.accepted = true;
  return c;
}

TEST(CornerGrasp, FiveCentimetresAlongTheBisectorApproachingAgainstTheNormal) {
  const GraspCandidates g = grasps({flat_corner({100, 100}, 50)}, "first", nullptr);
  ASSERT_EQ(g.size(), 1u);
  const double k = 0.05 / std::sqrt(2.0);
  EXPECT_LT(cv::norm(g[0].position - cv::Vec3d(k, k, 1)), 1e-12);
  EXPECT_LT(cv::norm(g[0].approach - cv::Vec3d(0, 0, 1)), 1e-12);
  EXPECT_NEAR(g[0].closing.dot(cv::normalize(cv::Vec3d(1, 1, 0))), 0, 1e-12);
}

TEST(CornerGrasp, RankedBySizeAndRejectedCornersGiveNone) {
  Corner3D rejected = flat_corner({50, 50}, 500);
  rejected.accepted = false;
  const GraspCandidates g = grasps({flat_corner({100, 100}, 50), rejected, flat_corner({200, 100}, 90)}, "first", nullptr);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[0].corner, 2);
  EXPECT_EQ(g[1].corner, 0);
}

TEST(CornerGrasp, SecondModeRejectsTheBottommostCorner) {
  const Corners3D corners{flat_corner({100, 100}, 50), flat_corner({300, 440}, 80), flat_corner({500, 200}, 60)};
  GraspCandidates g = grasps(corners, "second", nullptr);  // without the foreground: the lowest tip
  ASSERT_EQ(g.size(), 2u);
  for (const auto& c : g) EXPECT_NE(c.corner, 1);
  Foreground fg;
  fg.mask = cv::Mat::zeros(480, 640, CV_8U);
  fg.box = cv::Rect(50, 50, 500, 400);  // lowest row 449: the tip at y = 440 is the towel's bottom
  g = grasps(corners, "second", &fg);
  ASSERT_EQ(g.size(), 2u);
  for (const auto& c : g) EXPECT_NE(c.corner, 1);
}

}  // namespace
}  // namespace graspflow::vision
