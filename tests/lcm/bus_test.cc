// LCM pieces inside one process (memq://): signing, key files, the message codecs, publish.lcm,
// capture.lcm on a log, the statistics channel, the command guard, grasp.filter's checks and
// the simulated backends. The real processes over loopback are in drivers_test.cc.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include <lcm/lcm-cpp.hpp>

#include "bus/bus.h"
#include "bus/lcm_section.h"
#include "bus/signing.h"
#include "bus/stats_publisher.h"
#include "drivers/arm/simulated_arm.h"
#include "drivers/common/guard.h"
#include "drivers/gripper/simulated_gripper.h"
#include "engine/registry.h"
#include "graspflow_msgs/arm_command_t.hpp"
#include "graspflow_msgs/pipeline_stats_t.hpp"
#include "stages/act/grasp.h"
#include "stages/grasp/filter.h"
#include "stages/lcm_codec.h"
#include "tests/engine/run_graph.h"
#include "tests/lcm/eventually.h"

namespace graspflow {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

/// This process's scratch folder, removed when the tests end.
fs::path scratch() { return fs::temp_directory_path() / ("graspflow_bus_" + std::to_string(getpid())); }

class ScratchFolder : public ::testing::Environment {
 public:
  void SetUp() override { fs::create_directories(scratch()); }
  void TearDown() override { fs::remove_all(scratch()); }
};
const auto* const g_scratch = ::testing::AddGlobalTestEnvironment(new ScratchFolder);

std::string temp_path(const std::string& name) {
  return (scratch() / (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" + name))
      .string();
}

std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = temp_path(name);
  std::ofstream(path) << text;
  return path;
}

bus::CommandKey test_key(uint8_t fill = 7) { return bus::CommandKey(std::vector<uint8_t>(32, fill)); }

graspflow_msgs::arm_command_t a_command() {
  graspflow_msgs::arm_command_t c{};
  c.header.seq = 3;
  c.header.utime = bus::now_utime();
  c.header.sender = "test";
  c.command_seq = 10;
  c.action = "move";
  c.phase = "approach";
  c.position[0] = 0.5;
  c.position[2] = 1.0;
  c.max_speed = 0.2;
  return c;
}

using graspflow::testing::eventually;

// --- signing ----------------------------------------------------------------------------------

TEST(Signing, ASignedCommandVerifiesAndAnyChangedFieldDoesNot) {
  const auto key = test_key();
  auto c = a_command();
  EXPECT_TRUE(bus::unsigned_command(c));
  key.sign(c);
  EXPECT_FALSE(bus::unsigned_command(c));
  EXPECT_TRUE(key.verify(c));

  auto moved = c;
  moved.position[0] += 1e-9;
  EXPECT_FALSE(key.verify(moved));
  auto renumbered = c;
  renumbered.command_seq += 1;
  EXPECT_FALSE(key.verify(renumbered));
  auto resent = c;
  resent.header.utime += 1;
  EXPECT_FALSE(key.verify(resent));
  EXPECT_FALSE(test_key(8).verify(c)) << "another key must not verify it";
}

TEST(Signing, KeyFilesAreCheckedWithTheFileAndPlace) {
  const auto missing = bus::CommandKey::load(temp_path("missing"));
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.message().find("cannot read the key file"), std::string::npos) << missing.message();
  const auto short_key = bus::CommandKey::load(write_file("short", "abcd\n"));
  ASSERT_FALSE(short_key);
  EXPECT_NE(short_key.message().find(":1: the key has 2 bytes; at least 32"), std::string::npos) << short_key.message();
  const auto bad = bus::CommandKey::load(write_file("bad", std::string(30, 'a') + "zz" + std::string(32, 'a')));
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.message().find(":1:31: not a hexadecimal digit"), std::string::npos) << bad.message();

  const std::string text = bus::CommandKey::generate_file_text();
  EXPECT_EQ(text.size(), 65u);
  EXPECT_NE(text, bus::CommandKey::generate_file_text());
  auto key = bus::CommandKey::load(write_file("good", text));
  ASSERT_TRUE(key) << key.message();
  auto c = a_command();
  key->sign(c);
  EXPECT_TRUE(key->verify(c));
}

