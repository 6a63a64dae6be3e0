// publish.lcm, capture.lcm, the statistics channel and the lcm: section, over memq://.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <lcm/lcm-cpp.hpp>
#include <mutex>
#include <thread>
#include <tuple>

#include "bus/lcm_section.h"
#include "bus/stats_publisher.h"
#include "engine/registry.h"
#include "stages/capture/lcm_rgbd.h"
#include "stages/lcm_codec.h"
#include "stages/payload/depth.h"
#include "graspflow_msgs/arm_status_t.hpp"
#include "graspflow_msgs/image_t.hpp"
#include "graspflow_msgs/pipeline_stats_t.hpp"
#include "tests/engine/run_graph.h"
#include "tests/engine/test_stages.h"
#include "tests/lcm/eventually.h"
#include "tests/lcm/lcm_test_support.h"

namespace graspflow {
namespace {

using namespace graspflow::testing;
using namespace std::chrono_literals;

// --- publish.lcm and capture.lcm ------------------------------------------------------------

TEST(PublishLcm, PublishesEachFrameInOrderWithItsSequenceNumberAndSender) {
  const std::string url = "memq://";
  auto opened = bus::LcmBus::open(url);
  ASSERT_TRUE(opened) << opened.message();
  const std::shared_ptr<bus::LcmBus> bus = *opened;
  std::mutex m;
  std::vector<graspflow_msgs::image_t> got;
  auto sub = bus->subscribe<graspflow_msgs::image_t>(
      "TEST_IMAGES", [&](const graspflow_msgs::image_t& msg, const bus::LcmBus::Received&) {
        std::lock_guard lock(m);
        got.push_back(msg);
      });
  auto result = testing::run_text(R"(
graph: pub
lcm: { url: "memq://" }
stages:
  capture: { type: capture.flat_towel, params: { views: 5, width: 160, height: 120 } }
  publish: { type: publish.lcm, in: { in: capture.left }, params: { channel: TEST_IMAGES, encoding: bgr8 } }
)");
  ASSERT_TRUE(result.status.is_ok()) << result.status.message();
  ASSERT_TRUE(eventually([&] {
    std::lock_guard lock(m);
    return got.size() == 5;
  }));
  std::lock_guard lock(m);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(got[i].header.seq, i);
    EXPECT_EQ(got[i].header.sender, "graspflow/pub/publish");
    EXPECT_EQ(got[i].width, 160);
    EXPECT_EQ(got[i].encoding, "bgr8");
  }
}

TEST(PublishLcm, APortTypeNoMessageCarriesFailsTheFrameNamingWhatIsPublishable) {
  auto result = testing::run_text(R"(
graph: pub
lcm: { url: "memq://" }
stages:
  capture: { type: capture.flat_towel, params: { views: 2, width: 160, height: 120 } }
  publish: { type: publish.lcm, in: { in: capture.truth }, params: { channel: X } }
)");
  EXPECT_FALSE(result.status.is_ok());
  EXPECT_NE(result.status.message().find("no LCM message carries this port's type (publishable: image, stereo_rig, "
                                         "frame_info, foreground, corners2d"),
            std::string::npos)
      << result.status.message();
  auto no_channel = testing::run_text(R"(
stages:
  capture: { type: capture.flat_towel, params: { views: 2, width: 160, height: 120 } }
  publish: { type: publish.lcm, in: { in: capture.left } }
)");
  EXPECT_NE(no_channel.status.message().find("publish.lcm needs a channel"), std::string::npos)
      << no_channel.status.message();
}

TEST(CaptureLcm, ReadsTheImagesOfALogInOrderAndNamesABadEvent) {
  const std::string log_path = temp_path("images.lcmlog");
  {
    lcm::LogFile log(log_path, "w");
    ASSERT_TRUE(log.good());
    for (int i = 0; i < 4; ++i) {
      vision::Image image;
      image.bgr = cv::Mat(20, 30, CV_8UC3, cv::Scalar(i * 10, 0, 0));
      auto m = vision::to_message(image, vision::make_header(100 + i, "camera"), "png");
      std::vector<uint8_t> buf(m.getEncodedSize());
      m.encode(buf.data(), 0, static_cast<int>(buf.size()));
      for (const std::string channel : {"OTHER", "CAM"}) {
        lcm::LogEvent ev{};
        ev.eventnum = i;
        ev.timestamp = 1000 * i;
        ev.channel = channel;
        ev.datalen = static_cast<int32_t>(buf.size());
        ev.data = buf.data();
        log.writeEvent(&ev);
      }
    }
    lcm::LogEvent junk{};
    junk.channel = "CAM";
    uint8_t bytes[5] = {1, 2, 3, 4, 5};
    junk.datalen = 5;
    junk.data = bytes;
    log.writeEvent(&junk);
  }
  std::vector<std::string> failures;
  RunOptions options;
  options.on_failure = [&](const std::string& m) { failures.push_back(m); };
  auto result = testing::run_text(R"(
graph: replay
pipeline: { on_error: drop_frame }
stages:
  capture: { type: capture.lcm, params: { log: ")" + log_path + R"(", channel: CAM } }
  publish: { type: publish.lcm, in: { in: capture.image }, params: { channel: SEEN, url: "memq://" } }
)",
                                  options);
  ASSERT_TRUE(result.status.is_ok()) << result.status.message();
  EXPECT_EQ(result.stats.frames_completed, 4u) << "the four images on CAM, not those on OTHER";
  EXPECT_EQ(result.stats.frames_failed, 1u) << "the junk event fails its frame, and is counted";
  EXPECT_EQ(result.stats.stages[1].frames, 4u);
  ASSERT_EQ(failures.size(), 1u);
  EXPECT_NE(failures[0].find("images.lcmlog: event 9 on CAM is not a graspflow_msgs.image_t"), std::string::npos)
      << failures[0];
}

