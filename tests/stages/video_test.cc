// capture.video: a real video file's frames, with the stereo outputs empty.
#include <gtest/gtest.h>

#include <filesystem>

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

TEST(VideoSource, MissingFileIsNamed) {
  VideoSource source;
  Params p = Params::defaults(VideoSource::contract().params);
  p.set("path", std::string("/no/such/video.avi"));
  EXPECT_EQ(source.open(p).message(), "/no/such/video.avi: no such file");
}

}  // namespace
}  // namespace graspflow::vision
