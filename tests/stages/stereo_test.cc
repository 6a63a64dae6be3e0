// stereo.sgbm on Middlebury Aloe against its ground truth.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "stages/payload/points.h"
#include "stages/stereo/sgbm.h"
#include "tests/engine/run_graph.h"
#include "tests/engine/test_stages.h"
#include "tests/stages/shared_data.h"

namespace graspflow::vision {
namespace {

TEST(SgbmStereo, AloeErrsByMoreThan2PxOnAtMost6PercentAndCoversAtLeast60Percent) {
  const cv::Mat left = cv::imread(testing::shared_data("middlebury-stereo/aloe/aloeL.jpg"));
  const cv::Mat right = cv::imread(testing::shared_data("middlebury-stereo/aloe/aloeR.jpg"));
  const cv::Mat truth = cv::imread(testing::shared_data("middlebury-stereo/aloe/aloeGT.png"), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(left.empty() || right.empty() || truth.empty());
  cv::Mat disparity, confidence;
  const SgbmSettings settings;
  consistent_disparity(left, right, settings, disparity, confidence, settings.min_disparity + settings.num_disparities);
  long known = 0, estimated = 0, bad = 0;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x) {
      const int t = truth.at<uchar>(y, x);
      if (t == 0) continue;
      ++known;
      const float d = disparity.at<float>(y, x);
      if (!std::isfinite(d)) continue;
      ++estimated;
      if (std::abs(d - t) > 2) ++bad;
    }
  const double coverage = static_cast<double>(estimated) / known, bad_share = static_cast<double>(bad) / estimated;
  RecordProperty("coverage", std::to_string(coverage));
  RecordProperty("bad_share", std::to_string(bad_share));
  EXPECT_GE(coverage, 0.60);
  EXPECT_LE(bad_share, 0.06);
  // Confidence is 0 exactly where there is no disparity.
  for (int y = 0; y < truth.rows; y += 7)
    for (int x = 0; x < truth.cols; x += 7)
      EXPECT_EQ(std::isfinite(disparity.at<float>(y, x)), confidence.at<float>(y, x) > 0);
}

TEST(SgbmStereo, WithoutCornersItIsPlainStereoOverTheWholeImage) {
  // The flat towel 1.2 m away, f = 400 px, baseline 0.1 m: a disparity of about 33 px.
  testing::PacketLog::get().clear();
  const RunResult r = testing::run_text(R"(
stages:
  capture: { type: capture.flat_towel, params: { views: 2, width: 400, height: 300, focal_px: 400, distance_m: 1.2 } }
  stereo:  { type: stereo.sgbm, in: { left: capture.left, right: capture.right, rig: capture.rig },
             params: { num_disparities: 64, min_disparity: 0 } }
  keep:    { type: test.keep, in: { in: stereo.points }, params: { log: points } }
)");
  ASSERT_TRUE(r.status.is_ok()) << r.status.message();
  const auto packets = testing::PacketLog::get().packets("points");
  ASSERT_EQ(packets.size(), 2u) << "every frame is matched: no corners input gates it";
  const cv::Mat& d = packets[0].get<PointCloud>().disparity;
  std::vector<float> found;
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x)
      if (std::isfinite(d.at<float>(y, x))) found.push_back(d.at<float>(y, x));
  ASSERT_GT(found.size(), static_cast<size_t>(d.total() / 20)) << "the textured towel is matched";
  std::nth_element(found.begin(), found.begin() + found.size() / 2, found.end());
  EXPECT_NEAR(found[found.size() / 2], 400 * 0.1 / 1.2, 3.0);
}

}  // namespace
}  // namespace graspflow::vision
