// stereo.sgbm on Middlebury Aloe against its ground truth.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "stages/stereo/sgbm.h"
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

}  // namespace
}  // namespace graspflow::vision
