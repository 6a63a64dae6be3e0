// Outline points (source 003, section 4.3.2) on hand-made depth patches: a fold's junction
// passes the four conditions, the same junction with its layers in the wrong order and a plain
// edge do not, and near-horizontal edges are told from the others; grasp.outline on a
// simulated hanging towel plans grasps on the cloth, away from the grip.
#include <gtest/gtest.h>

#include "stages/grasp/depth_edges.h"
#include "stages/opencv_threads.h"
#include "stages/grasp/outline.h"
#include "stages/grasp/outline_points.h"
#include "tests/stages/hanging_views.h"

namespace graspflow::vision {
namespace {

// These tests call OpenCV themselves, outside a stage: one thread, as a stage's open() makes it.
const bool kEngineThreadsOnly = (use_engine_threads_only(), true);

/// 200 x 160 px at f = 525 px: left of x = 100 the garment's far layer (1.00 m); right of it
/// above y = 80 `upper`, below it `lower`. A fold (Fig. 20 of source 003): the flap folded
/// down in front is the closest (upper, 0.94 m), the layer it lies on the middle (lower, 0.97 m).
DepthImage patch(float upper, float lower) {
  DepthImage d;
  d.fx = d.fy = 525;
  d.cx = 100;
  d.cy = 80;
  d.metres = cv::Mat(160, 200, CV_32F, cv::Scalar(1.0f));
  for (int y = 0; y < 160; ++y)
    for (int x = 100; x < 200; ++x) d.metres.at<float>(y, x) = y < 80 ? upper : lower;
  return d;
}

const FoldVerdict* at(const std::vector<FoldVerdict>& v, const DepthEdges& e, cv::Point2f p) {
  for (const auto& f : v)
    if (cv::norm(e.junctions[f.junction].at - p) < 4) return &f;
  return nullptr;
}

TEST(OutlinePoints, AFoldsJunctionPassesTheFourConditions) {
  const DepthImage d = patch(0.94f, 0.97f);
  const DepthEdges e = find_depth_edges(d, {});
  const auto verdicts = judge_folds(d, e);
  const FoldVerdict* f = at(verdicts, e, {100, 80});
  ASSERT_NE(f, nullptr) << verdicts.size() << " junctions of three edges";
  EXPECT_TRUE(f->is_fold()) << f->rejected_because;
  EXPECT_NEAR(f->far_m, 1.00, 0.002);
  EXPECT_NEAR(f->middle_m, 0.97, 0.002);
  EXPECT_NEAR(f->near_m, 0.94, 0.002);
  // e1 heads up (towards the grip), e3 down, e2 is the flap's lower edge, to the right.
  EXPECT_LT(e.edges[f->e1].pixels.front().y + e.edges[f->e1].pixels.back().y, 2 * 80);
  EXPECT_GT(e.edges[f->e3].pixels.front().y + e.edges[f->e3].pixels.back().y, 2 * 80);
  const auto& e2 = e.edges[f->e2].pixels;
  EXPECT_GT(std::max(e2.front().x, e2.back().x), 150);
}

TEST(OutlinePoints, TheSameJunctionWithItsLayersOutOfOrderIsNoFold) {
  // The lower right layer now the closest: a step down the garment, not a flap folded over.
  const DepthImage d = patch(0.97f, 0.94f);
  const DepthEdges e = find_depth_edges(d, {});
  const auto verdicts = judge_folds(d, e);
  const FoldVerdict* f = at(verdicts, e, {100, 80});
  ASSERT_NE(f, nullptr);
  EXPECT_FALSE(f->is_fold());
  EXPECT_NE(f->rejected_because.find("not in a fold's order"), std::string::npos) << f->rejected_because;
  // Held from below (the grip under the junction), no edge heads up towards it: no fold either.
  OutlineSettings upside_down;
  upside_down.up = {0, 1};
  const DepthImage fold = patch(0.94f, 0.97f);
  const DepthEdges fe = find_depth_edges(fold, {});
  const auto from_below = judge_folds(fold, fe, upside_down);
  const FoldVerdict* g = at(from_below, fe, {100, 80});
  ASSERT_NE(g, nullptr);
  EXPECT_FALSE(g->is_fold()) << "the layers read from below are in the other order";
}

TEST(OutlinePoints, APlainEdgeHasNoJunctionToJudgeAndAHorizontalOneIsAnOutlinePoint) {
  DepthImage d = patch(0.97f, 0.97f);  // one step along x = 100
  DepthEdges e = find_depth_edges(d, {});
  EXPECT_TRUE(judge_folds(d, e).empty());
  EXPECT_TRUE(horizontal_edges(e).empty()) << "a vertical edge";
  // A hem hanging level: the step along y = 80 only.
  d.metres.setTo(1.0f);
  d.metres(cv::Rect(0, 80, 200, 80)).setTo(0.96f);
  e = find_depth_edges(d, {});
  const auto level = horizontal_edges(e);
  ASSERT_EQ(level.size(), 1u);
  EXPECT_NEAR(level[0].a.y, 79.5, 1.5);
  EXPECT_GT(std::abs(level[0].b.x - level[0].a.x), 150);
}

/// A front layer above y = 80 at 0.94 m over the layer behind at 1.00 m. `crease_m`: how much
/// it recedes over its last 8 px towards its lower edge, as cloth bending back behind itself does
/// (0: a hem, flat to its end).
DepthImage flap(float crease_m) {
  DepthImage d = patch(1.0f, 1.0f);
  d.metres.setTo(1.0f);
  for (int y = 0; y < 80; ++y) {
    const float to_edge = static_cast<float>(79 - y);
    d.metres.row(y).setTo(0.94f + crease_m * std::max(0.0f, 1 - to_edge / 8));
  }
  return d;
}

TEST(OutlinePoints, AHorizontalEdgeWhoseFrontLayerRecedesIntoItIsACreaseNotAHem) {
  const DepthImage hem = flap(0), crease = flap(0.02f);
  EXPECT_NEAR(edge_rounding_m(hem, {20, 80}, {180, 80}), 0, 0.001);
  EXPECT_GT(edge_rounding_m(crease, {20, 80}, {180, 80}), 0.008);
  // Told from either side: the nearer one is the front layer.
  EXPECT_NEAR(edge_rounding_m(hem, {180, 80}, {20, 80}), 0, 0.001);
  // grasp.outline keeps the hem's edge as an outline point and drops the crease's, unless told
  // to keep every horizontal edge (crease_m 0), as source 003 does.
  const cv::Mat all(hem.metres.size(), CV_8U, cv::Scalar(255));
  OutlineGrasp::Settings settings;
  auto level = [&](const DepthImage& d) {
    int n = 0;
    for (const OutlineCandidate& c : find_outline(d, all, nullptr, settings).candidates)
      n += !c.fold && std::abs(c.pixel.y - 80) <= 3;
    return n;
  };
  EXPECT_EQ(level(hem), 1);
  EXPECT_EQ(level(crease), 0);
  settings.crease_m = 0;
  EXPECT_EQ(level(crease), 1);
}

}  // namespace
}  // namespace graspflow::vision