// capture.lcm_stereo pairs the eyes by frame number: a frame whose right image was lost, and
// one whose left image was, are dropped and counted; the rest come in order, with the rig's
// focal length scaled to the images' width. A pair whose eyes differ in size fails its frame,
// named. What the graph publishes of a frame keeps the camera's number for it, gaps and all.
TEST(CaptureLcmStereo, PairsTheEyesByFrameNumberAndDropsTheUnpaired) {
  auto opened = bus::LcmBus::open("memq://");
  ASSERT_TRUE(opened) << opened.message();
  const std::shared_ptr<bus::LcmBus> bus = *opened;
  std::mutex m;
  std::vector<int64_t> published;
  auto sub = bus->subscribe<graspflow_msgs::image_t>(
      "SEEN_LEFT", [&](const graspflow_msgs::image_t& msg, const bus::LcmBus::Received&) {
        std::lock_guard lock(m);
        published.push_back(msg.header.seq);
      });
  const auto image = [](int64_t frame, int width, uint8_t grey) {
    vision::Image im;
    im.bgr = cv::Mat(48, width, CV_8UC3, cv::Scalar::all(grey));
    graspflow_msgs::header_t h;
    h.seq = frame;
    h.sender = "test";
    return vision::to_message(im, h, "bgr8");
  };
  std::atomic<bool> opened_stages{false};
  RunOptions options;
  options.on_opened = [&] { opened_stages = true; };
  std::vector<std::pair<uint64_t, FrameDone::Outcome>> done;
  options.on_frame_done = [&](const FrameDone& d) {
    std::lock_guard lock(m);
    done.emplace_back(d.source_seq, d.outcome);
  };
  std::optional<RunResult> result;
  std::thread run([&] {
    result = testing::run_text(R"(
graph: stereo_pairs
pipeline: { depth: 2, workers: 1, mode: offline, on_error: drop_frame }
lcm: { url: "memq://" }
stages:
  capture: { type: capture.lcm_stereo, params: { left_channel: L, right_channel: R, frames: 3, timeout_s: 5, focal_px: 1632 } }
  keep_info: { type: test.keep, in: { in: capture.info }, params: { log: stereo_info } }
  keep_rig:  { type: test.keep, in: { in: capture.rig }, params: { log: stereo_rig } }
  publish:   { type: publish.lcm, in: { in: capture.left }, params: { channel: SEEN_LEFT, encoding: bgr8 } }
)", options);
  });
  ASSERT_TRUE(eventually([&] { return opened_stages.load(); }, 10s));
  // frame 1 whole; 2 without its right; 3 without its left; 4 whole; 5 with eyes of two sizes; 6 whole
  for (const auto& [channel, frame, width] : std::vector<std::tuple<std::string, int64_t, int>>{
           {"L", 1, 64}, {"R", 1, 64}, {"L", 2, 64}, {"R", 3, 64}, {"L", 4, 64}, {"R", 4, 64},
           {"L", 5, 64}, {"R", 5, 32}, {"L", 6, 64}, {"R", 6, 64}})
    bus->publish(channel, image(frame, width, static_cast<uint8_t>(frame * 10)));
  run.join();
  ASSERT_TRUE(result.has_value());
  ASSERT_TRUE(result->status.is_ok()) << result->status.message();
  EXPECT_EQ(result->stats.frames_failed, 1u) << "frame 5's eyes differ in size";
  std::vector<int> frames;
  for (const Packet& p : testing::PacketLog::get().packets("stereo_info")) frames.push_back(p.get<vision::FrameInfo>().index);
  EXPECT_EQ(frames, (std::vector<int>{1, 4, 6}));
  EXPECT_TRUE(eventually([&] {
    std::lock_guard lock(m);
    return published == std::vector<int64_t>{1, 4, 6};
  }, 5s)) << "published as the camera's frames 1, 4 and 6, not as the graph's 0, 1 and 2";
  {
    std::lock_guard lock(m);
    std::sort(done.begin(), done.end());
    using O = FrameDone::Outcome;
    EXPECT_EQ(done, (std::vector<std::pair<uint64_t, O>>{{1, O::Completed}, {4, O::Completed}, {5, O::Failed}, {6, O::Completed}}))
        << "every pair the graph made, once, by the camera's number";
  }
  const auto rigs = testing::PacketLog::get().packets("stereo_rig");
  ASSERT_FALSE(rigs.empty());
  const auto& rig = rigs.front().get<vision::StereoRig>();
  EXPECT_DOUBLE_EQ(rig.focal_px, 64.0) << "1632 px at 1632 px width, scaled to 64";
  EXPECT_DOUBLE_EQ(rig.cx, 32.0);
  EXPECT_DOUBLE_EQ(rig.baseline_m, 0.1);
}

