// flow.dis, flow.farneback and flow.deepflow against known answers: a pure translation, and Middlebury
// RubberWhale with its ground truth. flow.truth: reads what it is given, and names what is missing.
#include <gtest/gtest.h>

#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/optflow.hpp>
#include <opencv2/video/tracking.hpp>

#include "engine/registry.h"
#include "stages/flow/dis.h"
#include "stages/payload/flow.h"
#include "tests/engine/run_graph.h"
#include "tests/engine/test_stages.h"
#include "tests/stages/shared_data.h"

namespace graspflow::vision {
namespace {

std::unique_ptr<TwoWayFlow> open_flow(const std::string& type, const std::string& preset = "",
                                      const std::vector<std::pair<std::string, ParamValue>>& params = {}) {
  const StageType* t = StageRegistry::global().find(type);
  Params p = Params::defaults(t->contract.params);
  if (!preset.empty()) p.set("preset", preset);
  for (const auto& [name, value] : params) p.set(name, value);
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
  double opencv_epe;  // ../shared/data/README.md, RubberWhale; for finest_scale 0, OpenCV's own DIS run so
  int finest_scale = -1;
  int refinement_iterations = -1;
};

class RubberWhale : public ::testing::TestWithParam<Reference> {};

TEST_P(RubberWhale, EndPointErrorWithinTenPercentOfOpenCvsOwnFigure) {
  const Reference r = GetParam();
  const cv::Mat frame10 = cv::imread(testing::shared_data("middlebury-flow/RubberWhale/frame10.png"), cv::IMREAD_GRAYSCALE);
  const cv::Mat frame11 = cv::imread(testing::shared_data("middlebury-flow/RubberWhale/frame11.png"), cv::IMREAD_GRAYSCALE);
  const cv::Mat truth = cv::readOpticalFlow(testing::shared_data("middlebury-flow/RubberWhale/flow10.flo"));
  ASSERT_FALSE(frame10.empty() || frame11.empty() || truth.empty());
  // The ground truth leads from frame 10 to frame 11: frame 10 is the stage's "current".
  std::vector<std::pair<std::string, ParamValue>> params;
  if (r.finest_scale >= 0) params.emplace_back("finest_scale", int64_t{r.finest_scale});
  if (r.refinement_iterations >= 0) params.emplace_back("refinement_iterations", int64_t{r.refinement_iterations});
  const auto flow = open_flow(r.type, r.preset, params);
  const FlowField f = flow->compute(frame10, frame11, cv::Rect(0, 0, frame10.cols, frame10.rows));
  const double epe = average_endpoint_error(f.to_previous, truth);
  RecordProperty("epe", std::to_string(epe));
  EXPECT_LE(epe, r.opencv_epe * 1.10) << r.type << " " << r.preset << " " << r.finest_scale << ": EPE " << epe;
}

// The refinement is DIS's last step at each level: without it the full-resolution flow on
// RubberWhale is a quarter less accurate (OpenCV's own runs: 0.143 against 0.115), so the
// parameter must reach DIS.
TEST(DisFlow, RefinementIterationsReachDis) {
  const cv::Mat frame10 = cv::imread(testing::shared_data("middlebury-flow/RubberWhale/frame10.png"), cv::IMREAD_GRAYSCALE);
  const cv::Mat frame11 = cv::imread(testing::shared_data("middlebury-flow/RubberWhale/frame11.png"), cv::IMREAD_GRAYSCALE);
  const cv::Mat truth = cv::readOpticalFlow(testing::shared_data("middlebury-flow/RubberWhale/flow10.flo"));
  ASSERT_FALSE(frame10.empty() || frame11.empty() || truth.empty());
  const cv::Rect all(0, 0, frame10.cols, frame10.rows);
  const auto refined = open_flow("flow.dis", "fast", {{"finest_scale", int64_t{0}}});
  const auto unrefined = open_flow("flow.dis", "fast", {{"finest_scale", int64_t{0}}, {"refinement_iterations", int64_t{0}}});
  const double with = average_endpoint_error(refined->compute(frame10, frame11, all).to_previous, truth);
  const double without = average_endpoint_error(unrefined->compute(frame10, frame11, all).to_previous, truth);
  EXPECT_GT(without, with * 1.15) << "with refinement " << with << ", without " << without;
}

INSTANTIATE_TEST_SUITE_P(Presets, RubberWhale,
                         ::testing::Values(Reference{"flow.dis", "fast", 0.45}, Reference{"flow.dis", "medium", 0.22},
                                           Reference{"flow.dis", "medium", 0.114, 0},
                                           Reference{"flow.dis", "fast", 0.143, 0, 0},
                                           Reference{"flow.farneback", "", 0.43}, Reference{"flow.deepflow", "", 0.12}));

// A three-frame sequence as `graspflow synth --flow-truth` lays it out, with a known flow in
// flow/000001.flo and flow/000002.flo: a shift, NaN in the left half of the second.
class TrueFlowFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("graspflow_flow_truth_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    for (const char* sub : {"left", "right", "flow"}) std::filesystem::create_directories(dir_ / sub);
    const cv::Mat image(60, 80, CV_8UC3, cv::Scalar(40, 200, 40));
    for (const char* name : {"000000", "000001", "000002"})
      for (const char* side : {"left", "right"}) cv::imwrite((dir_ / side / (std::string(name) + ".png")).string(), image);
    cv::FileStorage out((dir_ / "calibration.yml").string(), cv::FileStorage::WRITE);
    out << "image_width" << 80 << "image_height" << 60;
    out << "P1" << (cv::Mat_<double>(3, 4) << 100, 0, 40, 0, 0, 100, 30, 0, 0, 0, 1, 0);
    out << "P2" << (cv::Mat_<double>(3, 4) << 100, 0, 40, -10, 0, 100, 30, 0, 0, 0, 1, 0);
    out.release();
    shift_ = cv::Mat(60, 80, CV_32FC2, cv::Scalar(1.5f, -2.0f));
    half_ = shift_.clone();
    half_(cv::Rect(0, 0, 40, 60)).setTo(cv::Scalar::all(std::nanf("")));
    cv::writeOpticalFlow((dir_ / "flow" / "000001.flo").string(), shift_);
    cv::writeOpticalFlow((dir_ / "flow" / "000002.flo").string(), half_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  RunResult run() {
    testing::PacketLog::get().clear();
    return testing::run_text("graph: t\nstages:\n"
                             "  capture: { type: capture.stereo_dir, params: { dir: " + dir_.string() + " } }\n"
                             "  flow: { type: flow.truth, in: { image: { from: capture.left, window: 2 } } }\n"
                             "  keep: { type: test.keep, in: { in: flow.flow }, params: { log: flow } }\n");
  }

  std::filesystem::path dir_;
  cv::Mat shift_, half_;
};

TEST_F(TrueFlowFiles, GivesTheFilesFlowWithConfidenceOneWhereItIsDefined) {
  const RunResult result = run();
  ASSERT_TRUE(result.status.is_ok()) << result.status.message();
  const auto packets = testing::PacketLog::get().packets("flow");
  ASSERT_EQ(packets.size(), 2u) << "frame 0 has no previous frame";
  for (const Packet& p : packets) {
    const FlowField& f = p.get<FlowField>();
    EXPECT_EQ(f.previous_seq, p.seq() - 1);
    const cv::Mat& expected = p.seq() == 1 ? shift_ : half_;
    for (int y = 0; y < expected.rows; ++y)
      for (int x = 0; x < expected.cols; ++x) {
        const cv::Vec2f e = expected.at<cv::Vec2f>(y, x), got = f.to_previous.at<cv::Vec2f>(y, x);
        if (std::isfinite(e[0])) {
          ASSERT_EQ(got, e) << "frame " << p.seq() << " at " << x << "," << y;
          ASSERT_EQ(f.confidence.at<float>(y, x), 1.0f);
        } else {
          ASSERT_FALSE(std::isfinite(got[0]));
          ASSERT_EQ(f.confidence.at<float>(y, x), 0.0f) << "not seen in the previous view";
        }
      }
  }
}

TEST_F(TrueFlowFiles, AMissingOrMisshapenFileFailsTheFrameNamingIt) {
  std::filesystem::remove(dir_ / "flow" / "000002.flo");
  RunResult result = run();
  EXPECT_FALSE(result.status.is_ok());
  EXPECT_NE(result.status.message().find("000002.flo: no such file"), std::string::npos) << result.status.message();
  cv::writeOpticalFlow((dir_ / "flow" / "000002.flo").string(), cv::Mat(30, 40, CV_32FC2, cv::Scalar::all(0)));
  result = run();
  EXPECT_NE(result.status.message().find("000002.flo: 40x30, not the image's 80x60"), std::string::npos)
      << result.status.message();
}

}  // namespace
}  // namespace graspflow::vision