// --- codecs -----------------------------------------------------------------------------------

TEST(Codec, ImagesComeBackPixelForPixelInPngAndBgr8) {
  vision::Image image;
  image.bgr = cv::Mat(31, 47, CV_8UC3);
  cv::randu(image.bgr, 0, 255);
  for (const std::string enc : {"png", "bgr8"}) {
    const auto m = vision::to_message(image, vision::make_header(5, "t"), enc);
    EXPECT_EQ(m.size, static_cast<int>(m.data.size()));
    auto back = vision::from_message(m);
    ASSERT_TRUE(back) << enc << ": " << back.message();
    EXPECT_EQ(cv::norm(back->bgr, image.bgr, cv::NORM_INF), 0) << enc;
  }
  auto bad = vision::to_message(image, vision::make_header(5, "t"), "bgr8");
  bad.data.pop_back();
  const auto short_data = vision::from_message(bad);
  ASSERT_FALSE(short_data);
  EXPECT_NE(short_data.message().find("carries 4370 bytes, not 4371"), std::string::npos) << short_data.message();
  bad.encoding = "yuv";
  const auto unknown = vision::from_message(bad);
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.message().find("unknown encoding 'yuv'"), std::string::npos) << unknown.message();
}

TEST(Codec, CornersAndGraspPlansKeepEveryField) {
  vision::Corners2D corners(1);
  corners[0].tip = {10, 20};
  corners[0].ray_a = {1, 0};
  corners[0].ray_b = {0, 1};
  corners[0].size = 33;
  corners[0].inliers = 44;
  const auto m = vision::to_message(corners, vision::make_header(9, "me"));
  EXPECT_EQ(m.header.seq, 9);
  EXPECT_EQ(m.header.sender, "me");
  EXPECT_NEAR(static_cast<double>(m.header.utime), static_cast<double>(bus::now_utime()), 5e6);
  const auto back = vision::from_message(m);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].tip, corners[0].tip);
  EXPECT_EQ(back[0].inliers, 44);

  vision::GraspCandidates grasps(2);
  grasps[1].feasible = true;
  grasps[1].checked = true;
  grasps[0].rejected_because = "table: ...";
  grasps[1].base_position = {1, 2, 3};
  const auto plan = vision::to_message(grasps, vision::make_header(1, "me"));
  ASSERT_EQ(plan.num_candidates, 2);
  EXPECT_EQ(plan.candidates[0].rejected_because, "table: ...");
  EXPECT_TRUE(plan.candidates[1].feasible);
  EXPECT_EQ(plan.candidates[1].base_position[2], 3);
}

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
  publish: { type: publish.lcm, in: { in: capture.rig }, params: { channel: X } }
)");
  EXPECT_FALSE(result.status.is_ok());
  EXPECT_NE(result.status.message().find("no LCM message carries this port's type (publishable: image, corners2d"),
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

// --- the command guard ------------------------------------------------------------------------

TEST(CommandGuard, RejectsUnsignedForgedStaleFutureReplayedAndPlannerLostCommands) {
  auto opened = bus::LcmBus::open("memq://");
  ASSERT_TRUE(opened) << opened.message();
  const std::shared_ptr<bus::LcmBus> bus = *opened;
  std::mutex m;
  std::vector<graspflow_msgs::rejection_t> published;
  auto sub = bus->subscribe<graspflow_msgs::rejection_t>(
      "TEST_REJECTED", [&](const graspflow_msgs::rejection_t& r, const bus::LcmBus::Received&) {
        std::lock_guard lock(m);
        published.push_back(r);
      });
  drivers::CommandGuard guard("test-driver", bus, "TEST_REJECTED", test_key(), {0.5, 0.05});
  const auto key = test_key();

  auto c = a_command();
  EXPECT_EQ(guard.screen(c, true).reason(), "unsigned");
  test_key(9).sign(c);
  EXPECT_EQ(guard.screen(c, true).reason(), "forged");
  c.header.utime = bus::now_utime() - 2'000'000;
  key.sign(c);
  EXPECT_EQ(guard.screen(c, true).reason(), "stale");
  c.header.utime = bus::now_utime() + 2'000'000;
  key.sign(c);
  EXPECT_EQ(guard.screen(c, true).reason(), "future");
  c.header.utime = bus::now_utime();
  key.sign(c);
  EXPECT_EQ(guard.screen(c, false).reason(), "planner_lost");
  EXPECT_TRUE(guard.screen(c, true).is_ok());
  guard.accept(c.header, c.command_seq);
  EXPECT_EQ(guard.screen(c, true).reason(), "replayed") << "the same command again";
  c.command_seq -= 1;
  key.sign(c);
  EXPECT_EQ(guard.screen(c, true).reason(), "replayed") << "an older one";
  c.command_seq += 2;
  key.sign(c);
  EXPECT_TRUE(guard.screen(c, true).is_ok());
  c.header.sender = "another planner";
  c.command_seq = 1;
  key.sign(c);
  EXPECT_TRUE(guard.screen(c, true).is_ok()) << "sequence numbers are per sender";

  EXPECT_EQ(guard.reject(c.header, 5, "CH", "stale", "old"), 1);
  EXPECT_EQ(guard.reject(c.header, 6, "CH", "stale", "old"), 2);
  EXPECT_EQ(guard.rejected(), 2);
  EXPECT_EQ(guard.accepted(), 1);
  ASSERT_TRUE(eventually([&] {
    std::lock_guard lock(m);
    return published.size() == 2;
  }));
  std::lock_guard lock(m);
  EXPECT_EQ(published[1].reason, "stale");
  EXPECT_EQ(published[1].rejected_total, 2);
  EXPECT_EQ(published[1].command_seq, 6);
  EXPECT_EQ(published[1].command_sender, "another planner");
}

// --- grasp.filter -----------------------------------------------------------------------------

std::unique_ptr<vision::GraspFilter> make_filter() {
  const StageType* t = StageRegistry::global().find("grasp.filter");
  Params p = Params::defaults(t->contract.params);
  auto f = std::make_unique<vision::GraspFilter>();
  EXPECT_TRUE(f->open(p).is_ok());
  return f;
}

/// A grasp 1 m in front of the camera, approaching straight ahead, in the default base frame
/// (camera 0.6 m behind the base, 1 m up): base (0.4, 0, 1.0).
vision::GraspCandidate straight_ahead(double camera_y = 0) {
  vision::GraspCandidate g;
  g.position = {0, camera_y, 1.0};
  g.approach = {0, 0, 1};
  g.closing = {1, 0, 0};
  const auto pose = vision::CameraPose::from_body({-0.6, 0, 1.0}, 0, 0, 0);
  g.base_position = pose.point(g.position);
  g.base_approach = pose.direction(g.approach);
  g.base_closing = pose.direction(g.closing);
  return g;
}

vision::PointCloud flat_cloth(double depth) {
  vision::PointCloud cloud;
  cloud.xyz = cv::Mat(200, 200, CV_32FC3);
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 200; ++x)
      cloud.xyz.at<cv::Vec3f>(y, x) = cv::Vec3f((x - 100) * 0.002f, (y - 100) * 0.002f, static_cast<float>(depth));
  return cloud;
}

