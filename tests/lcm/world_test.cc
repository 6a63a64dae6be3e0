// The loop closed, over real LCM on loopback: graspflow-world, two real arm drivers and two
// real gripper drivers as separate processes, driven by signed commands (drivers/client), judged
// by the world's ground truth. Small towels and small images keep each test to seconds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <random>
#include <set>

#include <nlohmann/json.hpp>

#include "bus/bus.h"
#include "bus/signing.h"
#include "drivers/client/robot_client.h"
#include "graspflow_msgs/arm_status_t.hpp"
#include "graspflow_msgs/image_t.hpp"
#include "graspflow_msgs/world_status_t.hpp"
#include "graspflow_msgs/world_truth_t.hpp"
#include "graspflow_msgs/procedure_state_t.hpp"
#include "tests/lcm/eventually.h"
#include "tests/lcm/fuzz.h"
#include "tests/lcm/processes.h"
#include "world/cell.h"
#include "world/client.h"

namespace graspflow {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using testing::eventually;
using testing::Clock;
using testing::Latest;
using testing::Process;
using world::corner_position;
using world::node_position;
using world::node_uv;
using drivers::Vec3d;

constexpr double kPi = 3.14159265358979323846;
const world::TableSpec kPile = world::CellSpec::standard().pile;  // the cell graspflow-world runs
const double kTableTop = kPile.centre[2];
const Vec3d kDown{kPi, 0, 0};
// The arms' reach in the standard cell, as tools/run-cell gives it to the arm drivers.
const char* const kCellWorkspace = "0.1,1.1,-1.0,1.0,0.3,1.8";

Vec3d v3(const cv::Vec3d& v) { return {v[0], v[1], v[2]}; }

cv::Vec3d centroid(const graspflow_msgs::towel_truth_t& t) {
  cv::Vec3d sum(0, 0, 0);
  for (int i = 0; i < t.num_nodes; ++i) sum += node_position(t, i);
  return sum / static_cast<double>(t.num_nodes);
}

double lowest(const graspflow_msgs::towel_truth_t& t) {
  double z = 1e9;
  for (const auto& p : t.nodes) z = std::min(z, static_cast<double>(p[2]));
  return z;
}

double highest(const graspflow_msgs::towel_truth_t& t) {
  double z = -1e9;
  for (const auto& p : t.nodes) z = std::max(z, static_cast<double>(p[2]));
  return z;
}

cv::Vec3d tool_of(const graspflow_msgs::world_truth_t& t, int g) {
  // A truth that never came (a request that failed, already reported) has no gripper: NaN, so
  // every comparison with it fails instead of the test reading past the end.
  if (static_cast<size_t>(g) >= t.grippers.size()) return cv::Vec3d::all(std::nan(""));
  const auto& p = t.grippers[static_cast<size_t>(g)].position;
  return {p[0], p[1], p[2]};
}

class WorldCell : public testing::ScratchTest {
 protected:
  // A full-size stereo pair is two 6 MB images at once: a 4 MiB buffer loses an eye under
  // load (the folding trial's graph then misses views), so the cell's sockets get 32 MiB.
  WorldCell() : ScratchTest("graspflow_world", 32 << 20) {}
  void TearDown() override {
    for (auto& p : processes_)
      if (p && p->running()) p->signal(SIGINT);
    for (auto& p : processes_)
      if (p) p->wait(5s);
    ScratchTest::TearDown();
  }

