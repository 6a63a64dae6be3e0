// Stereo calibrations as cameras and ROS write them (stages/capture/stereo_calibration.h), and
// a ZED's side-by-side video through capture.video.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "stages/capture/stereo_calibration.h"
#include "stages/capture/stereo_dir.h"
#include "stages/capture/video.h"

namespace graspflow::vision {
namespace {

namespace fs = std::filesystem;

/// A ZED's factory calibration with no distortion and parallel cameras 120 mm apart, at two
/// resolutions (VGA 672x376 and HD 1280x720), as the ZED SDK writes SN<serial>.conf.
const char* kZedConf = R"([LEFT_CAM_HD]
fx=700
fy=700
cx=640
cy=360
k1=0
k2=0
p1=0
p2=0
k3=0

[RIGHT_CAM_HD]
fx=700
fy=700
cx=640
cy=360
k1=0
k2=0
p1=0
p2=0
k3=0

[LEFT_CAM_VGA]
fx=350
fy=350
cx=336
cy=188

[RIGHT_CAM_VGA]
fx=350
fy=350
cx=336
cy=188

[STEREO]
Baseline=120
TY=0
TZ=0
CV_HD=0
RX_HD=0
RZ_HD=0
CV_VGA=0
RX_VGA=0
RZ_VGA=0
)";

class StereoCalibration : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("graspflow_calib_" + std::to_string(getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  fs::path dir_;
};

TEST_F(StereoCalibration, AZedConfIsReadAtTheResolutionOfTheImages) {
  const std::string conf = write("SN12345.conf", kZedConf);
  StereoRig rig;
  cv::Mat maps[4];
  ASSERT_TRUE(read_stereo_calibration(conf, cv::Size(1280, 720), rig, maps).is_ok());
  EXPECT_NEAR(rig.focal_px, 700, 1);
  EXPECT_NEAR(rig.baseline_m, 0.12, 1e-6);
  EXPECT_EQ(rig.size, cv::Size(1280, 720));
  ASSERT_TRUE(read_stereo_calibration(conf, cv::Size(672, 376), rig, maps).is_ok());
  EXPECT_NEAR(rig.focal_px, 350, 1) << "the VGA section's";
  EXPECT_NE(read_stereo_calibration(conf, cv::Size(1000, 500), rig, maps).message().find("no ZED resolution is 1000x500"),
            std::string::npos);
  const std::string cut = write("SN1.conf", "[LEFT_CAM_HD]\nfx=700\n");
  EXPECT_EQ(read_stereo_calibration(cut, cv::Size(1280, 720), rig, maps).message(), cut + ": missing [LEFT_CAM_HD] cx");
}

TEST_F(StereoCalibration, ARosCameraInfoPairGivesTheBaselineFromTheRightProjection) {
  // camera_calibration's files for the left camera, a CameraInfo message for the right one.
  const std::string left = write("left.yaml", R"(image_width: 640
image_height: 480
camera_name: left
camera_matrix: {rows: 3, cols: 3, data: [500, 0, 320, 0, 500, 240, 0, 0, 1]}
distortion_model: plumb_bob
distortion_coefficients: {rows: 1, cols: 5, data: [0, 0, 0, 0, 0]}
rectification_matrix: {rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}
projection_matrix: {rows: 3, cols: 4, data: [500, 0, 320, 0, 0, 500, 240, 0, 0, 0, 1, 0]}
)");
  const std::string right = write("right.yaml", R"(header: {frame_id: right}
height: 480
width: 640
D: [0, 0, 0, 0, 0]
K: [500, 0, 320, 0, 500, 240, 0, 0, 1]
R: [1, 0, 0, 0, 1, 0, 0, 0, 1]
P: [500, 0, 320, -60, 0, 500, 240, 0, 0, 0, 1, 0]
)");
  StereoRig rig;
  cv::Mat maps[4];
  const Status s = read_stereo_calibration(left + "," + right, {}, rig, maps);
  ASSERT_TRUE(s.is_ok()) << s.message();
  EXPECT_DOUBLE_EQ(rig.focal_px, 500);
  EXPECT_DOUBLE_EQ(rig.baseline_m, 0.12);
  EXPECT_FALSE(maps[0].empty());
  EXPECT_NEAR(maps[0].at<float>(100, 200), 200, 1e-3) << "no distortion, no rotation: the identity map";
  EXPECT_NE(read_stereo_calibration(left + "," + (dir_ / "none.yaml").string(), {}, rig, maps).message().find("none.yaml: no such file"),
            std::string::npos);
}

TEST_F(StereoCalibration, AZedSideBySideVideoIsSplitIntoTheTwoEyesWithTheirRig) {
  const std::string conf = write("SN12345.conf", kZedConf);
  const std::string video = (dir_ / "sbs.avi").string();
  {
    cv::VideoWriter out(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 15, cv::Size(1344, 376));
    ASSERT_TRUE(out.isOpened());
    for (int i = 0; i < 3; ++i) {
      cv::Mat frame(376, 1344, CV_8UC3, cv::Scalar(40, 40, 40));
      frame(cv::Rect(0, 0, 672, 376)).setTo(cv::Scalar(200, 60, 60));  // the left eye: blue
      cv::circle(frame, {300, 180}, 40, cv::Scalar(255, 255, 255), cv::FILLED);
      cv::circle(frame, {672 + 270, 180}, 40, cv::Scalar(255, 255, 255), cv::FILLED);  // 30 px of disparity
      out.write(frame);
    }
  }
  VideoSource source;
  const Contract contract = VideoSource::contract();
  Params p = Params::defaults(contract.params);
  p.set("path", video);
  p.set("side_by_side", true);
  p.set("calibration", conf);
  ASSERT_TRUE(source.open(p).is_ok());
  FrameContext ctx(contract, 0, Clock::now(), {}, nullptr);
  ASSERT_TRUE(source.process(ctx).is_ok());
  const cv::Mat& left = ctx.outputs()[0].get<Image>().bgr;
  const cv::Mat& right = ctx.outputs()[1].get<Image>().bgr;
  const StereoRig& rig = ctx.outputs()[2].get<StereoRig>();
  EXPECT_EQ(left.size(), cv::Size(672, 376));
  EXPECT_GT(left.at<cv::Vec3b>(20, 20)[0], 150) << "the left half is the left eye";
  EXPECT_LT(right.at<cv::Vec3b>(20, 20)[0], 100);
  EXPECT_GT(left.at<cv::Vec3b>(180, 300)[1], 200);
  EXPECT_GT(right.at<cv::Vec3b>(180, 270)[1], 200) << "the disc 30 px to the left in the right eye";
  EXPECT_NEAR(rig.baseline_m, 0.12, 1e-6);
  EXPECT_NEAR(rig.focal_px, 350, 1);

  Params no_calibration = Params::defaults(contract.params);
  no_calibration.set("path", video);
  no_calibration.set("side_by_side", true);
  EXPECT_NE(VideoSource().open(no_calibration).message().find("side_by_side needs a calibration"), std::string::npos);
  Params stray = Params::defaults(contract.params);
  stray.set("path", video);
  stray.set("calibration", conf);
  EXPECT_NE(VideoSource().open(stray).message().find("a calibration is for a side-by-side video"), std::string::npos);
}

TEST_F(StereoCalibration, AStereoFolderTakesAZedConf) {
  fs::create_directories(dir_ / "left");
  fs::create_directories(dir_ / "right");
  for (const char* eye : {"left", "right"})
    cv::imwrite((dir_ / eye / "frame_0000.png").string(), cv::Mat(376, 672, CV_8UC3, cv::Scalar(90, 90, 90)));
  write("SN12345.conf", kZedConf);
  StereoDirSource source;
  Params p = Params::defaults(StereoDirSource::contract().params);
  p.set("dir", dir_.string());
  p.set("calibration", std::string("SN12345.conf"));
  const Status s = source.open(p);
  EXPECT_TRUE(s.is_ok()) << s.message();
}

}  // namespace
}  // namespace graspflow::vision
