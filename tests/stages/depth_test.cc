// Depth: the Kinect-like sensor model, capture.rgbd_dir's layout and intrinsics forms, and
// segment.depth_cone on a synthetic scene whose truth is exact (a cloth hanging from a grip in
// front of a wall, an arm beside the grip at the cloth's depth, a floor far below).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/registry.h"
#include "sim/depth_sensor.h"
#include "stages/capture/rgbd_dir.h"
#include "stages/opencv_threads.h"
#include "stages/segment/depth_cone.h"
#include "tests/engine/run_graph.h"

namespace graspflow::vision {
namespace {

namespace fs = std::filesystem;

constexpr double kF = 525, kCx = 319.5, kCy = 239.5;  // a Kinect's colour camera at 640x480

/// The true depth of the scene and which pixels see the cloth: a wall at 2.2 m, a cloth (a
/// vertical trapezoid at 1.2 m, 5 cm wide at the grip, 40 cm at its foot 0.7 m below: held at one
/// point, a cloth widens downwards), an arm
/// (a bar 0.4 to 0.1 m left of the grip, at the grip's height and the cloth's depth), a floor
/// 1.7 m below the grip. The grip is at (0, -0.3, 1.2) m: pixel (319.5, 108.25).
struct Scene {
  cv::Mat depth = cv::Mat(480, 640, CV_32F, cv::Scalar(0));
  cv::Mat cloth = cv::Mat(480, 640, CV_8U, cv::Scalar(0));
  cv::Mat arm = cv::Mat(480, 640, CV_8U, cv::Scalar(0));
  cv::Point2f grip{319.5f, static_cast<float>(kCy + kF * -0.3 / 1.2)};
  Scene() {
    for (int v = 0; v < depth.rows; ++v)
      for (int u = 0; u < depth.cols; ++u) {
        const double rx = (u - kCx) / kF, ry = (v - kCy) / kF;  // the ray (rx, ry, 1)
        double z = 2.2;                                       // the wall
        const double floor_y = 1.4;
        if (ry > 0 && floor_y / ry < z) z = floor_y / ry;  // the floor, where it is nearer
        const double x = rx * 1.2, y = ry * 1.2;             // the ray at the cloth's and arm's plane
        const double down = y + 0.3;                         // below the grip
        if (down >= 0 && down <= 0.7 && std::abs(x) <= 0.025 + 0.25 * down) {
          z = 1.2;
          cloth.at<uchar>(v, u) = 255;
        } else if (x >= -0.4 && x <= -0.16 && std::abs(y + 0.3) <= 0.04) {
          z = 1.2;
          arm.at<uchar>(v, u) = 255;
        }
        depth.at<float>(v, u) = static_cast<float>(z);
      }
  }
};

double iou(const cv::Mat& a, const cv::Mat& b) {
  return static_cast<double>(cv::countNonZero(a & b)) / cv::countNonZero(a | b);
}

TEST(DepthSensorModel, NoiseQuantisationRangeAndHolesAreTheKinectsFigures) {
  sim::DepthSensorModel model;
  EXPECT_NEAR(model.sigma(0.8), 0.0015, 0.0001);
  EXPECT_NEAR(model.sigma(1.65), 0.0042, 0.0001);
  cv::Mat flat(200, 200, CV_32F, cv::Scalar(1.65f));
  cv::Mat step = flat.clone();
  step(cv::Rect(100, 0, 100, 200)).setTo(1.2f);  // a near surface on the right half
  const cv::Mat seen = model.measure(step, 7);
  cv::Scalar mean, sd;
  cv::Mat far = seen(cv::Rect(10, 10, 80, 180));
  cv::meanStdDev(far, mean, sd, far > 0);
  EXPECT_NEAR(mean[0], 1.65, 0.001);
  EXPECT_NEAR(sd[0], 0.0042, 0.0008) << "the axial noise at 1.65 m";
  for (int y = 0; y < 200; y += 17)
    EXPECT_EQ(seen.at<float>(y, 99), 0.f) << "the far side of the step is in the near surface's shadow";
  const float v = seen.at<float>(50, 50);
  EXPECT_FLOAT_EQ(v, std::round(v * 1000.f) / 1000.f) << "whole millimetres";
  cv::Mat out_of_range(10, 10, CV_32F, cv::Scalar(5.0f));
  EXPECT_EQ(cv::countNonZero(model.measure(out_of_range, 1)), 0) << "beyond 4.5 m: no reading";
  EXPECT_EQ(cv::countNonZero(model.measure(step, 7) != seen), 0) << "the same for the same seed";
}

TEST(DepthCone, TheClothHangingFromTheGripIsFoundAndTheArmTheWallAndTheFloorAreNot) {
  use_engine_threads_only();  // as the stage does when it opens: OpenCV's own pool stays off
  const Scene scene;
  DepthImage depth;
  depth.metres = sim::DepthSensorModel{}.measure(scene.depth, 3);
  depth.fx = depth.fy = kF;
  depth.cx = kCx;
  depth.cy = kCy;
  const DepthConeSegment::Settings s;
  double confidence = 0;
  const cv::Mat mask = DepthConeSegment::segment(DepthConeSegment::points_of(depth), scene.grip, s, {0, 1, 0}, &confidence);
  ASSERT_FALSE(mask.empty());
  EXPECT_GT(iou(mask, scene.cloth), 0.93);
  EXPECT_EQ(cv::countNonZero(mask & scene.arm), 0) << "the arm is at the cloth's depth but outside the cone";
  EXPECT_GT(confidence, 0.9);
  // A narrower cone cuts the cloth's widening foot: the cone is what decides.
  DepthConeSegment::Settings narrow = s;
  narrow.aperture_deg = 2;
  narrow.grip_radius_m = 0.05;
  const cv::Mat cut = DepthConeSegment::segment(DepthConeSegment::points_of(depth), scene.grip, narrow, {0, 1, 0});
  EXPECT_LT(cv::countNonZero(cut), cv::countNonZero(scene.cloth) / 2);
  // No reading near the grip: no cone, no mask.
  depth.metres(cv::Rect(290, 80, 60, 60)).setTo(0);
  EXPECT_TRUE(DepthConeSegment::segment(DepthConeSegment::points_of(depth), scene.grip, s, {0, 1, 0}).empty());
}

TEST(DepthCone, DownMustBeThreeNumbersWithADirection) {
  DepthConeSegment::Settings s;
  s.down = "0,1";
  EXPECT_EQ(s.down_vector().status().message(), "parameter 'down': '0,1' is not three numbers \"x,y,z\"");
  s.down = "0,0,0";
  EXPECT_EQ(s.down_vector().status().message(), "parameter 'down': '0,0,0' has no direction");
  s.down = "0,2,0";
  EXPECT_FLOAT_EQ((*s.down_vector())[1], 1.f);
}

class RgbdDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("graspflow_rgbd_" + std::to_string(getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_ / "color");
    fs::create_directories(dir_ / "depth");
  }
  void TearDown() override { fs::remove_all(dir_); }
  /// Frames 0..n-1 of the scene, the sensor's reading in millimetres.
  void write_frames(int n) {
    const Scene scene;
    for (int i = 0; i < n; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%04d.png", i);
      cv::Mat color(480, 640, CV_8UC3, cv::Scalar(200, 200, 200));
      color.setTo(cv::Scalar(60, 40, 40), scene.cloth);
      cv::imwrite((dir_ / "color" / name).string(), color);
      cv::Mat mm;
      sim::DepthSensorModel{}.measure(scene.depth, 10 + i).convertTo(mm, CV_16U, 1000.0);
      cv::imwrite((dir_ / "depth" / name).string(), mm);
    }
  }
  void write(const std::string& name, const std::string& text) { std::ofstream(dir_ / name) << text; }
  fs::path dir_;
};

TEST_F(RgbdDir, ReadsEveryIntrinsicsFormThatCamerasAndRosWrite) {
  write("ours.yml", "fx: 525\nfy: 526\ncx: 319.5\ncy: 239.5\nwidth: 640\nheight: 480\n");
  write("ros_calibration.yaml",
        "image_width: 640\nimage_height: 480\ncamera_name: kinect\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
        "  data: [525, 0, 319.5, 0, 526, 239.5, 0, 0, 1]\ndistortion_model: plumb_bob\n");
  write("camera_info.yaml", "header: {frame_id: camera}\nheight: 480\nwidth: 640\nK: [525, 0, 319.5, 0, 526, 239.5, 0, 0, 1]\n");
  write("ros2_camera_info.yaml", "height: 480\nwidth: 640\nk: [525, 0, 319.5, 0, 526, 239.5, 0, 0, 1]\n");
  for (const char* name : {"ours.yml", "ros_calibration.yaml", "camera_info.yaml", "ros2_camera_info.yaml"}) {
    auto k = Intrinsics::read((dir_ / name).string());
    ASSERT_TRUE(k) << name << ": " << k.status().message();
    EXPECT_DOUBLE_EQ(k->fx, 525) << name;
    EXPECT_DOUBLE_EQ(k->fy, 526) << name;
    EXPECT_DOUBLE_EQ(k->cx, 319.5) << name;
    EXPECT_DOUBLE_EQ(k->cy, 239.5) << name;
    EXPECT_EQ(k->width, 640) << name;
  }
  // The shipped real camera's, in the cloth competition's JSON.
  auto zed = Intrinsics::read(std::string(GRASPFLOW_DATA_DIR) + "/real-hanging-cloth/camera_intrinsics.json");
  ASSERT_TRUE(zed) << zed.status().message();
  EXPECT_NEAR(zed->fx, 1048.748, 1e-3);
  EXPECT_EQ(zed->width, 2208);
  write("none.yml", "focal: 3\n");
  EXPECT_NE(Intrinsics::read((dir_ / "none.yml").string()).status().message().find("none.yml: no intrinsics found"),
            std::string::npos);
}

TEST_F(RgbdDir, AGraphSegmentsTheRecordedClothFromDepthOnEveryFrame) {
  write_frames(3);
  write("intrinsics.yml", "fx: 525\nfy: 525\ncx: 319.5\ncy: 239.5\nwidth: 640\nheight: 480\n");
  write("grips.txt", "0 319.5 108.25\n");
  const std::string graph = R"(
stages:
  capture: { type: capture.rgbd_dir, params: { dir: )" + dir_.string() + R"(, grips: )" + (dir_ / "grips.txt").string() + R"( } }
  segment: { type: segment.depth_cone, in: { depth: capture.depth, info: capture.info } }
  cloth:   { type: report.results, in: { in: segment.foreground }, params: { require: true } }
)";
  const RunResult r = testing::run_text(graph);
  ASSERT_TRUE(r.status.is_ok()) << r.status.message();
  EXPECT_EQ(r.stats.frames_completed, 3u);
  ASSERT_EQ(r.reports.size(), 1u);
  const std::string& found = r.reports[0].second;
  EXPECT_NE(found.find("on 3 of 3 frames"), std::string::npos) << found;
  // The mask's share is the cloth's (the wall would be nearly all of the image).
  const Scene scene;
  const double truth = 100.0 * cv::countNonZero(scene.cloth) / static_cast<double>(scene.cloth.total());
  const auto at = found.find("a mask of ");
  ASSERT_NE(at, std::string::npos) << found;
  EXPECT_NEAR(std::stod(found.substr(at + 10)), truth, 0.1 * truth) << found;
}

TEST_F(RgbdDir, ADepthImageThatIsNot16BitIsNamed) {
  write_frames(1);
  write("intrinsics.yml", "fx: 525\nfy: 525\ncx: 319.5\ncy: 239.5\n");
  const auto bad = dir_ / "depth" / "frame_0000.png";
  cv::imwrite(bad.string(), cv::Mat(480, 640, CV_8U, cv::Scalar(100)));
  RgbdDirSource source;
  const Contract contract = RgbdDirSource::contract();
  Params p = Params::defaults(contract.params);
  p.set("dir", dir_.string());
  ASSERT_TRUE(source.open(p).is_ok());
  FrameContext ctx(contract, 0, Clock::now(), {}, nullptr);
  EXPECT_EQ(source.process(ctx).message(),
            bad.string() + ": is not a 16-bit single-channel image: a depth image holds 16-bit depth units "
                           "(millimetres unless depth_unit_mm says otherwise)");
  fs::remove(bad);
  RgbdDirSource unpaired;
  const std::string unpaired_message = unpaired.open(p).message();
  EXPECT_NE(unpaired_message.find("depth"), std::string::npos) << unpaired_message;
}

}  // namespace
}  // namespace graspflow::vision
