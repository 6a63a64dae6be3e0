// Section V's scoring on hand-made cases with known answers.
#include <gtest/gtest.h>

#include "eval/dataset.h"
#include "eval/flow_error.h"
#include "eval/harris.h"
#include "eval/matching.h"
#include "eval/outline.h"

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

TEST(HemMap, SurvivesThePngRoundTripToTheMillimetre) {
  cv::Mat hem(4, 4, CV_32F, cv::Scalar(-1));
  hem.at<float>(1, 1) = 0.0f;
  hem.at<float>(1, 2) = 0.0123f;
  hem.at<float>(2, 2) = 0.25f;
  const cv::Mat back = hem_from_png(hem_to_png(hem));
  EXPECT_EQ(back.at<float>(0, 0), -1.0f);
  EXPECT_EQ(back.at<float>(1, 1), 0.0f);
  EXPECT_NEAR(back.at<float>(1, 2), 0.012f, 1e-6);
  EXPECT_NEAR(back.at<float>(2, 2), 0.25f, 1e-6);
}

TEST(Outline, LabelsHemsFoldsAndWhatIsNeither) {
  // Left half: cloth whose hem distance grows from 0 at column 0; right half: no towel.
  cv::Mat hem(20, 40, CV_32F, cv::Scalar(-1));
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 20; ++x) hem.at<float>(y, x) = 0.002f * x;
  const auto labels = label_outline({{0, 10}, {5, 10}, {19, 10}, {30, 10}, {12, 10}}, hem);
  EXPECT_EQ(labels[0], Outline::Hem);      // 0 mm
  EXPECT_EQ(labels[1], Outline::Hem);      // 6 mm at its nearest neighbour (x = 3)
  EXPECT_EQ(labels[2], Outline::Fold);     // 34 mm or more all around
  EXPECT_EQ(labels[3], Outline::Unknown);  // no towel
  EXPECT_EQ(labels[4], Outline::Unknown);  // 20 mm: between the two
}

TEST(Outline, CountsTheSeparationOfScores) {
  OutlineCounts c;
  c.add(Outline::Hem, 5.0f, true);
  c.add(Outline::Hem, 1.2f, false);
  c.add(Outline::Fold, 2.2f, true);
  c.add(Outline::Fold, 0.5f, false);
  c.add(Outline::Unknown, 9.0f, true);  // left out
  EXPECT_EQ(c.hem, 2u);
  EXPECT_EQ(c.fold, 2u);
  EXPECT_DOUBLE_EQ(c.precision(), 0.5);
  EXPECT_DOUBLE_EQ(c.recall(), 0.5);
  EXPECT_EQ(c.hem_above[0], 2u);   // above 1
  EXPECT_EQ(c.fold_above[0], 1u);
  EXPECT_EQ(c.hem_above[2], 1u);   // above 2
  EXPECT_EQ(c.fold_above[2], 1u);
  EXPECT_EQ(c.fold_above[3], 0u);  // above 2.5
}

}  // namespace
TEST(FlowError, CountsEndPointErrorsWhereTheTruthIsDefinedAndMissingEstimatesApart) {
  cv::Mat truth(4, 10, CV_32FC2, cv::Scalar(1, 2)), estimate = truth.clone();
  estimate(cv::Rect(0, 0, 5, 4)) += cv::Scalar(3, 4);                       // 20 pixels 5 px off
  estimate.at<cv::Vec2f>(3, 9) = cv::Vec2f(std::nanf(""), std::nanf(""));  // one not estimated
  truth.at<cv::Vec2f>(3, 8) = cv::Vec2f(std::nanf(""), std::nanf(""));     // one the truth lacks
  cv::Mat where(4, 10, CV_8U, cv::Scalar(1));
  where.at<uchar>(0, 9) = 0;  // and one left out
  FlowError e;
  e.add(estimate, truth, where);
  EXPECT_EQ(e.pixels(), 37u);
  EXPECT_EQ(e.missing(), 1u);
  EXPECT_NEAR(e.mean_px(), 20 * 5.0 / 37, 1e-6);
  EXPECT_NEAR(e.share_above(3), 20.0 / 37, 1e-9);
  EXPECT_NEAR(e.quantile_px(0.4), FlowError::kBinPx, 1e-9) << "17 of 37 exact: the first bin";
  EXPECT_NEAR(e.quantile_px(0.9), 5.0 + FlowError::kBinPx, 1e-6) << "the 5 px bin's upper edge";
  FlowError twice = e;
  twice.add(e);
  EXPECT_EQ(twice.pixels(), 74u);
  EXPECT_NEAR(twice.mean_px(), e.mean_px(), 1e-9);
}

}  // namespace graspflow::eval