// capture.lcm_rgbd pairs colour and depth by frame number as capture.lcm_stereo pairs eyes
// (a frame without its colour is dropped); the depth comes in metres with the intrinsics scaled
// to the images' width; a depth of another size than its colour fails its frame, named; and the
// grip is the holding arm's tool, from the status nearest in time to each image, projected
// through the camera's mount.
TEST(CaptureLcmRgbd, PairsColourAndDepthAndProjectsTheHoldingArmsTool) {
  auto opened = bus::LcmBus::open("memq://");
  ASSERT_TRUE(opened) << opened.message();
  const std::shared_ptr<bus::LcmBus> bus = *opened;
  const auto colour = [](int64_t frame, int64_t utime) {
    vision::Image im;
    im.bgr = cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(90));
    graspflow_msgs::header_t h;
    h.seq = frame;
    h.utime = utime;
    h.sender = "test";
    return vision::to_message(im, h, "bgr8");
  };
  const auto depth = [](int64_t frame, int width) {
    graspflow_msgs::image_t m;
    m.header.seq = frame;
    m.width = width;
    m.height = 48;
    m.encoding = "mono16";
    for (int i = 0; i < width * 48; ++i) {
      const uint16_t mm = i == 0 ? 0 : 1250;  // a hole at (0, 0)
      m.data.push_back(static_cast<uint8_t>(mm & 0xff));
      m.data.push_back(static_cast<uint8_t>(mm >> 8));
    }
    m.size = static_cast<int32_t>(m.data.size());
    return m;
  };
  const auto status = [](int64_t utime, double y) {
    graspflow_msgs::arm_status_t m{};
    m.header.utime = utime;
    m.position[0] = 0.4, m.position[1] = y, m.position[2] = 1.0;  // 1 m before the camera, y to its left
    return m;
  };
  std::atomic<bool> opened_stages{false};
  RunOptions options;
  options.on_opened = [&] { opened_stages = true; };
  std::optional<RunResult> result;
  std::thread run([&] {
    result = testing::run_text(R"(
graph: rgbd_pairs
pipeline: { depth: 2, workers: 1, mode: offline, on_error: drop_frame }
lcm: { url: "memq://" }
stages:
  capture:
    type: capture.lcm_rgbd
    params: { color_channel: C, depth_channel: D, frames: 2, timeout_s: 5, grip_channel: ARM, camera_x_m: -0.6, camera_z_m: 1.0 }
  keep_info:  { type: test.keep, in: { in: capture.info }, params: { log: rgbd_info } }
  keep_depth: { type: test.keep, in: { in: capture.depth }, params: { log: rgbd_depth } }
)", options);
  });
  ASSERT_TRUE(eventually([&] { return opened_stages.load(); }, 10s));
  bus->publish("ARM", status(1'000'000, 0.1));
  bus->publish("ARM", status(2'000'000, 0.0));
  // frame 1 whole (near the first status); 2 without its colour; 3 with a depth of another
  // size; 4 whole (near the second status)
  bus->publish("C", colour(1, 1'100'000));
  bus->publish("D", depth(1, 64));
  bus->publish("D", depth(2, 64));
  bus->publish("C", colour(3, 1'500'000));
  bus->publish("D", depth(3, 32));
  bus->publish("C", colour(4, 1'950'000));
  bus->publish("D", depth(4, 64));
  run.join();
  ASSERT_TRUE(result.has_value());
  ASSERT_TRUE(result->status.is_ok()) << result->status.message();
  EXPECT_EQ(result->stats.frames_failed, 1u) << "frame 3's depth is not of its colour's size";
  std::vector<int> frames;
  std::vector<cv::Point2f> grips;
  for (const Packet& p : testing::PacketLog::get().packets("rgbd_info")) {
    const auto& info = p.get<vision::FrameInfo>();
    frames.push_back(info.index);
    ASSERT_EQ(info.grips.size(), 1u) << "frame " << info.index;
    grips.push_back(info.grips[0]);
  }
  ASSERT_EQ(frames, (std::vector<int>{1, 4}));
  // f = 525 px at 640 px width: 52.5 px at 64; 0.1 m to the left at 1 m is 5.25 px left of the middle.
  EXPECT_NEAR(grips[0].x, 32 - 5.25, 1e-3);
  EXPECT_NEAR(grips[0].y, 24, 1e-3);
  EXPECT_NEAR(grips[1].x, 32, 1e-3) << "frame 4 took the status nearest its time";
  const auto depths = testing::PacketLog::get().packets("rgbd_depth");
  ASSERT_FALSE(depths.empty());
  const auto& d = depths.front().get<vision::DepthImage>();
  EXPECT_DOUBLE_EQ(d.fx, 52.5);
  EXPECT_DOUBLE_EQ(d.cx, 32.0);
  EXPECT_FLOAT_EQ(d.metres.at<float>(0, 0), 0.0f) << "a hole stays a hole";
  EXPECT_FLOAT_EQ(d.metres.at<float>(10, 10), 1.25f);
}

