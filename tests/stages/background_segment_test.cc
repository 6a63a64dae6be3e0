// segment.background: the held cloth against a real room, judged against masks drawn by hand on
// five frames of the shipped real video (tests/data/real_hanging_cloth/README.md), and on a
// synthetic scene where the truth is exact.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "stages/opencv_threads.h"
#include "stages/payload/foreground.h"
#include "stages/payload/image.h"
#include "stages/segment/background.h"

namespace graspflow::vision {
namespace {

/// A hand mask from its polygon file: 255 cloth, 128 not judged (the fingers), 0 background.
cv::Mat hand_mask(const std::string& path, cv::Size size) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::map<std::string, std::vector<cv::Point>> polygons;
  std::vector<cv::Point>* current = nullptr;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    if (line == "cloth" || line == "ignore") {
      current = &polygons[line];
      continue;
    }
    std::istringstream xy(line);
    double x = 0, y = 0;
    xy >> x >> y;
    current->emplace_back(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)));
  }
  cv::Mat mask(size, CV_8U, cv::Scalar(0));
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{polygons["cloth"]}, cv::Scalar(255));
  if (!polygons["ignore"].empty())
    cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{polygons["ignore"]}, cv::Scalar(128));
  return mask;
}

/// Intersection over union, the pixels marked 128 in `truth` left out.
double iou(const cv::Mat& mask, const cv::Mat& truth) {
  const cv::Mat judged = truth != 128;
  const cv::Mat a = (mask > 0) & judged, b = truth == 255;
  return static_cast<double>(cv::countNonZero(a & b)) / cv::countNonZero(a | b);
}

/// Runs the stage over frames of the real video: learning on `learn`, segmenting `judge` with
/// the grip of graphs/real_hanging_cloth.grips.
std::map<int, Foreground> run_on_video(const std::set<int>& learn, const std::set<int>& judge,
                                       std::map<int, cv::Mat>* images) {
  const std::string video = std::string(GRASPFLOW_DATA_DIR) + "/real-hanging-cloth/episode.mp4";
  cv::VideoCapture capture(video, cv::CAP_FFMPEG);
  EXPECT_TRUE(capture.isOpened()) << video;
  BackgroundSegment stage;
  const Contract contract = BackgroundSegment::contract();
  Params p = Params::defaults(contract.params);
  p.set("learn_every", int64_t{1});  // `learn` is sampled already, as learn_every: 10 samples a whole video
  EXPECT_TRUE(stage.open(p).is_ok());
  std::map<int, Foreground> out;
  cv::Mat image;
  for (int i = 0; i <= *judge.rbegin() && capture.read(image); ++i) {
    if (!learn.count(i) && !judge.count(i)) continue;
    FrameInfo info;
    info.index = i;
    if (judge.count(i)) info.grips.push_back({1122, 180});
    std::vector<std::vector<Packet>> in = {{Packet::make<Image>(Image{image.clone(), video}, i, Clock::now())},
                                           {Packet::make<FrameInfo>(info, i, Clock::now())}};
    FrameContext ctx(contract, static_cast<uint64_t>(i), Clock::now(), std::move(in), nullptr);
    const Status status = stage.process(ctx);
    EXPECT_TRUE(status.is_ok()) << status.message();
    if (judge.count(i)) {
      EXPECT_FALSE(ctx.outputs()[0].empty()) << "frame " << i;
      if (!ctx.outputs()[0].empty()) out[i] = ctx.outputs()[0].get<Foreground>();
      (*images)[i] = image.clone();
    }
  }
  return out;
}