namespace graspflow::vision {
namespace {

TEST(OutlineGrasp, OnASimulatedHangingTowelItPlansGraspsOnTheClothAwayFromTheGrip) {
  OutlineGrasp outline;
  const Contract outline_contract = OutlineGrasp::contract();
  Params op = Params::defaults(outline_contract.params);
  op.set("max_candidates", int64_t{3});
  op.set("grip_clear_px", 60.0);
  ASSERT_TRUE(outline.open(op).is_ok());
  int views = 0, planned = 0;
  for (const testing::HangingView& v : testing::hanging_views(3, 90, 816, 612)) {
    const uint64_t seq = v.seq;
    ++views;
    const Packet& depth = v.depth;
    const Packet& info = v.info;
    const Packet& cloth = v.cloth;
    FrameContext grasp(outline_contract, seq, Clock::now(), {{depth}, {cloth}, {info}}, nullptr);
    ASSERT_TRUE(outline.process(grasp).is_ok());
    if (grasp.outputs()[0].empty()) continue;
    const DepthImage& d = depth.get<DepthImage>();
    const cv::Mat& mask = cloth.get<Foreground>().mask;
    const FrameInfo& where = info.get<FrameInfo>();
    bool any = false;
    for (const GraspCandidate& g : grasp.outputs()[0].get<GraspCandidates>()) {
      // Seen where it is: its pixel away from the grip, and cloth within 1.5 cm of it.
      const cv::Point2f px(static_cast<float>(d.fx * g.position[0] / g.position[2] + d.cx),
                           static_cast<float>(d.fy * g.position[1] / g.position[2] + d.cy));
      EXPECT_FALSE(where.near_grip(px, 50)) << "view " << seq;
      double nearest = 1e9;
      for (int y = 0; y < d.metres.rows; y += 2)
        for (int x = 0; x < d.metres.cols; x += 2)
          if (mask.at<uint8_t>(y, x) && d.has(x, y)) {
            const cv::Vec3f q = d.point(x, y);
            nearest = std::min(nearest, cv::norm(cv::Vec3d(q[0], q[1], q[2]) - g.position));
          }
      EXPECT_LT(nearest, 0.015) << "view " << seq << ": a grasp on the cloth";
      if (!g.feasible) {
        EXPECT_FALSE(g.rejected_because.empty());
        continue;
      }
      any = true;
      EXPECT_NEAR(cv::norm(g.closing), 1, 1e-6);
      EXPECT_NEAR(g.approach.dot(g.closing), 0, 1e-6);
      EXPECT_GT(g.score, 0) << "Eq. 7's cost under 1: cloth between the fingers";
    }
    planned += any;
  }
  EXPECT_EQ(views, 3);
  EXPECT_GE(planned, 2) << "views with a collision-free grasp at an outline point";
}

}  // namespace
}  // namespace graspflow::vision