// A tool behind the camera or outside its image gives no grip.
TEST(CaptureLcmRgbd, AToolBehindTheCameraOrOutOfViewIsNoGrip) {
  const vision::CameraPose pose = vision::CameraPose::from_body({-0.6, 0, 1.0}, 0, 0, 0);
  EXPECT_TRUE(vision::LcmRgbdCapture::project(pose, {0.4, 0, 1.0}, 52.5, {64, 48}).has_value());
  EXPECT_FALSE(vision::LcmRgbdCapture::project(pose, {-1.6, 0, 1.0}, 52.5, {64, 48}).has_value()) << "behind";
  EXPECT_FALSE(vision::LcmRgbdCapture::project(pose, {0.4, 1.0, 1.0}, 52.5, {64, 48}).has_value()) << "far left";
}

// A mono16 message's rows are little-endian millimetres; one cut short names its size.
TEST(MillimetresFromMessage, ReadsLittleEndianRowsAndRefusesAShortOne) {
  graspflow_msgs::image_t m;
  m.width = 2, m.height = 1, m.encoding = "mono16";
  m.data = {0x34, 0x12, 0x00, 0x00};
  m.size = 4;
  auto mm = vision::millimetres_from_message(m);
  ASSERT_TRUE(mm) << mm.message();
  EXPECT_EQ(mm->at<uint16_t>(0, 0), 0x1234);
  EXPECT_EQ(mm->at<uint16_t>(0, 1), 0);
  m.data.pop_back();
  const auto short_one = vision::millimetres_from_message(m);
  ASSERT_FALSE(short_one);
  EXPECT_NE(short_one.message().find("carries 3 bytes, not 4"), std::string::npos) << short_one.message();
  m.encoding = "bgr8";
  EXPECT_FALSE(vision::millimetres_from_message(m));
}

