// border.score on a sequence whose left edge is a border (it moves with the cloth) and whose
// right edge is a fold (it stays while the cloth slides through it): Eq. 1 of source 000.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "stages/border/score.h"
#include "stages/paper_scale.h"
#include "stages/segment/chroma_key.h"

namespace graspflow::vision {
namespace {

constexpr int kWidth = 640, kHeight = 480, kRight = 500;
constexpr float kSpeed = 12;  // px per frame, the cloth's motion to the right

Foreground frame_at(int t) {
  Foreground fg;
  fg.mask = cv::Mat::zeros(kHeight, kWidth, CV_8U);
  const int left = 80 + static_cast<int>(kSpeed) * t;  // the border travels with the cloth
  cv::rectangle(fg.mask, cv::Point(left, 60), cv::Point(kRight, 420), cv::Scalar(255), -1);
  fg.box = cv::boundingRect(fg.mask);
  fg.edges = ChromaKeySegment::boundary(fg.mask, 2.0, 16);
  return fg;
}

FlowField cloth_motion(uint64_t previous) {
  FlowField f;
  f.to_previous = cv::Mat(kHeight, kWidth, CV_32FC2, cv::Scalar(-kSpeed, 0));  // u was at u - speed
  f.confidence = cv::Mat(kHeight, kWidth, CV_32F, cv::Scalar(1.0));
  f.previous_seq = previous;
  return f;
}

std::unique_ptr<BorderScore> open_border(double delta_at_image_px) {
  auto stage = std::make_unique<BorderScore>();
  Params p = Params::defaults(BorderScore::contract().params);
  p.set("delta_px", delta_at_image_px / paper_scale(cv::Size(kWidth, kHeight)));
  EXPECT_TRUE(stage->open(p).is_ok());
  return stage;
}

/// Share of the steep edge points near x that were classified as border.
double border_share(const Foreground& fg, const BorderMap& b, float x) {
  int edges = 0, borders = 0;
  for (const auto& e : fg.edges)
    if (std::abs(e.position.x - x) < 3 && e.position.y > 100 && e.position.y < 380) ++edges;
  for (const auto& e : b.points)
    if (std::abs(e.position.x - x) < 3 && e.position.y > 100 && e.position.y < 380) ++borders;
  return edges ? static_cast<double>(borders) / edges : -1;
}

TEST(BorderScore, KeepsTheBorderAndRejectsTheFold) {
  auto stage = open_border(15);
  BorderMap last;
  Foreground fg;
  for (int t = 0; t < 6; ++t) {
    fg = frame_at(t);
    FlowField flow = cloth_motion(static_cast<uint64_t>(t - 1));
    last = stage->step(fg, t == 0 ? nullptr : &flow, static_cast<uint64_t>(t));
  }
  const float left = 80 + kSpeed * 5;
  EXPECT_GT(border_share(fg, last, left), 0.9) << "the border";
  EXPECT_LT(border_share(fg, last, kRight), 0.1) << "the fold";
  // Eq. 1 on the border: S_0 = 0, then five tracked frames of confidence 1 give S_5 = 5.
  EXPECT_NEAR(last.score.at<float>(240, static_cast<int>(left) + 5), 5.0f, 1e-4);
  // Each point of E_t is marked as B_t has it.
  ASSERT_EQ(last.edge_border.size(), fg.edges.size());
  ASSERT_EQ(last.edge_score.size(), fg.edges.size());
  size_t b = 0;
  for (size_t k = 0; k < fg.edges.size(); ++k) {
    if (!last.edge_border[k]) continue;
    ASSERT_LT(b, last.points.size());
    EXPECT_EQ(last.points[b++].position, fg.edges[k].position) << "edge point " << k;
  }
  EXPECT_EQ(b, last.points.size()) << "every border point is marked among the edges";
}

TEST(BorderScore, FirstFrameAndBrokenFlowStartFromZero) {
  auto stage = open_border(15);
  const Foreground fg = frame_at(0);
  BorderMap first = stage->step(fg, nullptr, 0);
  EXPECT_EQ(cv::countNonZero(first.score), 0);
  FlowField wrong = cloth_motion(41);  // leads to a frame this stage never saw
  BorderMap again = stage->step(frame_at(1), &wrong, 1);
  EXPECT_EQ(cv::countNonZero(again.score), 0);
  FlowField right = cloth_motion(1);
  BorderMap next = stage->step(frame_at(2), &right, 2);
  EXPECT_GT(cv::countNonZero(next.score), 0);
}

TEST(BorderScore, ScoreIsZeroOutsideTheInwardBand) {
  auto stage = open_border(15);
  stage->step(frame_at(0), nullptr, 0);
  FlowField flow = cloth_motion(0);
  BorderMap b = stage->step(frame_at(1), &flow, 1);
  EXPECT_EQ(b.score.at<float>(240, 300), 0.0f);     // deep inside
  EXPECT_EQ(b.score.at<float>(240, 20), 0.0f);      // background
  EXPECT_GT(b.score.at<float>(240, kRight - 2), 0.0f);  // in the band
}

}  // namespace
}  // namespace graspflow::vision
