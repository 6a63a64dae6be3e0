// Edges and junctions in depth (source 003, section 4.3.1) on hand-made depth images: a fold's
// three layers meet in a T, a plain step has no junction, and a junction that Canny's gap hides
// is found by looking from the open end across it, up to 2 cm and no further.
#include <gtest/gtest.h>

#include <algorithm>

#include <cstdio>
#include <cstdlib>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "stages/grasp/depth_edges.h"
#include "stages/opencv_threads.h"
#include "stages/grasp/outline_points.h"
#include "tests/stages/hanging_views.h"

namespace graspflow::vision {
namespace {

// These tests call OpenCV themselves, outside a stage: one thread, as a stage's open() makes it.
const bool kEngineThreadsOnly = (use_engine_threads_only(), true);

/// 200 x 160 px at f = 525 px: a far layer on the left (1.00 m), and on the right a middle
/// layer above (0.97 m) and a near one below (0.94 m), the two meeting the far one along x =
/// 100 and each other along y = 80. With `ramp_px`, the near layer rises to the middle one's
/// depth over that many pixels towards x = 100, so that the step between them fades there
/// (as where a fold's layers touch) and Canny's edge stops short of the junction.
DepthImage fold(int ramp_px) {
  DepthImage d;
  d.fx = d.fy = 525;
  d.cx = 100;
  d.cy = 80;
  d.metres = cv::Mat(160, 200, CV_32F, cv::Scalar(1.0f));
  for (int y = 0; y < 160; ++y)
    for (int x = 100; x < 200; ++x) {
      const float t = ramp_px > 0 ? std::clamp((x - 100) / static_cast<float>(ramp_px), 0.0f, 1.0f) : 1.0f;
      d.metres.at<float>(y, x) = y < 80 ? 0.97f : 0.97f - 0.03f * t;
    }
  return d;
}

/// The junction nearest `p`, or nullptr.
const DepthJunction* near(const DepthEdges& e, cv::Point2f p, double within) {
  const DepthJunction* best = nullptr;
  for (const auto& j : e.junctions)
    if (cv::norm(j.at - p) <= within && (!best || cv::norm(j.at - p) < cv::norm(best->at - p))) best = &j;
  return best;
}

TEST(DepthEdges, AFoldsThreeLayersMeetInAJunctionOfThreeEdges) {
  const DepthEdges e = find_depth_edges(fold(0), {});
  const DepthJunction* j = near(e, {100, 80}, 4);
  ASSERT_NE(j, nullptr) << e.junctions.size() << " junctions, none at the T";
  EXPECT_EQ(j->edges.size(), 3u);
  // (Canny's non-maximum suppression leaves the horizontal edge a pixel short of the vertical
  // one, as it does at most junctions: found across that gap.)
  // The three edges leave it up, down and to the right (the coarse segments' directions).
  int up = 0, down = 0, right = 0;
  for (size_t k = 0; k < j->edges.size(); ++k) {
    const cv::Point2f h = e.edges[j->edges[k]].heading(j->ends[k]);
    up += h.y < -0.9f;
    down += h.y > 0.9f;
    right += h.x > 0.9f;
  }
  EXPECT_EQ(up + down + right, 3) << "up " << up << ", down " << down << ", right " << right;
  EXPECT_EQ(up, 1);
  EXPECT_EQ(down, 1);
}

TEST(DepthEdges, APlainStepIsOneEdgeWithoutAJunction) {
  DepthImage d = fold(0);
  for (int y = 0; y < 160; ++y)
    for (int x = 100; x < 200; ++x) d.metres.at<float>(y, x) = 0.97f;
  const DepthEdges e = find_depth_edges(d, {});
  EXPECT_TRUE(e.junctions.empty()) << e.junctions.size();
  ASSERT_EQ(e.edges.size(), 1u);
  EXPECT_GE(e.edges[0].pixels.size(), 150u) << "the step along x = 100, top to bottom";
  EXPECT_EQ(e.edges[0].coarse.size(), 2u) << "straight: one coarse segment";
  // A depth jump under the edge threshold (5 mm, against 1 cm) makes no edge at all.
  for (int y = 0; y < 160; ++y)
    for (int x = 100; x < 200; ++x) d.metres.at<float>(y, x) = 0.995f;
  EXPECT_TRUE(find_depth_edges(d, {}).edges.empty());
}

TEST(DepthEdges, AGapUpTo2cmIsBridgedFromTheOpenEndAndAWiderOneIsNot) {
  // Faded over 48 px, the middle-near step is under 5 mm for its first 8: the edge ends 9 px
  // (1.6 cm at 0.96 m) from the far layer's.
  const DepthEdges bridged = find_depth_edges(fold(48), {});
  const DepthJunction* j = near(bridged, {100, 80}, 3);
  ASSERT_NE(j, nullptr) << bridged.junctions.size() << " junctions";
  EXPECT_TRUE(j->closed_gap);
  ASSERT_EQ(j->edges.size(), 3u) << "the open edge and the edge it met, split there";
  int open_end_at = 0;  // the bridged edge's end is 9 px away; the split edge's two ends are at the junction
  for (size_t k = 0; k < j->edges.size(); ++k) {
    const auto& px = bridged.edges[j->edges[k]].pixels;
    const cv::Point end = j->ends[k] == 0 ? px.front() : px.back();
    if (cv::norm(cv::Point2f(end) - j->at) > 5) open_end_at = end.x;
  }
  EXPECT_GE(open_end_at, 106);
  // Looking only 1 cm across, the same gap stays open; faded over 60 px (11 px, 2.1 cm), so
  // does it at 2 cm.
  DepthEdgeSettings narrow;
  narrow.gap_m = 0.01;
  EXPECT_EQ(near(find_depth_edges(fold(48), {}, narrow), {100, 80}, 3), nullptr);
  EXPECT_EQ(near(find_depth_edges(fold(60), {}), {100, 80}, 3), nullptr);
}

TEST(DepthEdges, OutsideTheMaskIsTheFarBackgroundSoTheGarmentsSilhouetteIsAnEdge) {
  DepthImage d = fold(0);
  cv::Mat mask = cv::Mat::zeros(d.metres.size(), CV_8U);
  mask(cv::Rect(40, 20, 120, 120)).setTo(255);
  for (int y = 0; y < 160; ++y) d.metres.at<float>(y, 5) = 0;  // a column of holes outside it: no edge
  const DepthEdges e = find_depth_edges(d, mask);
  // The silhouette closes round the fold: the T's three edges meet the outline in junctions.
  EXPECT_NE(near(e, {100, 80}, 4), nullptr);
  EXPECT_NE(near(e, {100, 20}, 4), nullptr) << "the far-middle edge meets the outline's top";
  for (const auto& edge : e.edges)
    for (const cv::Point& p : edge.pixels) EXPECT_GE(p.x, 36) << "no edge outside the mask";
}

/// The share of `mask`'s boundary pixels within 2 px of an edge pixel.
double silhouette_covered(const cv::Mat& mask, const DepthEdges& e) {
  cv::Mat edges = cv::Mat::zeros(mask.size(), CV_8U);
  for (const auto& edge : e.edges)
    for (const cv::Point& p : edge.pixels) edges.at<uint8_t>(p) = 255;
  cv::dilate(edges, edges, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
  cv::Mat inner;
  cv::erode(mask, inner, cv::Mat());
  const cv::Mat boundary = mask & ~inner;
  const double all = cv::countNonZero(boundary);
  return all > 0 ? cv::countNonZero(boundary & edges) / all : 0;
}

TEST(DepthEdges, OnASimulatedHangingTowelTheSilhouetteAndItsFoldsAreEdges) {
  const char* pictures = std::getenv("GRASPFLOW_TEST_PICTURES");  // a folder: each view's edges drawn
  int views = 0, with_junctions = 0;
  for (const testing::HangingView& v : testing::hanging_views(3, 60, 640, 480, 700)) {
    const uint64_t seq = v.seq;
    const Packet& depth = v.depth;
    const cv::Mat& mask = v.cloth.get<Foreground>().mask;
    const DepthEdges e = find_depth_edges(depth.get<DepthImage>(), mask);
    ++views;
    with_junctions += !e.junctions.empty();
    const auto verdicts = judge_folds(depth.get<DepthImage>(), e);
    int folds = 0;
    for (const auto& v : verdicts) folds += v.is_fold();
    std::printf("view %llu: %zu edges, %zu junctions, %zu of three edges, %d pass as folds\n",
                static_cast<unsigned long long>(seq), e.edges.size(), e.junctions.size(), verdicts.size(), folds);
    EXPECT_GT(silhouette_covered(mask, e), 0.9) << "view " << seq << ": the towel's outline is a depth edge";
    if (pictures) {
      cv::Mat shown;
      cv::cvtColor(mask / 2, shown, cv::COLOR_GRAY2BGR);
      for (const auto& edge : e.edges) cv::polylines(shown, edge.fine, false, {0, 200, 255}, 1);
      for (const auto& j : e.junctions) cv::circle(shown, j.at, 4, j.closed_gap ? cv::Scalar(255, 0, 255) : cv::Scalar(0, 255, 0), 1);
      for (const auto& v : verdicts)
        if (v.is_fold()) cv::circle(shown, e.junctions[v.junction].at, 6, {0, 0, 255}, 2);
      cv::imwrite(std::string(pictures) + "/depth_edges_" + std::to_string(seq) + ".png", shown);
    }
  }
  EXPECT_EQ(views, 3);
  EXPECT_GE(with_junctions, 1) << "a towel hanging in folds shows where its edges meet";
}

}  // namespace
}  // namespace graspflow::vision
