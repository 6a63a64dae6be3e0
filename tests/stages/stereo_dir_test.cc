// capture.stereo_dir: a good sequence loads and rectifies; each bad input names its file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "stages/capture/stereo_dir.h"

namespace graspflow::vision {
namespace {

namespace fs = std::filesystem;

class StereoDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("graspflow_stereo_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_ / "left");
    fs::create_directories(dir_ / "right");
    cv::Mat image(120, 160, CV_8UC3, cv::Scalar(40, 200, 40));
    for (int i = 0; i < 3; ++i) {
      cv::imwrite((dir_ / "left" / ("left_" + std::to_string(i) + ".png")).string(), image);
      cv::imwrite((dir_ / "right" / ("right_" + std::to_string(i) + ".png")).string(), image);
    }
    write_rectified_calibration(160, 120);
  }
  void TearDown() override { fs::remove_all(dir_); }

  void write_rectified_calibration(int width, int height, double baseline = 0.1) {
    cv::FileStorage out((dir_ / "calibration.yml").string(), cv::FileStorage::WRITE);
    out << "image_width" << width << "image_height" << height;
    out << "P1" << (cv::Mat_<double>(3, 4) << 200, 0, 80, 0, 0, 200, 60, 0, 0, 0, 1, 0);
    out << "P2" << (cv::Mat_<double>(3, 4) << 200, 0, 80, -200 * baseline, 0, 200, 60, 0, 0, 0, 1, 0);
  }

  Status open_dir(StereoDirSource& source) {
    Params p = Params::defaults(StereoDirSource::contract().params);
    p.set("dir", dir_.string());
    return source.open(p);
  }

  /// The error of the first frame that fails, or of open.
  std::string first_error() {
    StereoDirSource source;
    Status s = open_dir(source);
    if (!s.is_ok()) return s.message();
    for (uint64_t seq = 0; seq < 5; ++seq) {
      FrameContext ctx(contract_, seq, Clock::now(), {}, nullptr);
      Status f = source.process(ctx);
      if (!f.is_ok()) return f.message();
      if (ctx.at_end_of_stream()) break;
    }
    return "";
  }