TEST(BackgroundSegment, TheRealClothMatchesTheMasksDrawnByHand) {
  std::set<int> learn;
  for (int i = 60; i <= 220; i += 10) learn.insert(i);  // the defaults: 17 frames, one in 10
  const std::set<int> judge = {560, 640, 720, 800, 880};
  std::map<int, cv::Mat> images;
  const auto found = run_on_video(learn, judge, &images);
  ASSERT_EQ(found.size(), judge.size());
  double sum = 0;
  for (int frame : judge) {
    char name[64];
    std::snprintf(name, sizeof name, "/tests/data/real_hanging_cloth/frame_%04d.poly", frame);
    const cv::Mat truth = hand_mask(std::string(GRASPFLOW_SOURCE_DIR) + name, images[frame].size());
    const Foreground& fg = found.at(frame);
    const double score = iou(fg.mask, truth);
    sum += score;
    std::printf("frame %d: IoU %.3f against the hand mask, share %.4f, confidence %.2f\n", frame, score, fg.share,
                fg.confidence);
    EXPECT_GT(score, 0.85) << "frame " << frame;
    EXPECT_GT(fg.confidence, 0.5);
    EXPECT_LT(fg.share, 0.02) << "the cloth is about 1 % of the frame";
    EXPECT_FALSE(fg.edges.empty());
  }
  EXPECT_GE(sum / judge.size(), 0.90) << "the issue's goal: IoU 0.9 with the hand masks";
}

/// A wall with a dark cloth hanging from a grip and a dark arm beside it, outside the cone.
TEST(BackgroundSegment, TheClothBelowTheGripIsFoundAndAnArmBesideItIsNot) {
  use_engine_threads_only();  // as the stage does when it opens: OpenCV's own pool stays off
  cv::Mat wall(600, 800, CV_8UC3);
  cv::randu(wall, cv::Scalar(150, 150, 150), cv::Scalar(190, 190, 190));
  cv::GaussianBlur(wall, wall, cv::Size(7, 7), 0);
  cv::Mat scene = wall.clone();
  const std::vector<cv::Point> cloth = {{390, 100}, {420, 100}, {450, 400}, {360, 400}};
  cv::fillPoly(scene, std::vector<std::vector<cv::Point>>{cloth}, cv::Scalar(40, 40, 45));
  cv::rectangle(scene, cv::Rect(100, 90, 250, 40), cv::Scalar(60, 60, 60), cv::FILLED);  // an arm, level with the grip
  BackgroundSegment::Settings s;
  double confidence = 0;
  const cv::Mat mask = BackgroundSegment::segment(scene, wall, {405, 100}, s, &confidence);
  cv::Mat truth(scene.size(), CV_8U, cv::Scalar(0));
  cv::fillPoly(truth, std::vector<std::vector<cv::Point>>{cloth}, cv::Scalar(255));
  EXPECT_GT(iou(mask, truth), 0.92);  // the corners of the polygon are rounded at half scale
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(100, 90, 200, 40))), 0) << "the arm lies outside the cone";
  EXPECT_GT(confidence, 0.9);
  // Nothing hangs there: nothing found.
  EXPECT_EQ(cv::countNonZero(BackgroundSegment::segment(wall, wall, {405, 100}, s)), 0);
}

TEST(BackgroundSegment, AGripBeforeTheBackgroundIsLearnedIsAnErrorThatSaysWhatToDo) {
  BackgroundSegment stage;
  const Contract contract = BackgroundSegment::contract();
  ASSERT_TRUE(stage.open(Params::defaults(contract.params)).is_ok());
  FrameInfo info;
  info.index = 7;
  info.grips.push_back({10, 10});
  std::vector<std::vector<Packet>> in = {
      {Packet::make<Image>(Image{cv::Mat(40, 40, CV_8UC3, cv::Scalar::all(0)), "x"}, 0, Clock::now())},
      {Packet::make<FrameInfo>(info, 0, Clock::now())}};
  FrameContext ctx(contract, 0, Clock::now(), std::move(in), nullptr);
  EXPECT_EQ(stage.process(ctx).message(),
            "a grip on frame 7 before the background was learned: 0 of 17 frames without a grip seen (start the video "
            "earlier, lower learn_frames, or give background)");
}

}  // namespace
}  // namespace graspflow::vision