TEST(StatsChannel, CarriesTheEnginesFiguresPerStageAndEdge) {
  auto opened = bus::LcmBus::open("memq://");
  ASSERT_TRUE(opened) << opened.message();
  const std::shared_ptr<bus::LcmBus> bus = *opened;
  std::mutex m;
  std::vector<graspflow_msgs::pipeline_stats_t> got;
  auto sub = bus->subscribe<graspflow_msgs::pipeline_stats_t>(
      "TEST_STATS", [&](const graspflow_msgs::pipeline_stats_t& s, const bus::LcmBus::Received&) {
        std::lock_guard lock(m);
        got.push_back(s);
      });
  auto graph = testing::graph_from_text(R"(
graph: stats
lcm: { url: "memq://", stats_channel: TEST_STATS, stats_hz: 20 }
stages:
  source: { type: debug.counter, params: { frames: 30 } }
  work:   { type: debug.busy, in: { in: source.out }, params: { ms: 10 } }
)");
  ASSERT_TRUE(graph);
  const auto lcm = bus::LcmSection::of(*graph);
  EXPECT_EQ(lcm.stats_channel, "TEST_STATS");
  Scheduler scheduler(*graph, {});
  {
    bus::StatsPublisher publisher(scheduler, *graph, bus, lcm.stats_channel, lcm.stats_hz);
    scheduler.run();
  }
  ASSERT_TRUE(eventually([&] {
    std::lock_guard lock(m);
    return !got.empty() && got.back().completed == 30;
  }));
  std::lock_guard lock(m);
  EXPECT_GE(got.size(), 3u) << "30 frames of 10 ms at 20 Hz: several while running, and the last";
  const auto& last = got.back();
  EXPECT_EQ(last.graph, "stats");
  ASSERT_EQ(last.num_stages, 2);
  EXPECT_EQ(last.stages[1].name, "work");
  EXPECT_EQ(last.stages[1].type, "debug.busy");
  EXPECT_EQ(last.stages[1].frames, 30);
  EXPECT_GE(last.stages[1].p50_ms, 9.0);
  ASSERT_EQ(last.num_edges, 1);
  EXPECT_EQ(last.edges[0].packets, 30);
}

TEST(GraphFileLcm, TheLcmSectionIsCheckedWithItsLine) {
  auto d = testing::load_errors(R"(
lcm: { url: "memq://", stats_hz: 0, stats_chanel: X }
stages:
  source: { type: debug.counter }
)");
  const std::string text = d.str();
  EXPECT_NE(text.find("test.yaml:2:"), std::string::npos) << text;
  EXPECT_NE(text.find("lcm: no setting 'stats_chanel'; did you mean 'stats_channel'?"), std::string::npos) << text;
  EXPECT_NE(text.find("stats_hz"), std::string::npos) << text;
}

}  // namespace
}  // namespace graspflow
