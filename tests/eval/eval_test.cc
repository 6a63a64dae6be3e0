// Section V's scoring on hand-made cases with known answers.
#include <gtest/gtest.h>

#include "eval/harris.h"
#include "eval/matching.h"

namespace graspflow::eval {
namespace {

TEST(Matching, CountsPairsWithinTheDistanceOnly) {
  EXPECT_EQ(max_matching({{0, 0}, {100, 0}}, {{5, 0}}, 10), 1);
  EXPECT_EQ(max_matching({{0, 0}}, {{11, 0}}, 10), 0);
  EXPECT_EQ(max_matching({{0, 0}}, {{10, 0}}, 10), 1) << "the distance itself is allowed";
  EXPECT_EQ(max_matching({}, {{0, 0}}, 10), 0);
}

TEST(Matching, IsMaximumWhereAGreedyPairingIsNot) {
  // Detection a is near both truths, b only near the first: greedy a-first pairs a with the
  // first truth and leaves b unmatched; the maximum matching pairs both.
  const std::vector<cv::Point2f> detections{{5, 0}, {-4, 0}};
  const std::vector<cv::Point2f> truths{{0, 0}, {12, 0}};
  EXPECT_EQ(max_matching(detections, truths, 8), 2);
}

TEST(Matching, EachPointIsMatchedOnce) {
  EXPECT_EQ(max_matching({{0, 0}, {1, 0}, {2, 0}}, {{1, 1}}, 10), 1);
  EXPECT_EQ(max_matching({{1, 1}}, {{0, 0}, {1, 0}, {2, 0}}, 10), 1);
}

TEST(Counts, PrecisionRecallAndFHalf) {
  Counts c;
  c.add({{0, 0}, {50, 50}, {100, 100}}, {{1, 1}, {101, 101}, {300, 300}}, 5);  // 2 TP, 1 FP, 1 FN
  c.add({{0, 0}, {200, 0}}, {{0, 1}, {400, 0}}, 5);                           // 1 TP, 1 FP, 1 FN
  EXPECT_EQ(c.tp, 3u);
  EXPECT_EQ(c.fp, 2u);
  EXPECT_EQ(c.fn, 2u);
  EXPECT_DOUBLE_EQ(c.precision(), 0.6);
  EXPECT_DOUBLE_EQ(c.recall(), 0.6);
  EXPECT_NEAR(c.f_beta(0.5), 0.6, 1e-12);
  Counts d;
  d.tp = 3, d.fp = 1, d.fn = 2;  // P 0.75, R 0.6
  EXPECT_NEAR(d.f_beta(0.5), 1.25 * 0.75 * 0.6 / (0.25 * 0.75 + 0.6), 1e-12);
  EXPECT_NEAR(d.f_beta(1.0), 2 * 0.75 * 0.6 / (0.75 + 0.6), 1e-12);
  EXPECT_GT(d.f_beta(0.5), d.f_beta(1.0)) << "F0.5 weights the better precision more";
}

TEST(Harris, FindsTheCornerOfAnLShapedEdge) {
  const cv::Size image(1632, 1224);
  std::vector<cv::Point2f> edge;
  for (int i = 0; i < 300; ++i) edge.emplace_back(800.f, 400.f + i);  // down from the corner
  for (int i = 0; i < 300; ++i) edge.emplace_back(800.f + i, 400.f);  // right from it
  const cv::Mat map = point_map(edge, image, 0.25);
  const auto peaks = harris_peaks(map, image, 0.25, {0.04, 150, 450});
  ASSERT_FALSE(peaks.empty());
  EXPECT_LT(cv::norm(peaks[0].position - cv::Point2f(800, 400)), 40.0) << peaks[0].position;
  for (size_t i = 1; i < peaks.size(); ++i) EXPECT_LE(peaks[i].response, peaks[0].response);
}

}  // namespace
}  // namespace graspflow::eval
