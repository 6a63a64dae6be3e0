// grasp.lowest_point: the method on hand-made points, and on a towel simulated as cloth seen
// by the Kinect-like depth camera, judged against the cloth mesh's own lowest node.
#include <gtest/gtest.h>

#include <random>

#include "stages/capture/synthetic_towel.h"
#include "stages/grasp/lowest_point.h"
#include "stages/payload/depth.h"
#include "stages/payload/truth.h"
#include "stages/segment/depth_cone.h"
#include "tests/stages/hanging_views.h"

namespace graspflow::vision {
namespace {

TEST(LowestPoint, OnATiltedSheetTheGraspIsAtItsFootClosingAcrossIt) {
  // A sheet 0.4 m wide and 0.6 m tall, tilted 30 degrees back about the x axis, 1 mm noise.
  std::mt19937 rng(4);
  std::normal_distribution<float> noise(0.f, 0.001f);
  const float tilt = static_cast<float>(30 * CV_PI / 180);
  const cv::Vec3f normal(0, std::sin(tilt), -std::cos(tilt));  // facing the camera
  std::vector<cv::Vec3f> sheet;
  for (float u = -0.2f; u <= 0.2f; u += 0.005f)
    for (float v = 0; v <= 0.6f; v += 0.005f)
      sheet.push_back(cv::Vec3f(u, v * std::cos(tilt), 1.0f + v * std::sin(tilt)) + normal * noise(rng));
  const auto found = LowestPointGrasp::find(sheet, {0, 1, 0}, 0.03, 0.01, {0.02, 0.03, 0.04}, true);
  ASSERT_TRUE(found);
  // The lowest point with 10 points within 1 cm: on this 5 mm grid, the foot's second row.
  EXPECT_NEAR(found->lowest[1], 0.6f * std::cos(tilt), 0.006f) << "the lowest point is the sheet's foot";
  const GraspCandidate& g = found->grasp;
  EXPECT_NEAR(g.position[1], found->lowest[1] - 0.01, 1e-5) << "1 cm above the lowest point";
  EXPECT_GT(std::abs(g.closing.dot(cv::Vec3d(normal[0], normal[1], normal[2]))), 0.99) << "closing along the normal";
  EXPECT_NEAR(g.approach.dot(g.closing), 0, 1e-6);
  EXPECT_NEAR(g.approach[1], 0, 1e-6) << "sideways: perpendicular to the vertical";
  EXPECT_GT(g.approach[0], 0.99) << "from the left, moving towards +x";
  EXPECT_NEAR(std::sqrt(found->plane_mse_m2), 0.001, 0.0004) << "the plane's residual is the noise";
  EXPECT_FALSE(LowestPointGrasp::find({}, {0, 1, 0}, 0.03, 0.01, {0.02}, true));
}

TEST(LowestPoint, OnASimulatedHangingTowelTheGraspIsAtTheMeshsLowestNode) {
  LowestPointGrasp lowest;
  const Contract lowest_contract = LowestPointGrasp::contract();
  ASSERT_TRUE(lowest.open(Params::defaults(lowest_contract.params)).is_ok());
  int views = 0, near = 0;
  for (const testing::HangingView& v : testing::hanging_views(6, 60, 816, 612, 700)) {
    const uint64_t seq = v.seq;
    const TowelTruth& truth = v.truth.get<TowelTruth>();
    ASSERT_TRUE(truth.has_lowest);
    FrameContext grasp(lowest_contract, seq, Clock::now(), {{v.depth}, {v.cloth}}, nullptr);
    ASSERT_TRUE(lowest.process(grasp).is_ok());
    ASSERT_FALSE(grasp.outputs()[0].empty()) << "view " << seq;
    const GraspCandidate& g = grasp.outputs()[0].get<GraspCandidates>().front();
    // The nearest of the towel's lowest nodes: a hem hanging level is a lowest point all along.
    double off = 1e9;
    for (const cv::Vec3d& t : truth.lowest_points) off = std::min(off, cv::norm(g.position - t));
    std::printf("view %llu: the grasp is %.3f m from the nearest lowest node, %.3f m above the lowest\n",
                static_cast<unsigned long long>(seq), off, truth.lowest_point[1] - g.position[1]);
    ++views;
    near += off < 0.03;
    const double above = truth.lowest_point[1] - g.position[1];
    EXPECT_GT(above, 0) << "view " << seq << ": the fingers take the cloth, not the air below it";
    EXPECT_LT(above, 0.04) << "view " << seq;
  }
  EXPECT_EQ(views, 6);
  // A corner hanging end-on towards or away from the camera is seen from its side: the grasp
  // is then at its lowest visible cloth, a few centimetres off the hidden tip in depth.
  EXPECT_GE(near, views - 1) << "grasps within 3 cm of a true lowest point";
}

TEST(LowestPoint, AGraspOutsideTheWorkspaceSaysWhichBoundItPasses) {
  LowestPointGrasp stage;
  const Contract contract = LowestPointGrasp::contract();
  Params p = Params::defaults(contract.params);
  p.set("workspace_m", std::string("-0.5,0.5,-0.5,0.2,0.3,1.5"));
  ASSERT_TRUE(stage.open(p).is_ok());
  DepthImage depth;
  depth.metres = cv::Mat(200, 200, CV_32F, cv::Scalar(1.0f));
  depth.fx = depth.fy = 200;
  depth.cx = depth.cy = 99.5;
  Foreground fg;
  fg.mask = cv::Mat(200, 200, CV_8U, cv::Scalar(0));
  fg.mask(cv::Rect(80, 60, 40, 130)).setTo(255);  // its foot at y = (190 - 99.5) / 200 = 0.45 m
  fg.box = cv::Rect(80, 60, 40, 130);
  FrameContext ctx(contract, 0, Clock::now(),
                   {{Packet::make(depth, 0, Clock::now())}, {Packet::make(fg, 0, Clock::now())}}, nullptr);
  ASSERT_TRUE(stage.process(ctx).is_ok());
  const GraspCandidate& g = ctx.outputs()[0].get<GraspCandidates>().front();
  EXPECT_FALSE(g.checked) << "checking against an arm is grasp.filter's";
  EXPECT_NE(g.rejected_because.find("outside the workspace: y 0.4"), std::string::npos) << g.rejected_because;
  EXPECT_NE(g.rejected_because.find("> 0.200: turn the garment"), std::string::npos) << g.rejected_because;
  Params bad = Params::defaults(contract.params);
  bad.set("workspace_m", std::string("1,0,0,1,0,1"));
  EXPECT_FALSE(LowestPointGrasp().open(bad).is_ok());
}

}  // namespace
}  // namespace graspflow::vision