TEST(GraspFilter, PutsTheCameraInTheBaseFrameAsREP103Does) {
  const auto pose = vision::CameraPose::from_body({-0.6, 0, 1.0}, 0, 0, 0);
  const cv::Vec3d ahead = pose.point({0, 0, 1}), right = pose.direction({1, 0, 0}), down = pose.direction({0, 1, 0});
  EXPECT_NEAR(cv::norm(ahead - cv::Vec3d(0.4, 0, 1.0)), 0, 1e-12);
  EXPECT_NEAR(cv::norm(right - cv::Vec3d(0, -1, 0)), 0, 1e-12);
  EXPECT_NEAR(cv::norm(down - cv::Vec3d(0, 0, -1)), 0, 1e-12);
  const auto yawed = vision::CameraPose::from_body({0, 0, 0}, 0, 0, M_PI / 2);
  EXPECT_NEAR(cv::norm(yawed.direction({0, 0, 1}) - cv::Vec3d(0, 1, 0)), 0, 1e-12);
}

TEST(GraspFilter, AClearGraspOnFlatClothIsFeasible) {
  const auto f = make_filter();
  const auto cloud = flat_cloth(1.0);
  EXPECT_TRUE(f->check(straight_ahead(), &cloud, nullptr, nullptr).is_ok());
}