  fs::path dir_;
  const Contract contract_ = StereoDirSource::contract();  // a FrameContext refers to it
};

TEST_F(StereoDir, GoodSequenceGivesEveryFrameWithTheRig) {
  StereoDirSource source;
  ASSERT_TRUE(open_dir(source).is_ok());
  int frames = 0;
  for (uint64_t seq = 0;; ++seq) {
    FrameContext ctx(contract_, seq, Clock::now(), {}, nullptr);
    ASSERT_TRUE(source.process(ctx).is_ok());
    if (ctx.at_end_of_stream()) break;
    ++frames;
    const auto& rig = ctx.outputs()[2].get<StereoRig>();
    EXPECT_DOUBLE_EQ(rig.focal_px, 200);
    EXPECT_DOUBLE_EQ(rig.baseline_m, 0.1);
    EXPECT_EQ(ctx.outputs()[0].get<Image>().bgr.size(), cv::Size(160, 120));
  }
  EXPECT_EQ(frames, 3);
}

TEST_F(StereoDir, FramesFileGivesTheRotationAndWhereTheGripperHolds) {
  std::ofstream(dir_ / "frames.yml") << "%YAML:1.0\n---\nframes:\n"
                                        "  - { index: 0, rotation_deg: 12., grips: [ 80., 10. ] }\n"
                                        "  - { index: 1, rotation_deg: 24., grips: [ 80., 10., 90., 12. ] }\n";
  StereoDirSource source;
  ASSERT_TRUE(open_dir(source).is_ok());
  const int info_port = contract_.output_index("info");
  std::vector<FrameInfo> infos;
  for (uint64_t seq = 0; seq < 3; ++seq) {
    FrameContext ctx(contract_, seq, Clock::now(), {}, nullptr);
    ASSERT_TRUE(source.process(ctx).is_ok());
    infos.push_back(ctx.outputs()[info_port].get<FrameInfo>());
  }
  EXPECT_DOUBLE_EQ(infos[1].rotation_deg, 24);
  ASSERT_EQ(infos[0].grips.size(), 1u);
  EXPECT_EQ(infos[0].grips[0], cv::Point2f(80, 10));
  ASSERT_EQ(infos[1].grips.size(), 2u);
  EXPECT_EQ(infos[1].grips[1], cv::Point2f(90, 12));
  EXPECT_TRUE(infos[2].grips.empty()) << "frame 2 is not in frames.yml";

  std::ofstream(dir_ / "frames.yml") << "%YAML:1.0\n---\nframes:\n  - { index: 0, grips: [ 80., 10., 90. ] }\n";
  EXPECT_NE(first_error().find("frames.yml: frame 0: grips must be x, y pairs"), std::string::npos) << first_error();
}

TEST_F(StereoDir, UnrectifiedCalibrationIsRectifiedOnce) {
  cv::FileStorage out((dir_ / "calibration.yml").string(), cv::FileStorage::WRITE);
  out << "image_width" << 160 << "image_height" << 120;
  const cv::Mat K = (cv::Mat_<double>(3, 3) << 200, 0, 80, 0, 200, 60, 0, 0, 1);
  out << "K1" << K << "D1" << cv::Mat::zeros(1, 5, CV_64F) << "K2" << K << "D2" << cv::Mat::zeros(1, 5, CV_64F);
  out << "R" << cv::Mat::eye(3, 3, CV_64F) << "T" << (cv::Mat_<double>(3, 1) << -0.12, 0, 0);
  out.release();
  StereoDirSource source;
  ASSERT_TRUE(open_dir(source).is_ok()) << first_error();
  FrameContext ctx(contract_, 0, Clock::now(), {}, nullptr);
  ASSERT_TRUE(source.process(ctx).is_ok());
  EXPECT_NEAR(ctx.outputs()[2].get<StereoRig>().baseline_m, 0.12, 1e-9);
}

TEST_F(StereoDir, MissingFolder) {
  fs::remove_all(dir_ / "right");
  EXPECT_EQ(first_error(), (dir_ / "right").string() + ": no such folder");
}

TEST_F(StereoDir, MissingCalibration) {
  fs::remove(dir_ / "calibration.yml");
  EXPECT_EQ(first_error(), (dir_ / "calibration.yml").string() + ": cannot open the calibration");
}

TEST_F(StereoDir, CountsThatDiffer) {
  cv::imwrite((dir_ / "left" / "left_3.png").string(), cv::Mat(120, 160, CV_8UC3, cv::Scalar::all(0)));
  EXPECT_EQ(first_error(), dir_.string() + ": 4 left images but 3 right images");
}

TEST_F(StereoDir, NumbersThatDoNotPairUp) {
  fs::rename(dir_ / "right" / "right_2.png", dir_ / "right" / "right_7.png");
  EXPECT_EQ(first_error(), (dir_ / "left" / "left_2.png").string() +
                               ": has no right image of the same number (the next right one is " +
                               (dir_ / "right" / "right_7.png").string() + ")");
}

TEST_F(StereoDir, TruncatedImage) {
  const auto path = dir_ / "left" / "left_1.png";
  const auto size = fs::file_size(path);
  fs::resize_file(path, size / 2);
  EXPECT_EQ(first_error(), path.string() + ": is truncated (no PNG IEND chunk at its end)");
}

TEST_F(StereoDir, UnreadableImage) {
  const auto path = dir_ / "right" / "right_0.png";
  std::ofstream(path) << "this is not an image at all";
  EXPECT_EQ(first_error(), path.string() + ": is neither PNG nor JPEG");
}

TEST_F(StereoDir, ImageOfAnotherSizeThanTheCalibration) {
  write_rectified_calibration(320, 240);
  EXPECT_EQ(first_error(),
            (dir_ / "left" / "left_0.png").string() + ": is 160x120 but the calibration is for 320x240");
}

TEST_F(StereoDir, CalibrationWithAMissingKey) {
  cv::FileStorage out((dir_ / "calibration.yml").string(), cv::FileStorage::WRITE);
  out << "image_width" << 160 << "image_height" << 120;
  out << "K1" << cv::Mat::eye(3, 3, CV_64F);
  out.release();
  EXPECT_EQ(first_error(), (dir_ / "calibration.yml").string() + ": missing 'K2'");
}

TEST_F(StereoDir, CalibrationWhoseMatrixIsCutShortNamesTheFile) {
  std::ofstream((dir_ / "calibration.yml").string())
      << "%YAML:1.0\n---\nimage_width: 160\nimage_height: 120\nP1: !!opencv-matrix\n   rows: 3\n   cols: 4\n"
         "   dt: d\n   data: [ 200., 0., 80. ]\n";
  const std::string error = first_error();
  EXPECT_EQ(error.rfind((dir_ / "calibration.yml").string() + ": a value OpenCV cannot read", 0), 0u) << error;
}

TEST_F(StereoDir, CalibrationWithANegativeBaseline) {
  write_rectified_calibration(160, 120, -0.1);
  EXPECT_EQ(first_error(), (dir_ / "calibration.yml").string() +
                               ": the focal length and baseline must be positive (left camera first)");
}

TEST_F(StereoDir, FrameMetadataGivesTheRotation) {
  std::ofstream(dir_ / "frames.yml") << "%YAML:1.0\nframes:\n  - { index: 1, rotation_deg: 12 }\n";
  StereoDirSource source;
  ASSERT_TRUE(open_dir(source).is_ok());
  for (uint64_t seq = 0; seq < 2; ++seq) {
    FrameContext ctx(contract_, seq, Clock::now(), {}, nullptr);
    ASSERT_TRUE(source.process(ctx).is_ok());
    const auto& info = ctx.outputs()[3].get<FrameInfo>();
    EXPECT_EQ(info.has_rotation, seq == 1);
    if (seq == 1) {
      EXPECT_DOUBLE_EQ(info.rotation_deg, 12);
    }
  }
}

}  // namespace
}  // namespace graspflow::vision
