// flow.dis, flow.farneback and flow.deepflow against known answers: a pure translation, and Middlebury
// RubberWhale with its ground truth.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "engine/registry.h"
#include "stages/flow/dis.h"
#include "tests/stages/shared_data.h"

namespace graspflow::vision {
namespace {

std::unique_ptr<TwoWayFlow> open_flow(const std::string& type, const std::string& preset = "") {
  const StageType* t = StageRegistry::global().find(type);
  Params p = Params::defaults(t->contract.params);
  if (!preset.empty()) p.set("preset", preset);
  std::unique_ptr<Stage> stage = t->create();
  EXPECT_TRUE(stage->open(p).is_ok());
  return std::unique_ptr<TwoWayFlow>(static_cast<TwoWayFlow*>(stage.release()));
}

double average_endpoint_error(const cv::Mat& flow, const cv::Mat& truth) {
  double sum = 0;
  long n = 0;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x) {
      const cv::Vec2f t = truth.at<cv::Vec2f>(y, x), f = flow.at<cv::Vec2f>(y, x);
      if (!(std::abs(t[0]) < 1e9f && std::abs(t[1]) < 1e9f)) continue;  // unknown
      sum += std::hypot(f[0] - t[0], f[1] - t[1]);
      ++n;
    }
  return sum / static_cast<double>(n);
}

TEST(TwoWayFlow, PureTranslationIsRecoveredWithConfidenceNearOne) {
  cv::Mat noise(480, 640, CV_8U);
  cv::randu(noise, 0, 255);
  cv::Mat previous;
  cv::GaussianBlur(noise, previous, cv::Size(0, 0), 2.0);
  cv::normalize(previous, previous, 0, 255, cv::NORM_MINMAX);
  const cv::Point2f shift(3.5f, -2.25f);
  const cv::Mat move = (cv::Mat_<double>(2, 3) << 1, 0, shift.x, 0, 1, shift.y);
  cv::Mat current;
  cv::warpAffine(previous, current, move, previous.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  for (const char* type : {"flow.dis", "flow.farneback", "flow.deepflow"}) {
    const auto flow = open_flow(type);
    const FlowField f = flow->compute(current, previous, cv::Rect(0, 0, 640, 480));
    const cv::Rect inside(60, 60, 520, 360);
    const cv::Scalar mean_flow = cv::mean(f.to_previous(inside));
    EXPECT_NEAR(mean_flow[0], -shift.x, 0.1) << type;  // u in the current frame was at u - shift before
    EXPECT_NEAR(mean_flow[1], -shift.y, 0.1) << type;
    EXPECT_GT(cv::mean(f.confidence(inside))[0], 0.9) << type;
  }
}

TEST(TwoWayFlow, OutsideTheBoxThereIsNoFlowAndNoConfidence) {
  cv::Mat a(200, 200, CV_8U);
  cv::randu(a, 0, 255);
  const auto flow = open_flow("flow.dis");
  const FlowField f = flow->compute(a, a, cv::Rect(50, 50, 100, 100));
  EXPECT_TRUE(std::isnan(f.to_previous.at<cv::Vec2f>(10, 10)[0]));
  EXPECT_EQ(f.confidence.at<float>(10, 10), 0.0f);
  EXPECT_GT(f.confidence.at<float>(100, 100), 0.9f);
}

TEST(TwoWayFlow, RescalingToTheMegapixelCapKeepsTheFlowInFullResolutionPixels) {
  cv::Mat noise(1200, 1600, CV_8U), previous, current;
  cv::randu(noise, 0, 255);
  cv::GaussianBlur(noise, previous, cv::Size(0, 0), 3.0);
  cv::normalize(previous, previous, 0, 255, cv::NORM_MINMAX);
  const cv::Mat move = (cv::Mat_<double>(2, 3) << 1, 0, 6, 0, 1, 4);
  cv::warpAffine(previous, current, move, previous.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  const StageType* t = StageRegistry::global().find("flow.dis");
  Params p = Params::defaults(t->contract.params);
  p.set("max_megapixels", 0.5);  // the 1.9 Mpx image is computed at half size
  auto stage = t->create();
  ASSERT_TRUE(stage->open(p).is_ok());
  const FlowField f = static_cast<TwoWayFlow*>(stage.get())->compute(current, previous, cv::Rect(0, 0, 1600, 1200));
  const cv::Scalar m = cv::mean(f.to_previous(cv::Rect(200, 200, 1200, 800)));
  EXPECT_NEAR(m[0], -6, 0.25);
  EXPECT_NEAR(m[1], -4, 0.25);
}

struct Reference {
  const char* type;
  const char* preset;
  double opencv_epe;  // ../shared/data/README.md, RubberWhale
};

class RubberWhale : public ::testing::TestWithParam<Reference> {};

TEST_P(RubberWhale, EndPointErrorWithinTenPercentOfOpenCvsOwnFigure) {
  const Reference r = GetParam();
  const cv::Mat frame10 = cv::imread(testing::shared_data("middlebury-flow/RubberWhale/frame10.png"), cv::IMREAD_GRAYSCALE);
  const cv::Mat frame11 = cv::imread(testing::shared_data("middlebury-flow/RubberWhale/frame11.png"), cv::IMREAD_GRAYSCALE);
  const cv::Mat truth = cv::readOpticalFlow(testing::shared_data("middlebury-flow/RubberWhale/flow10.flo"));
  ASSERT_FALSE(frame10.empty() || frame11.empty() || truth.empty());
  // The ground truth leads from frame 10 to frame 11: frame 10 is the stage's "current".
  const auto flow = open_flow(r.type, r.preset);
  const FlowField f = flow->compute(frame10, frame11, cv::Rect(0, 0, frame10.cols, frame10.rows));
  const double epe = average_endpoint_error(f.to_previous, truth);
  RecordProperty("epe", std::to_string(epe));
  EXPECT_LE(epe, r.opencv_epe * 1.10) << r.type << " " << r.preset << ": EPE " << epe;
}

INSTANTIATE_TEST_SUITE_P(Presets, RubberWhale,
                         ::testing::Values(Reference{"flow.dis", "fast", 0.45}, Reference{"flow.dis", "medium", 0.22},
                                           Reference{"flow.farneback", "", 0.43}, Reference{"flow.deepflow", "", 0.12}));

}  // namespace
}  // namespace graspflow::vision