TEST(GraspFilter, ClothBetweenTheGripperAndTheGraspIsACollision) {
  const auto f = make_filter();
  auto cloud = flat_cloth(1.0);
  // A fold hanging 5 cm in front of the grasped layer, where a finger comes through.
  const cv::Rect fold(114, 95, 8, 10);
  for (int y = fold.y; y < fold.br().y; ++y)
    for (int x = fold.x; x < fold.br().x; ++x)
      cloud.xyz.at<cv::Vec3f>(y, x) = cv::Vec3f((x - 100) * 0.002f, (y - 100) * 0.002f, 0.95f);
  const std::string why = f->check(straight_ahead(), &cloud, nullptr, nullptr).message();
  EXPECT_EQ(why.rfind("cloth: the finger meets the cloth", 0), 0u) << why;
  // The same points only count when they are on the foreground and stereo is sure of them.
  vision::Foreground fg;
  fg.mask = cv::Mat(200, 200, CV_8U, cv::Scalar(255));
  fg.mask(fold).setTo(0);
  EXPECT_TRUE(f->check(straight_ahead(), &cloud, &fg, nullptr).is_ok());
  cloud.confidence = cv::Mat(200, 200, CV_32F, cv::Scalar(1.0f));
  cloud.confidence(fold).setTo(0.1f);
  EXPECT_TRUE(f->check(straight_ahead(), &cloud, nullptr, nullptr).is_ok());
}

TEST(GraspFilter, OutsideTheWorkspaceOrBelowTheTableIsInfeasible) {
  const auto f = make_filter();
  auto far = straight_ahead();
  far.base_position[0] = 1.5;
  EXPECT_EQ(f->check(far, nullptr, nullptr, nullptr).message().rfind("workspace: the grasp point's x = 1.500 m", 0), 0u)
      << f->check(far, nullptr, nullptr, nullptr).message();
  auto low = straight_ahead();
  low.base_position[2] = 0.31;  // inside the workspace, but the fingers reach below z = 0.3 ...
  const StageType* t = StageRegistry::global().find("grasp.filter");
  Params p = Params::defaults(t->contract.params);
  p.set("table_z_m", 0.3);
  p.set("workspace_min_z_m", 0.0);
  vision::GraspFilter on_table;
  ASSERT_TRUE(on_table.open(p).is_ok());
  EXPECT_EQ(on_table.check(low, nullptr, nullptr, nullptr).message().rfind("table:", 0), 0u)
      << on_table.check(low, nullptr, nullptr, nullptr).message();
  low.base_position[2] = 0.40;
  EXPECT_TRUE(on_table.check(low, nullptr, nullptr, nullptr).is_ok());
}

TEST(Collision, BoxesMeetOnlyWhenTheyOverlap) {
  vision::Box a, b;
  a.half = b.half = {0.5, 0.5, 0.5};
  b.center = {0.99, 0, 0};
  EXPECT_TRUE(vision::intersects(a, b));
  b.center = {1.01, 0, 0};
  EXPECT_FALSE(vision::intersects(a, b));
  // Turned 45 degrees about z, b's corner reaches 0.707 towards a: apart at 1.21, overlapping at 1.19.
  const double c = std::cos(M_PI / 4), s = std::sin(M_PI / 4);
  b.axes = cv::Matx33d(c, -s, 0, s, c, 0, 0, 0, 1);
  b.center = {1.21, 0, 0};
  EXPECT_FALSE(vision::intersects(a, b));
  b.center = {1.19, 0, 0};
  EXPECT_TRUE(vision::intersects(a, b));
}

// --- act.grasp's orientation and the simulated backends ---------------------------------------