  std::unique_ptr<Process> world_process(const std::vector<std::string>& extra = {}) {
    std::vector<std::string> argv = {GRASPFLOW_WORLD, "--lcm-url", url_, "--key-file", key_path_, "--resolution",
                                     "20", "--seed", "7"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    if (std::find(extra.begin(), extra.end(), "--image-scale") == extra.end()) argv.insert(argv.end(), {"--image-scale", "0.1"});
    if (std::find(extra.begin(), extra.end(), "--crumple") == extra.end()) argv.insert(argv.end(), {"--crumple", "0"});
    return std::make_unique<Process>(argv, (dir_ / "world.log").string());
  }
  std::unique_ptr<Process> driver(const char* exe, const std::string& side, const std::string& what) {
    std::string prefix = "GRASPFLOW_" + side + "_" + what;
    std::transform(prefix.begin(), prefix.end(), prefix.begin(), ::toupper);
    std::vector<std::string> argv{exe, "--lcm-url", url_, "--key-file", key_path_, "--channel-prefix", prefix,
                                  "--start-from-world", "WORLD_TRUTH", "--tool", side};
    if (what == "gripper") argv.insert(argv.end(), {"--holding-from-world", "WORLD_TRUTH"});
    if (what == "arm") argv.insert(argv.end(), {"--workspace", kCellWorkspace});
    return std::make_unique<Process>(argv, (dir_ / (side + "_" + what + ".log")).string());
  }

  /// The world and its four drivers, each heard from; false (with the logs) when not.
  ::testing::AssertionResult start_cell(const std::vector<std::string>& world_args = {}) {
    processes_.push_back(world_process(world_args));
    world_ = std::make_unique<world::WorldClient>(bus_);
    if (Status s = world_->connect(30); !s.is_ok()) return ::testing::AssertionFailure() << s.message() << logs();
    for (const char* side : {"left", "right"}) {
      processes_.push_back(driver(GRASPFLOW_ARM_DRIVER, side, "arm"));
      processes_.push_back(driver(GRASPFLOW_GRIPPER_DRIVER, side, "gripper"));
    }
    planner_ = std::make_unique<drivers::PlannerPresence>(bus_, *key_, "world test");
    left_ = std::make_unique<drivers::ArmClient>(bus_, "GRASPFLOW_LEFT_ARM", *key_, "world test");
    right_ = std::make_unique<drivers::ArmClient>(bus_, "GRASPFLOW_RIGHT_ARM", *key_, "world test");
    left_jaws_ = std::make_unique<drivers::GripperClient>(bus_, "GRASPFLOW_LEFT_GRIPPER", *key_, "world test");
    right_jaws_ = std::make_unique<drivers::GripperClient>(bus_, "GRASPFLOW_RIGHT_GRIPPER", *key_, "world test");
    // Heard from, and hearing the planner (else their first commands are refused: planner_lost).
    if (!eventually([&] {
          return left_->status() && right_->status() && left_jaws_->status() && right_jaws_->status() &&
                 left_->status()->planner_alive && right_->status()->planner_alive;
        }, 20s))
      return ::testing::AssertionFailure() << "a driver stayed silent" << logs();
    return ::testing::AssertionSuccess();
  }

  graspflow_msgs::world_truth_t settled(double max_s = 3) {
    auto t = world_->request(0.1, max_s);
    EXPECT_TRUE(t) << t.message() << logs();
    return t ? *t : graspflow_msgs::world_truth_t{};
  }

  std::string logs() const {
    std::string out;
    for (const auto& entry : fs::directory_iterator(dir_)) {
      if (entry.path().extension() != ".log") continue;
      std::ifstream in(entry.path());
      std::stringstream s;
      s << in.rdbuf();
      out += "\n--- " + entry.path().filename().string() + ":\n" + s.str();
    }
    return out;
  }

  // The right gripper, fingers down, down onto `at` and closed, then up by `lift_m`.
  void grasp_from_above(const cv::Vec3d& at, double lift_m) {
    for (const Status& s : {right_jaws_->open(0.085), right_->move(v3(at + cv::Vec3d(0, 0, 0.12)), kDown, 0.3, "approach"),
                            right_->move(v3(at), kDown, 0.1, "grasp"), right_jaws_->close(20),
                            right_->move(v3(at + cv::Vec3d(0, 0, lift_m)), kDown, 0.3, "lift")})
      ASSERT_TRUE(s.is_ok()) << s.message() << logs();
  }

  std::vector<std::unique_ptr<Process>> processes_;
  std::unique_ptr<world::WorldClient> world_;
  std::unique_ptr<drivers::PlannerPresence> planner_;
  std::unique_ptr<drivers::ArmClient> left_, right_;
  std::unique_ptr<drivers::GripperClient> left_jaws_, right_jaws_;
};

// A grasp 5 cm in from a true corner holds the towel by that corner and lifts it off the table;
// opening the jaws drops it back onto the table.
TEST_F(WorldCell, AGraspAtATrueCornerHoldsItAndReleaseDropsItOntoTheTable) {
  ASSERT_TRUE(start_cell());
  const auto start = settled();
  const auto& towel = start.towels[0];
  const int k = 2;
  const cv::Vec3d tip = corner_position(towel, k);
  cv::Vec3d in = centroid(towel) - tip;
  in[2] = 0;
  cv::Vec3d at = tip + cv::normalize(in) * 0.05;
  at[2] = tip[2] - 0.01;
  grasp_from_above(at, 0.8);
  const auto lifted = settled();
  const auto& right = lifted.grippers[1];
  ASSERT_GT(right.num_held, 0) << "closed on the towel, holding nothing" << logs();
  EXPECT_TRUE(eventually([&] { return right_jaws_->status()->holding; }, 3s)) << "the gripper does not feel the cloth";
  const cv::Vec2d corner_uv = node_uv(towel, towel.nx * towel.ny - 1);  // corner 2: (width, length)
  // By that corner: the held patch (the jaws' 8.5 cm and the pinched neighbours) around a
  // place 5 cm in from it.
  cv::Vec2d mean(0, 0);
  for (int n : right.held_node) {
    EXPECT_LT(cv::norm(node_uv(towel, n) - corner_uv), 0.13) << "node " << n;
    mean += node_uv(towel, n) / static_cast<double>(right.num_held);
  }
  EXPECT_LT(cv::norm(mean - corner_uv), 0.08);
  EXPECT_GT(lowest(lifted.towels[0]), kTableTop + 0.02) << "the towel did not leave the table";

  ASSERT_TRUE(right_jaws_->open(0.085).is_ok());
  const auto dropped = settled(4);
  EXPECT_EQ(dropped.grippers[1].num_held, 0);
  EXPECT_LT(highest(dropped.towels[0]), kTableTop + 0.15) << "the towel did not come down";
  const cv::Vec3d middle = centroid(dropped.towels[0]);
  EXPECT_LT(std::abs(middle[0] - kPile.centre[0]), kPile.size[0] / 2) << "its middle is off the pile table";
  EXPECT_LT(std::abs(middle[1] - kPile.centre[1]), kPile.size[1] / 2) << "its middle is off the pile table";
  EXPECT_GT(lowest(dropped.towels[0]), 0.02) << "fell to the floor";
}

// The same gripper closing 3 cm outside the towel's outline holds nothing, and lifting leaves
// the towel where it lay.
TEST_F(WorldCell, AGraspBesideTheClothMisses) {
  ASSERT_TRUE(start_cell());
  const auto start = settled();
  const auto& towel = start.towels[0];
  const cv::Vec3d tip0 = corner_position(towel, 0), tip1 = corner_position(towel, 1), tip3 = corner_position(towel, 3);
  cv::Vec3d along = tip1 - tip0, out = tip0 - tip3;
  along[2] = out[2] = 0;
  cv::Vec3d at = (tip0 + tip1) / 2 + cv::normalize(out) * 0.03;
  at[2] = tip0[2] - 0.01;
  // The jaws close along the edge: the tool's y along `along`.
  const double yaw = std::atan2(-along[0], along[1]);
  ASSERT_TRUE(right_jaws_->open(0.085).is_ok());
  ASSERT_TRUE(right_->move(v3(at + cv::Vec3d(0, 0, 0.12)), {kPi, 0, -yaw}, 0.3, "approach").is_ok()) << logs();
  ASSERT_TRUE(right_->move(v3(at), {kPi, 0, -yaw}, 0.1, "grasp").is_ok()) << logs();
  ASSERT_TRUE(right_jaws_->close(20).is_ok());
  ASSERT_TRUE(right_->move(v3(at + cv::Vec3d(0, 0, 0.3)), {kPi, 0, -yaw}, 0.3, "lift").is_ok()) << logs();
  const auto after = settled();
  EXPECT_TRUE(after.grippers[1].closed);
  EXPECT_EQ(after.grippers[1].num_held, 0) << "held " << after.grippers[1].num_held << " nodes beside the cloth";
  // The driver, told by the world what lies between its fingers, says so: closed on nothing.
  EXPECT_EQ(right_jaws_->status()->state, "closed");
  EXPECT_FALSE(right_jaws_->status()->holding) << "a miss reported as holding";
  EXPECT_LT(highest(after.towels[0]), kTableTop + 0.06) << "the towel came up";
}

// A command the driver rejects moves nothing in the world.
TEST_F(WorldCell, ACommandTheDriverRejectsMovesNothing) {
  ASSERT_TRUE(start_cell());
  const auto before = settled();
  const Status s = right_->move({0.5, -0.3, 3.0}, kDown, 0.3, "approach", 5);  // z above the workspace
  EXPECT_EQ(s.reason(), "workspace") << s.message();
  std::this_thread::sleep_for(500ms);
  const auto after = settled();
  EXPECT_LT(cv::norm(tool_of(after, 1) - tool_of(before, 1)), 1e-6) << "the tool moved";
}

// Images published by the world reach capture.lcm: graspflow run takes three of them, and each
// image's frame number is that of its pair's other image and of a truth published with it.
TEST_F(WorldCell, TheWorldsImagesReachCaptureLcmWithTheirFrameNumbers) {
  const std::string world_trace = (dir_ / "world.json").string(), run_trace = (dir_ / "run.json").string();
  processes_.push_back(world_process({"--scene", "hanging", "--trace", world_trace}));
  world_ = std::make_unique<world::WorldClient>(bus_);
  ASSERT_TRUE(world_->connect(30).is_ok()) << logs();
  Latest<graspflow_msgs::image_t> left(*bus_, "WORLD_STEREO_LEFT"), right(*bus_, "WORLD_STEREO_RIGHT");
  Latest<graspflow_msgs::world_truth_t> truths(*bus_, "WORLD_TRUTH");
  const std::string graph = (dir_ / "watch.yaml").string();
  std::ofstream(graph) << R"(
stages:
  capture: { type: capture.lcm, params: { channel: WORLD_STEREO_LEFT, frames: 3, timeout_s: 60 } }
  seen:    { type: report.results, in: { in: capture.image }, params: { require: true } }
)";
  const std::string stats = (dir_ / "stats.json").string();
  Process run({GRASPFLOW_BIN, "run", graph, "--lcm-url", url_, "--quiet", "--stats-json", stats, "--trace", run_trace},
              (dir_ / "run.log").string());
  // Pictures until the run has its three (it may still be subscribing when the first go out).
  for (const auto end = Clock::now() + 30s; Clock::now() < end && run.running();) {
    ASSERT_TRUE(world_->request(0, 0, "stereo")) << logs();
    std::this_thread::sleep_for(200ms);
  }
  const int code = run.running() ? run.wait(30s) : run.exit_status();
  ASSERT_EQ(code, 0) << left.count() << " left images seen by the test\n" << run.log_text() << logs();
  std::ifstream in(stats);
  const auto figures = nlohmann::json::parse(in);
  EXPECT_EQ(figures["frames_completed"].get<int>(), 3) << figures.dump(2);
  std::set<int64_t> right_frames, truth_frames;
  for (const auto& r : right.all()) right_frames.insert(r.header.seq);
  for (const auto& t : truths.all())
    if (t.frame > 0) truth_frames.insert(t.frame);
  ASSERT_GE(left.count(), 3u);
  for (const auto& l : left.all()) {
    EXPECT_TRUE(right_frames.count(l.header.seq)) << "no right image of frame " << l.header.seq;
    EXPECT_TRUE(truth_frames.count(l.header.seq)) << "no truth of frame " << l.header.seq;
    EXPECT_EQ(l.width, 163);  // 1632 at --image-scale 0.1
  }

