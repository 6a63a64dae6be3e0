// grasp.filter's frame change and collision checks, and act.grasp's tool orientation.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "engine/registry.h"
#include "stages/act/grasp.h"
#include "stages/grasp/collision.h"
#include "stages/grasp/filter.h"
#include "tests/lcm/lcm_test_support.h"

namespace graspflow {
namespace {

using namespace graspflow::testing;
using namespace std::chrono_literals;

// --- grasp.filter -----------------------------------------------------------------------------

std::unique_ptr<vision::GraspFilter> make_filter() {
  const StageType* t = StageRegistry::global().find("grasp.filter");
  Params p = Params::defaults(t->contract.params);
  auto f = std::make_unique<vision::GraspFilter>();
  EXPECT_TRUE(f->open(p).is_ok());
  return f;
}

/// A grasp 1 m in front of the camera, approaching straight ahead, in the default base frame
/// (camera 0.6 m behind the base, 1 m up): base (0.4, 0, 1.0).
vision::GraspCandidate straight_ahead(double camera_y = 0) {
  vision::GraspCandidate g;
  g.position = {0, camera_y, 1.0};
  g.approach = {0, 0, 1};
  g.closing = {1, 0, 0};
  const auto pose = vision::CameraPose::from_body({-0.6, 0, 1.0}, 0, 0, 0);
  g.base_position = pose.point(g.position);
  g.base_approach = pose.direction(g.approach);
  g.base_closing = pose.direction(g.closing);
  return g;
}

vision::PointCloud flat_cloth(double depth) {
  vision::PointCloud cloud;
  cloud.xyz = cv::Mat(200, 200, CV_32FC3);
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 200; ++x)
      cloud.xyz.at<cv::Vec3f>(y, x) = cv::Vec3f((x - 100) * 0.002f, (y - 100) * 0.002f, static_cast<float>(depth));
  return cloud;
}

TEST(GraspFilter, PutsTheCameraInTheBaseFrameAsREP103Does) {
  const auto pose = vision::CameraPose::from_body({-0.6, 0, 1.0}, 0, 0, 0);
  const cv::Vec3d ahead = pose.point({0, 0, 1}), right = pose.direction({1, 0, 0}), down = pose.direction({0, 1, 0});
  EXPECT_NEAR(cv::norm(ahead - cv::Vec3d(0.4, 0, 1.0)), 0, 1e-12);
  EXPECT_NEAR(cv::norm(right - cv::Vec3d(0, -1, 0)), 0, 1e-12);
  EXPECT_NEAR(cv::norm(down - cv::Vec3d(0, 0, -1)), 0, 1e-12);
  const auto yawed = vision::CameraPose::from_body({0, 0, 0}, 0, 0, M_PI / 2);
  EXPECT_NEAR(cv::norm(yawed.direction({0, 0, 1}) - cv::Vec3d(0, 1, 0)), 0, 1e-12);
}

TEST(GraspFilter, AClearGraspOnFlatClothIsFeasible) {
  const auto f = make_filter();
  const auto cloud = flat_cloth(1.0);
  EXPECT_TRUE(f->check(straight_ahead(), &cloud, nullptr, nullptr).is_ok());
}

TEST(GraspFilter, ClothBetweenTheGripperAndTheGraspIsACollision) {
  const auto f = make_filter();
  auto cloud = flat_cloth(1.0);
  // A fold hanging 5 cm in front of the grasped layer, where a finger comes through.
  const cv::Rect fold(114, 95, 8, 10);
  for (int y = fold.y; y < fold.br().y; ++y)
    for (int x = fold.x; x < fold.br().x; ++x)
      cloud.xyz.at<cv::Vec3f>(y, x) = cv::Vec3f((x - 100) * 0.002f, (y - 100) * 0.002f, 0.95f);
  const std::string why = f->check(straight_ahead(), &cloud, nullptr, nullptr).message();
  EXPECT_EQ(why.rfind("cloth: the finger meets the cloth", 0), 0u) << why;
  // The same points only count when they are on the foreground and stereo is sure of them.
  vision::Foreground fg;
  fg.mask = cv::Mat(200, 200, CV_8U, cv::Scalar(255));
  fg.mask(fold).setTo(0);
  EXPECT_TRUE(f->check(straight_ahead(), &cloud, &fg, nullptr).is_ok());
  cloud.confidence = cv::Mat(200, 200, CV_32F, cv::Scalar(1.0f));
  cloud.confidence(fold).setTo(0.1f);
  EXPECT_TRUE(f->check(straight_ahead(), &cloud, nullptr, nullptr).is_ok());
}

TEST(GraspFilter, OutsideTheWorkspaceOrBelowTheTableIsInfeasible) {
  const auto f = make_filter();
  auto far = straight_ahead();
  far.base_position[0] = 1.5;
  EXPECT_EQ(f->check(far, nullptr, nullptr, nullptr).message().rfind("workspace: the grasp point's x = 1.500 m", 0), 0u)
      << f->check(far, nullptr, nullptr, nullptr).message();
  auto low = straight_ahead();
  low.base_position[2] = 0.31;  // inside the workspace, but the fingers reach below z = 0.3 ...
  const StageType* t = StageRegistry::global().find("grasp.filter");
  Params p = Params::defaults(t->contract.params);
  p.set("table_z_m", 0.3);
  p.set("workspace_min_z_m", 0.0);
  vision::GraspFilter on_table;
  ASSERT_TRUE(on_table.open(p).is_ok());
  EXPECT_EQ(on_table.check(low, nullptr, nullptr, nullptr).message().rfind("table:", 0), 0u)
      << on_table.check(low, nullptr, nullptr, nullptr).message();
  low.base_position[2] = 0.40;
  EXPECT_TRUE(on_table.check(low, nullptr, nullptr, nullptr).is_ok());
}

TEST(Collision, BoxesMeetOnlyWhenTheyOverlap) {
  vision::Box a, b;
  a.half = b.half = {0.5, 0.5, 0.5};
  b.center = {0.99, 0, 0};
  EXPECT_TRUE(vision::intersects(a, b));
  b.center = {1.01, 0, 0};
  EXPECT_FALSE(vision::intersects(a, b));
  // Turned 45 degrees about z, b's corner reaches 0.707 towards a: apart at 1.21, overlapping at 1.19.
  const double c = std::cos(M_PI / 4), s = std::sin(M_PI / 4);
  b.axes = cv::Matx33d(c, -s, 0, s, c, 0, 0, 0, 1);
  b.center = {1.21, 0, 0};
  EXPECT_FALSE(vision::intersects(a, b));
  b.center = {1.19, 0, 0};
  EXPECT_TRUE(vision::intersects(a, b));
}

TEST(GraspActor, ToolOrientationRebuildsTheApproachAndClosingAxes) {
  const cv::Vec3d approach = cv::normalize(cv::Vec3d(1, 0.2, -0.3)), closing = cv::normalize(cv::Vec3d(0, 0.3, 0.2));
  const cv::Vec3d y = cv::normalize(closing - closing.dot(approach) * approach);
  const cv::Vec3d rpy = vision::GraspActor::tool_rpy(approach, y);
  const double cr = std::cos(rpy[0]), sr = std::sin(rpy[0]), cp = std::cos(rpy[1]), sp = std::sin(rpy[1]),
               cy = std::cos(rpy[2]), sy = std::sin(rpy[2]);
  const cv::Vec3d z_axis(cy * sp * cr + sy * sr, sy * sp * cr - cy * sr, cp * cr);
  const cv::Vec3d y_axis(cy * sp * sr - sy * cr, sy * sp * sr + cy * cr, cp * sr);
  EXPECT_NEAR(cv::norm(z_axis - approach), 0, 1e-9);
  EXPECT_NEAR(cv::norm(y_axis - y), 0, 1e-9);
}

}  // namespace
}  // namespace graspflow