TEST(GraspActor, ToolOrientationRebuildsTheApproachAndClosingAxes) {
  const cv::Vec3d approach = cv::normalize(cv::Vec3d(1, 0.2, -0.3)), closing = cv::normalize(cv::Vec3d(0, 0.3, 0.2));
  const cv::Vec3d y = cv::normalize(closing - closing.dot(approach) * approach);
  const cv::Vec3d rpy = vision::GraspActor::tool_rpy(approach, y);
  const double cr = std::cos(rpy[0]), sr = std::sin(rpy[0]), cp = std::cos(rpy[1]), sp = std::sin(rpy[1]),
               cy = std::cos(rpy[2]), sy = std::sin(rpy[2]);
  const cv::Vec3d z_axis(cy * sp * cr + sy * sr, sy * sp * cr - cy * sr, cp * cr);
  const cv::Vec3d y_axis(cy * sp * sr - sy * cr, sy * sp * sr + cy * cr, cp * sr);
  EXPECT_NEAR(cv::norm(z_axis - approach), 0, 1e-9);
  EXPECT_NEAR(cv::norm(y_axis - y), 0, 1e-9);
}

TEST(SimulatedArm, ReachesItsGoalWithinItsSpeedAndAccelerationLimits) {
  drivers::ArmDynamics dyn;
  dyn.max_speed = 0.4;
  dyn.max_accel = 1.0;
  drivers::SimulatedArm arm({{0, 0, 0}, {0, 0, 0}}, dyn);
  arm.move_to({{0.5, 0, 0}, {0, 0, 0.5}}, 1.0);  // asks for more speed than the arm allows
  double t = 0, prev_speed = 0, top = 0;
  while (arm.state().moving && t < 10) {
    arm.step(0.002);
    t += 0.002;
    const double v = arm.state().speed;
    top = std::max(top, v);
    EXPECT_LE(v, 0.4 + 1e-9);
    EXPECT_LE(v - prev_speed, 1.0 * 0.002 + 1e-9);
    prev_speed = v;
  }
  EXPECT_NEAR(arm.state().pose.position[0], 0.5, 1e-9);
  EXPECT_NEAR(arm.state().pose.rpy[2], 0.5, 1e-3);
  EXPECT_NEAR(top, 0.4, 1e-6);
  // 0.4 s each to speed up and to brake (0.08 m each), 0.34 m cruising at 0.4 m/s (0.85 s):
  // 1.65 s in all.
  EXPECT_NEAR(t, 1.65, 0.02);
}

TEST(SimulatedArm, HoldBrakesToAStopShortOfTheGoal) {
  drivers::SimulatedArm arm({{0, 0, 0}, {0, 0, 0}}, {});
  arm.move_to({{1, 0, 0}, {0, 0, 0}}, 0.5);
  for (int i = 0; i < 250; ++i) arm.step(0.002);
  arm.hold();
  for (int i = 0; i < 1000; ++i) arm.step(0.002);
  const auto s = arm.state();
  EXPECT_EQ(s.speed, 0);
  EXPECT_FALSE(s.moving);
  EXPECT_LT(s.pose.position[0], 0.5);
  EXPECT_EQ(s.goal.position[0], s.pose.position[0]);
}

TEST(SimulatedGripper, ClosingOnClothHoldsItWithTheCommandedForce) {
  drivers::SimulatedGripper gripper(0.08, 0.004);
  gripper.move_to(0.0, 15, 0.05);
  for (int i = 0; i < 1000; ++i) gripper.step(0.002);
  auto s = gripper.state();
  EXPECT_TRUE(s.holding);
  EXPECT_FALSE(s.moving);
  EXPECT_NEAR(s.width_m, 0.004, 1e-9);
  EXPECT_EQ(s.force_n, 15);
  gripper.move_to(0.06, 0, 0.05);
  for (int i = 0; i < 1000; ++i) gripper.step(0.002);
  s = gripper.state();
  EXPECT_FALSE(s.holding);
  EXPECT_NEAR(s.width_m, 0.06, 1e-9);

  drivers::SimulatedGripper empty(0.08, 0.0);
  empty.move_to(0.0, 15, 0.05);
  for (int i = 0; i < 1000; ++i) empty.step(0.002);
  EXPECT_FALSE(empty.state().holding);
  EXPECT_EQ(empty.state().width_m, 0.0);
}

}  // namespace
}  // namespace graspflow