  // The world's trace (written as it stops) and the graph's on one clock: each picture the
  // graph took goes from the world's render to the graph's source.
  processes_.front()->signal(SIGINT);
  ASSERT_EQ(processes_.front()->wait(10s), 0) << logs();
  Process merge({GRASPFLOW_BIN, "trace", world_trace, run_trace, "--out", (dir_ / "both.json").string()},
                (dir_ / "merge.log").string());
  ASSERT_EQ(merge.wait(60s), 0) << merge.log_text();
  EXPECT_NE(merge.log_text().find("hop graspflow-world -> graspflow/watch: 3 frames"), std::string::npos)
      << merge.log_text();
}

// The RGB-D camera's two images of one frame: colour and 16-bit millimetres, the same number.
TEST_F(WorldCell, TheRgbdCameraPublishesColourAndDepthOfOneFrame) {
  processes_.push_back(world_process());
  world_ = std::make_unique<world::WorldClient>(bus_);
  ASSERT_TRUE(world_->connect(30).is_ok()) << logs();
  Latest<graspflow_msgs::image_t> colour(*bus_, "WORLD_RGBD_COLOR"), depth(*bus_, "WORLD_RGBD_DEPTH");
  ASSERT_TRUE(world_->request(0, 0, "rgbd")) << logs();
  ASSERT_TRUE(eventually([&] { return colour.count() == 1 && depth.count() == 1; }, 5s));
  const auto c = *colour.last(), d = *depth.last();
  EXPECT_EQ(c.header.seq, d.header.seq);
  EXPECT_EQ(c.encoding, "bgr8");
  EXPECT_EQ(d.encoding, "mono16");
  EXPECT_EQ(d.size, d.width * d.height * 2);
  EXPECT_EQ(d.width, c.width);
  int valid = 0;
  for (int i = 0; i + 1 < d.size; i += 2) valid += (d.data[i] | d.data[i + 1] << 8) > 0;
  EXPECT_GT(valid, d.width * d.height / 4) << "the pile table fills much of its view";
  // Both pictures begin their frame's record: the world rendered them, and a graph that reads
  // them continues from there (docs/lcm.md, "Provenance").
  for (const auto* m : {&c, &d}) {
    const auto& p = m->header.provenance;
    EXPECT_EQ(p.origin, "graspflow-world");
    ASSERT_EQ(p.num_stages, 1);
    EXPECT_EQ(p.stages[0].stage, "render rgbd");
    EXPECT_EQ(p.stages[0].start_utime, p.capture_utime);
    EXPECT_LE(p.stages[0].end_utime, m->header.utime);
  }
  EXPECT_EQ(c.header.provenance.capture_utime, d.header.provenance.capture_utime);
}

// A driver killed mid-motion leaves its tool where it was in the world (holding what it held);
// restarted, it comes up where the world says its tool is, not at its home.
TEST_F(WorldCell, AKilledArmLeavesItsToolWhereItWasAndARestartedOneComesUpThere) {
  ASSERT_TRUE(start_cell());
  const auto before = settled();
  const cv::Vec3d from = tool_of(before, 0);
  // Set off 40 cm at 0.1 m/s, and killed 1 s in.
  const Status moving = left_->move(v3(from + cv::Vec3d(0, 0, -0.4)), kDown, 0.1, "lower", 1.0);
  EXPECT_FALSE(moving.is_ok());
  processes_[1]->signal(SIGKILL);  // the left arm driver
  processes_[1]->wait(5s);
  const auto said = left_->status();  // the last the driver said of its tool
  ASSERT_TRUE(said);
  const cv::Vec3d last(said->position[0], said->position[1], said->position[2]);
  EXPECT_GT(cv::norm(last - from), 0.05) << "it had not moved";
  EXPECT_LT(cv::norm(last - from), 0.35) << "it had arrived";
  // The world's tool goes where the driver last said (a slow world, under ThreadSanitizer,
  // follows a little behind), and no further: within the 20 ms of a status it may have missed.
  ASSERT_TRUE(eventually([&] { return cv::norm(tool_of(settled(), 0) - last) < 3e-3; }, 10s))
      << "the tool is " << cv::norm(tool_of(settled(), 0) - last) << " m from where its driver last said";
  const cv::Vec3d at = tool_of(settled(), 0);
  std::this_thread::sleep_for(500ms);
  EXPECT_LT(cv::norm(tool_of(settled(), 0) - at), 1e-6) << "the world moved a tool no driver moves";
  processes_[1] = driver(GRASPFLOW_ARM_DRIVER, "left", "arm");
  left_ = std::make_unique<drivers::ArmClient>(bus_, "GRASPFLOW_LEFT_ARM", *key_, "world test");
  ASSERT_TRUE(eventually([&] { return left_->status().has_value(); }, 20s)) << logs();
  const auto s = *left_->status();
  EXPECT_LT(cv::norm(cv::Vec3d(s.position[0], s.position[1], s.position[2]) - at), 1e-3) << logs();
  EXPECT_LT(cv::norm(tool_of(settled(), 0) - at), 1e-3) << "the restart moved the tool";
}

// Malformed packets and unsigned statuses on the channels the world reads are counted and
// dropped; the world lives on and its tools stay where the real drivers put them.
TEST_F(WorldCell, MalformedAndForgedPacketsAreCountedAndDropped) {
  processes_.push_back(world_process());
  world_ = std::make_unique<world::WorldClient>(bus_);
  ASSERT_TRUE(world_->connect(30).is_ok()) << logs();
  const auto before = settled();
  graspflow_msgs::arm_status_t forged{};
  forged.header.sender = "intruder";
  forged.state = "at_goal";
  forged.position[0] = 0.6, forged.position[2] = 0.9;
  std::mt19937_64 rng(5);
  graspflow_msgs::world_request_t request{};
  request.header.sender = "fuzz";
  request.camera = "stereo";
  graspflow_msgs::gripper_status_t jaws{};
  jaws.header.sender = "fuzz";
  jaws.state = "open";
  // Mutations of each channel's own type, so that most get past the fingerprint.
  const std::pair<std::string, std::vector<uint8_t>> channels[] = {
      {"WORLD_REQUEST", testing::encoded(request)},
      {"GRASPFLOW_RIGHT_ARM_STATUS", testing::encoded(forged)},
      {"GRASPFLOW_RIGHT_GRIPPER_STATUS", testing::encoded(jaws)}};
  // At least 100,000 of each type the world reads (issue 21). On the request channel only
  // packets that cannot decode: one that does is a request anyone may make (a settle of up to
  // 10 simulated seconds), and thousands of them would keep the world busy for minutes.
  for (const auto& [channel, valid] : channels) {
    if (channel == "WORLD_REQUEST")
      testing::flood_undecodable(*bus_, channel, valid, testing::kLiveFuzzPackets, rng);
    else
      testing::flood(*bus_, channel, valid, testing::kLiveFuzzPackets, rng, 500);
  }
  for (int i = 0; i < 20; ++i) {
    forged.header.seq = forged.header.utime = bus::now_utime();
    bus_->publish("GRASPFLOW_RIGHT_ARM_STATUS", forged);  // unsigned
    std::this_thread::sleep_for(10ms);
  }
  const auto after = settled();
  ASSERT_TRUE(processes_[0]->running()) << logs();
  EXPECT_LT(cv::norm(tool_of(after, 1) - tool_of(before, 1)), 1e-6) << "an unsigned status moved the tool";
  ASSERT_TRUE(eventually([&] { return world_->status() && world_->status()->refused >= 20; }, 5s));
  EXPECT_GT(world_->status()->malformed, 0);
  processes_[0]->signal(SIGINT);
  EXPECT_EQ(processes_[0]->wait(10s), 0);
  EXPECT_NE(processes_[0]->log_text().find("malformed on WORLD_REQUEST"), std::string::npos) << logs();
}

// A world restarted while the drivers run comes up in its scene's start state and says so.
TEST_F(WorldCell, ARestartedWorldComesUpInItsStartStateAndSaysSo) {
  ASSERT_TRUE(start_cell());
  const auto first = settled();
  const int64_t boot = world_->status()->boot_id;
  ASSERT_TRUE(right_->move(v3(tool_of(first, 1) + cv::Vec3d(0.05, 0, -0.1)), kDown, 0.3, "move").is_ok()) << logs();
  ASSERT_TRUE(eventually([&] { return world_->status()->state == "running"; }, 5s));
  processes_[0]->signal(SIGKILL);
  processes_[0]->wait(5s);
  Latest<graspflow_msgs::world_status_t> statuses(*bus_, "WORLD_STATUS");
  Latest<graspflow_msgs::world_truth_t> truths(*bus_, "WORLD_TRUTH");
  processes_[0] = world_process();
  ASSERT_TRUE(eventually([&] { return statuses.count() > 0 && statuses.last()->boot_id != boot; }, 30s)) << logs();
  // Its first word: the start state, which the drivers' statuses then move on from.
  for (const auto& s : statuses.all())
    if (s.boot_id != boot) {
      EXPECT_EQ(s.state, "started");
      break;
    }
  ASSERT_TRUE(eventually([&] { return truths.count() > 0 && truths.last()->boot_id != boot; }, 10s));
  graspflow_msgs::world_truth_t again;
  for (const auto& t : truths.all())
    if (t.boot_id != boot) {
      again = t;
      break;
    }
  for (int k = 0; k < 4; ++k)
    EXPECT_LT(cv::norm(corner_position(again.towels[0], k) - corner_position(first.towels[0], k)), 0.01)
        << "corner " << k << ": the same seed, another start";
}

// The scripted demonstration (graspflow-world-demo): pick at the true middle, 16 turns, the
// lowest corner with the other gripper, pulled taut; the world's truth has that corner held.
TEST_F(WorldCell, TheDemoClosesTheLoop) {
  ASSERT_TRUE(start_cell({"--crumple", "0.6"}));
  Process demo({GRASPFLOW_WORLD_DEMO, "--lcm-url", url_, "--key-file", key_path_}, (dir_ / "demo.log").string());
  ASSERT_EQ(demo.wait(300s), 0) << logs();
  const auto end = settled();
  int left_corners = 0;
  for (int k = 0; k < 4; ++k) left_corners += end.towels[0].held_by[k] == 0;
  EXPECT_EQ(left_corners, 1) << demo.log_text();
  EXPECT_GT(end.grippers[1].num_held, 0) << "the right gripper let go";
  EXPECT_GT(lowest(end.towels[0]), kTableTop) << "the towel is not in the air";
}

// A folding trial (graspflow fold) on the cell, with the corner graph on full-size stereo pairs
// as its eyes: it picks the towel up where the RGB-D camera sees it, turns it, grasps a corner
// it detected, and stops on entering the second corner. The world's truth, read here, says the
// left gripper holds cloth within 5 cm of a corner and the right one let go; every transition
// went out on GRASPFLOW_PROCEDURE.
TEST_F(WorldCell, AFoldingTrialGraspsACornerItDetected) {
  ASSERT_TRUE(start_cell({"--crumple", "0.6", "--image-scale", "1"}));
  Latest<graspflow_msgs::procedure_state_t> states(*bus_, "GRASPFLOW_PROCEDURE");
  Process fold({GRASPFLOW_BIN, "fold", "--lcm-url", url_, "--key-file", key_path_, "--graph",
                std::string(GRASPFLOW_SOURCE_DIR) + "/graphs/fold_corners.yaml", "--until", "second_corner",
                "--max-pickups", "1"},
               (dir_ / "fold.log").string());
  // Inside the test's 400 s: one attempt takes about 25 s here, five (the most a pickup gets)
  // 150 to 250 s. Past 330 s the trial is stopped (it then reports where it was) and its log shown.
  int status = fold.wait(330s);
  if (status < 0) {
    fold.signal(SIGINT);
    status = fold.wait(20s);
  }
  ASSERT_EQ(status, 0) << fold.log_text() << logs();
  const auto end = settled();
  const auto& towel = end.towels[0];
  const cv::Vec2d corners[4] = {{0, 0}, {towel.width_m, 0}, {towel.width_m, towel.length_m}, {0, towel.length_m}};
  double nearest = 1e9;
  for (int n : end.grippers[0].held_node)
    for (const cv::Vec2d& c : corners) nearest = std::min(nearest, cv::norm(node_uv(towel, n) - c));
  EXPECT_LE(nearest, 0.05) << "the left gripper's cloth is " << nearest << " m from the nearest corner\n" << fold.log_text();
  EXPECT_EQ(end.grippers[1].num_held, 0) << "the pickup gripper did not let go";
  EXPECT_GT(lowest(towel), kTableTop) << "the towel is not in the air";
  ASSERT_TRUE(eventually([&] { return states.last() && states.last()->state == "second_corner"; }, 5s))
      << fold.log_text();
  EXPECT_EQ(static_cast<int64_t>(states.count()), states.last()->transitions) << "every transition published, once";
  EXPECT_NE(fold.log_text().find("pickup -> first_corner on lifted"), std::string::npos) << fold.log_text();
}


// The lowest-point regrasp (source 003 section 3.3.1; graspflow hanging trial) on a towel the
// cell starts holding at a random point: the procedure holds it up before the RGB-D camera,
// graphs/cell_lowest_point.yaml plans the grasp from the depth, the left gripper takes it and
// the right lets go. It exits 0 only when the world's truth says the lowest held cloth was within
// 3 cm of the towel's lowest point; read here, the towel hangs from the left gripper alone, in
// the air, and its lowest point now lies far below the left grip (it hangs by the other end).
TEST_F(WorldCell, ALowestPointTrialLeavesTheTowelHangingByItsLowestPoint) {
  ASSERT_TRUE(start_cell({"--scene", "hanging", "--towel-seed", "1", "--image-scale", "1"}));
  const auto start = settled();
  const double start_lowest = lowest(start.towels[0]);
  const std::string report = (dir_ / "report.txt").string();
  Process trial({GRASPFLOW_BIN, "hanging", "trial", "--lcm-url", url_, "--key-file", key_path_, "--graph",
                 std::string(GRASPFLOW_SOURCE_DIR) + "/graphs/cell_lowest_point.yaml", "--report", report},
                (dir_ / "trial.log").string());
  int status = trial.wait(150s);
  if (status < 0) {
    trial.signal(SIGINT);
    status = trial.wait(20s);
  }
  std::ifstream in(report);
  std::stringstream text;
  text << in.rdbuf();
  ASSERT_EQ(status, 0) << text.str() << trial.log_text() << logs();
  EXPECT_NE(text.str().find("trial: held by its lowest point"), std::string::npos) << text.str();
  const auto end = settled();
  EXPECT_GT(end.grippers[0].num_held, 0) << "the left gripper holds nothing";
  EXPECT_EQ(end.grippers[1].num_held, 0) << "the right gripper did not let go";
  EXPECT_GT(lowest(end.towels[0]), 0.05) << "the towel is on the floor";
  EXPECT_LT(lowest(end.towels[0]), tool_of(end, 0)[2] - 0.2) << "hung from its old lowest point, it hangs long below the grip";
  EXPECT_GT(start_lowest, 0.3) << "the scene's towel was held up";
}

// The untwist and check (source 000 IV para 5) on a towel the cell starts holding by two
// adjacent corners (graspflow-world --scene two_corners): graspflow fold --from untwist pulls it
// taut until the grips feel it slide, fits the rectangle to what the left eye sees and says
// which side is held. It exits 0 only when the world's truth agrees (two adjacent corners held,
// the side told right); the grips still hold the towel, and felt it slide.
TEST_F(WorldCell, TheUntwistTellsWhichSideOfATowelIsHeld) {
  // Towel seed 2: 46 x 71 cm, so the side held is not a toss-up.
  ASSERT_TRUE(start_cell({"--scene", "two_corners", "--towel-seed", "2", "--image-scale", "0.5"}));
  Latest<graspflow_msgs::procedure_state_t> states(*bus_, "GRASPFLOW_PROCEDURE");
  const std::string report = (dir_ / "report.txt").string();
  Process fold({GRASPFLOW_BIN, "fold", "--lcm-url", url_, "--key-file", key_path_, "--graph",
                std::string(GRASPFLOW_SOURCE_DIR) + "/graphs/fold_corners.yaml", "--from", "untwist", "--until", "spread",
                "--report", report},
               (dir_ / "fold.log").string());
  int status = fold.wait(240s);
  if (status < 0) {
    fold.signal(SIGINT);
    status = fold.wait(20s);
  }
  std::ifstream in(report);
  std::stringstream text;
  text << in.rdbuf();
  ASSERT_EQ(status, 0) << text.str() << fold.log_text() << logs();
  EXPECT_NE(text.str().find("untwists 1, checked right by the truth 1"), std::string::npos) << text.str();
  const auto end = settled();
  EXPECT_GT(end.grippers[0].num_held, 0) << "the left gripper let go";
  EXPECT_GT(end.grippers[1].num_held, 0) << "the right gripper let go";
  ASSERT_TRUE(left_jaws_->status() && right_jaws_->status());
  EXPECT_GT(left_jaws_->status()->slip_m + right_jaws_->status()->slip_m, 0.0)
      << "pulled taut, and neither gripper's slip sensor felt the cloth slide";
  ASSERT_TRUE(eventually([&] { return states.last().has_value(); }, 5s));
  EXPECT_TRUE(states.last()->state == "spread" || states.last()->state == "spread_long") << states.last()->state;
}

}  // namespace
}  // namespace graspflow
