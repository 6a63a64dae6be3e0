// capture.video: a real video file's frames, with the stereo outputs empty; a file cut short
// fails at the frame where it ends; start_frame and start_s begin part-way.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <opencv2/videoio.hpp>

#include "stages/capture/video.h"
#include "stages/payload/image.h"

namespace graspflow::vision {
namespace {

TEST(VideoSource, ReadsEveryFrameAndLeavesTheStereoOutputsEmpty) {
  const auto path = std::filesystem::temp_directory_path() / ("graspflow_" + std::to_string(getpid()) + ".avi");
  {
    cv::VideoWriter out(path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(160, 120));
    ASSERT_TRUE(out.isOpened());
    for (int i = 0; i < 7; ++i) out.write(cv::Mat(120, 160, CV_8UC3, cv::Scalar(i * 30, 100, 50)));
  }
  VideoSource source;
  const Contract contract = VideoSource::contract();
  Params p = Params::defaults(contract.params);
  p.set("path", path.string());
  ASSERT_TRUE(source.open(p).is_ok());
  int frames = 0;
  for (uint64_t seq = 0;; ++seq) {
    FrameContext ctx(contract, seq, Clock::now(), {}, nullptr);
    ASSERT_TRUE(source.process(ctx).is_ok());
    if (ctx.at_end_of_stream()) break;
    EXPECT_EQ(ctx.outputs()[0].get<Image>().bgr.size(), cv::Size(160, 120));
    EXPECT_TRUE(ctx.outputs()[1].empty());  // right
    EXPECT_TRUE(ctx.outputs()[2].empty());  // rig
    EXPECT_EQ(ctx.outputs()[3].get<FrameInfo>().index, frames);
    ++frames;
  }
  EXPECT_EQ(frames, 7);
  std::filesystem::remove(path);
}

/// A 40-frame MJPG video at 10 frames/s whose frame i has blue level 5 i, written by OpenCV.
std::filesystem::path write_video(const std::string& name) {
  const auto path = std::filesystem::temp_directory_path() / ("graspflow_" + std::to_string(getpid()) + name);
  cv::VideoWriter out(path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(160, 120));
  EXPECT_TRUE(out.isOpened());
  for (int i = 0; i < 40; ++i) out.write(cv::Mat(120, 160, CV_8UC3, cv::Scalar(i * 5, 100, 50)));
  return path;
}

/// The first `fraction` of a file's bytes, as a download or a copy cut short leaves it.
std::filesystem::path truncated_copy(const std::filesystem::path& from, double fraction) {
  std::ifstream in(from, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto to = from;
  to.replace_filename("cut_" + from.filename().string());
  std::ofstream(to, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size() * fraction));
  return to;
}

struct Read {
  std::vector<int> indices;  // FrameInfo.index of each frame sent
  std::vector<int> blue;     // the first pixel's blue level
  Status end = Status::ok();
};

Read read_all(const Params& p) {
  VideoSource source;
  const Contract contract = VideoSource::contract();  // a FrameContext keeps a reference to it
  Read r;
  r.end = source.open(p);
  if (!r.end.is_ok()) return r;
  for (uint64_t seq = 0; seq < 1000; ++seq) {
    FrameContext ctx(contract, seq, Clock::now(), {}, nullptr);
    r.end = source.process(ctx);
    if (!r.end.is_ok() || ctx.at_end_of_stream()) break;
    r.indices.push_back(ctx.outputs()[3].get<FrameInfo>().index);
    r.blue.push_back(ctx.outputs()[0].get<Image>().bgr.at<cv::Vec3b>(0, 0)[0]);
    EXPECT_EQ(ctx.source_seq(), static_cast<uint64_t>(r.indices.back()));
  }
  return r;
}

Params video_params(const std::filesystem::path& path) {
  Params p = Params::defaults(VideoSource::contract().params);
  p.set("path", path.string());
  return p;
}

TEST(VideoSource, ATruncatedFileFailsAtTheFrameWhereItEndsAfterSendingTheOnesBefore) {
  const auto whole = write_video(".avi");
  const auto cut = truncated_copy(whole, 0.6);
  const Read r = read_all(video_params(cut));
  ASSERT_FALSE(r.end.is_ok());
  const int got = static_cast<int>(r.indices.size());
  EXPECT_GT(got, 10);
  EXPECT_LT(got, 40);
  EXPECT_EQ(r.end.message(), cut.string() + ": read " + std::to_string(got) +
                                 " of 40 frames: the file is truncated or corrupt at frame " + std::to_string(got));
  // Told to tolerate it: the same frames, then a clean end.
  Params p = video_params(cut);
  p.set("allow_truncated", true);
  const Read tolerated = read_all(p);
  EXPECT_TRUE(tolerated.end.is_ok()) << tolerated.end.message();
  EXPECT_EQ(tolerated.indices.size(), r.indices.size());
  std::filesystem::remove(whole);
  std::filesystem::remove(cut);
}

TEST(VideoSource, StartFrameAndStartSecondsBeginPartWayWithTheFilesFrameNumbers) {
  const auto path = write_video(".avi");
  Params p = video_params(path);
  p.set("start_frame", int64_t{30});
  const Read r = read_all(p);
  ASSERT_TRUE(r.end.is_ok()) << r.end.message();
  ASSERT_EQ(r.indices.size(), 10u);
  EXPECT_EQ(r.indices.front(), 30);
  EXPECT_EQ(r.indices.back(), 39);
  EXPECT_NEAR(r.blue.front(), 150, 6) << "frame 30's own picture, not the first one's";

  Params by_time = video_params(path);
  by_time.set("start_s", 2.5);  // 10 frames/s
  const Read t = read_all(by_time);
  ASSERT_FALSE(t.indices.empty());
  EXPECT_EQ(t.indices.front(), 25);

  Params past = video_params(path);
  past.set("start_frame", int64_t{40});
  EXPECT_EQ(read_all(past).end.message(),
            path.string() + ": starts at frame 40, past its end: it declares 40 frames (0 to 39)");
  Params both = video_params(path);
  both.set("start_frame", int64_t{3});
  both.set("start_s", 1.0);
  EXPECT_EQ(read_all(both).end.message(), "start_frame and start_s both given: say where to begin once");
  std::filesystem::remove(path);
}

TEST(VideoSource, AnMp4CutBeforeItsIndexIsRefusedAtOpen) {
  const auto path = std::filesystem::temp_directory_path() / ("graspflow_" + std::to_string(getpid()) + ".mp4");
  {
    cv::VideoWriter out(path.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 10, cv::Size(160, 120));
    if (!out.isOpened()) GTEST_SKIP() << "no mp4v encoder in this OpenCV";
    for (int i = 0; i < 20; ++i) out.write(cv::Mat(120, 160, CV_8UC3, cv::Scalar(i * 5, 100, 50)));
  }
  const auto cut = truncated_copy(path, 0.5);
  const Read r = read_all(video_params(cut));
  EXPECT_NE(r.end.message().find(cut.string() + ": FFmpeg cannot read it as a video"), std::string::npos)
      << r.end.message();
  std::filesystem::remove(path);
  std::filesystem::remove(cut);
}

TEST(VideoSource, MissingFileIsNamed) {
  VideoSource source;
  Params p = Params::defaults(VideoSource::contract().params);
  p.set("path", std::string("/no/such/video.avi"));
  EXPECT_EQ(source.open(p).message(), "/no/such/video.avi: no such file");
}

}  // namespace
}  // namespace graspflow::vision
