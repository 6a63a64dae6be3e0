// The real thing over LCM on loopback: the driver executables, `graspflow run`, lcm-logger and
// Java, each its own process. Every test talks on its own UDP port, so tests running at once
// do not hear each other. Needs multicast on this machine (tools/lcm-loopback sets it up).
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <random>
#include <thread>

#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include "bus/bus.h"
#include "bus/heartbeat.h"
#include "bus/signing.h"
#include "drivers/client/robot_client.h"
#include "graspflow_msgs/arm_command_t.hpp"
#include "graspflow_msgs/arm_status_t.hpp"
#include "graspflow_msgs/corners2d_t.hpp"
#include "graspflow_msgs/grasp_plan_t.hpp"
#include "graspflow_msgs/gripper_command_t.hpp"
#include "graspflow_msgs/gripper_status_t.hpp"
#include "graspflow_msgs/heartbeat_t.hpp"
#include "graspflow_msgs/image_t.hpp"
#include "graspflow_msgs/pipeline_stats_t.hpp"
#include "graspflow_msgs/rejection_t.hpp"
#include "tests/lcm/eventually.h"
#include "tests/lcm/processes.h"
#include "tests/lcm/fuzz.h"

namespace graspflow {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

using graspflow::testing::eventually;
using graspflow::testing::Latest;
using graspflow::testing::Process;

const std::string kGraspGraph = std::string(GRASPFLOW_SOURCE_DIR) + "/graphs/towel_grasp.yaml";
// These tests are about the command path, not perception: the grasp graph on 6 views of a
// coarser cloth (20 nodes, not 30) has a feasible grasp by its 4th view and runs in a quarter
// of the shipped graph's time, which under ThreadSanitizer is minutes a test. The shipped graph's
// perception is tested in tests/stages/towel_corners_test.cc.
constexpr int kSmallTowelViews = 6;
std::vector<std::string> with_small_towel(std::vector<std::string> args) {
  for (const std::string& s : {std::string("capture.views=") + std::to_string(kSmallTowelViews), std::string("capture.resolution=20")})
    args.insert(args.end(), {"--set", s});
  return args;
}

class LcmIntegration : public testing::ScratchTest {
 protected:
  LcmIntegration() : ScratchTest("graspflow_lcm") {}
  void SetUp() override {
    ScratchTest::SetUp();
    if (HasFatalFailure()) return;
    // Commands must name the driver's current run, which its status tells.
    boots_.push_back(bus_->subscribe<graspflow_msgs::arm_status_t>(
        "GRASPFLOW_ARM_STATUS",
        [this](const graspflow_msgs::arm_status_t& s, const bus::LcmBus::Received&) { arm_boot_ = s.boot_id; }));
    boots_.push_back(bus_->subscribe<graspflow_msgs::gripper_status_t>(
        "GRASPFLOW_GRIPPER_STATUS",
        [this](const graspflow_msgs::gripper_status_t& s, const bus::LcmBus::Received&) { gripper_boot_ = s.boot_id; }));
  }

  /// What the drivers wrote, for a failure's message.
  std::string driver_logs() const {
    std::string out;
    for (const char* name : {"arm.log", "gripper.log"}) {
      std::ifstream in(dir_ / name);
      std::stringstream s;
      s << in.rdbuf();
      out += std::string("--- ") + name + ":\n" + s.str();
    }
    return out;
  }

  std::unique_ptr<Process> arm_driver(const std::vector<std::string>& extra = {}) {
    std::vector<std::string> argv = {GRASPFLOW_ARM_DRIVER, "--lcm-url", url_, "--key-file", key_path_};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return std::make_unique<Process>(argv, (dir_ / "arm.log").string());
  }
  std::unique_ptr<Process> gripper_driver() {
    return std::make_unique<Process>(
        std::vector<std::string>{GRASPFLOW_GRIPPER_DRIVER, "--lcm-url", url_, "--key-file", key_path_},
        (dir_ / "gripper.log").string());
  }
  std::unique_ptr<Process> graspflow_run(const std::string& graph, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> argv = {GRASPFLOW_BIN, "run", graph, "--lcm-url", url_, "--quiet"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return std::make_unique<Process>(argv, (dir_ / "run.log").string());
  }
  /// Both drivers, heard from, then graspflow run on the grasp graph (steps resent after 0.5 s):
  /// what the restart and hold tests break into. Null when a driver stays silent.
  std::unique_ptr<Process> start_grasp(const Latest<graspflow_msgs::arm_status_t>& arm,
                                       const Latest<graspflow_msgs::gripper_status_t>& gripper,
                                       std::unique_ptr<Process>& arm_proc, std::unique_ptr<Process>& gripper_proc) {
    arm_proc = arm_driver();
    gripper_proc = gripper_driver();
    if (!eventually([&] { return arm.count() > 0 && gripper.count() > 0; }, 10s)) return nullptr;
    return graspflow_run(kGraspGraph, with_small_towel({"--set", "act.key_file=" + key_path_, "--set", "act.resend_s=0.5"}));
  }
  std::string write(const std::string& name, const std::string& text) {
    const auto path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }

  graspflow_msgs::arm_command_t arm_move(int64_t seq, double x, double y, double z, double speed = 0.2) {
    graspflow_msgs::arm_command_t c{};
    c.header.utime = bus::now_utime();
    c.header.sender = "test planner";
    c.command_seq = seq;
    c.boot_id = arm_boot_;
    c.action = "move";
    c.phase = "approach";
    c.position[0] = x;
    c.position[1] = y;
    c.position[2] = z;
    c.max_speed = speed;
    key_->sign(c);
    return c;
  }

  std::atomic<int64_t> arm_boot_{0}, gripper_boot_{0};
  std::vector<bus::LcmBus::Subscription> boots_;
};

TEST_F(LcmIntegration, AGraspPlanBringsTheArmToItsGoalAndTheGripperClosed) {
  Latest<graspflow_msgs::arm_status_t> arm(*bus_, "GRASPFLOW_ARM_STATUS");
  Latest<graspflow_msgs::gripper_status_t> gripper(*bus_, "GRASPFLOW_GRIPPER_STATUS");
  Latest<graspflow_msgs::grasp_plan_t> plans(*bus_, "GRASPFLOW_GRASP_PLAN");
  Latest<graspflow_msgs::pipeline_stats_t> stats(*bus_, "GRASPFLOW_STATS");
  Latest<graspflow_msgs::corners2d_t> corners(*bus_, "GRASPFLOW_CORNERS2D");
  auto arm_proc = arm_driver();
  auto gripper_proc = gripper_driver();
  ASSERT_TRUE(eventually([&] { return arm.count() > 0 && gripper.count() > 0; }, 10s))
      << "the drivers are silent\n" << driver_logs();

  Latest<graspflow_msgs::heartbeat_t> planner(*bus_, "GRASPFLOW_PLANNER_HEARTBEAT");
  auto run = graspflow_run(kGraspGraph, with_small_towel({"--set", "act.key_file=" + key_path_}));
  // Once act.grasp beats (it is open, so subscribed), 100,000 malformed packets on each channel
  // it reads (issue 21) while the graph runs: none may end the run or be believed, and the grasp
  // still completes. (A fixed sleep was too short under ThreadSanitizer: the flood went out
  // before act.grasp listened.)
  ASSERT_TRUE(eventually([&] { return planner.count() > 0; }, 120s)) << run->log_text();
  graspflow_msgs::arm_status_t fake_arm{};
  fake_arm.header.sender = "fuzz";
  fake_arm.state = "at_goal";
  graspflow_msgs::gripper_status_t fake_jaws{};
  fake_jaws.header.sender = "fuzz";
  fake_jaws.state = "closed";
  graspflow_msgs::rejection_t fake_rejection{};
  fake_rejection.header.sender = "fuzz";
  fake_rejection.reason = "workspace";
  std::mt19937_64 rng(17);
  for (const auto& [channel, valid] : {std::pair{std::string("GRASPFLOW_ARM_STATUS"), testing::encoded(fake_arm)},
                                      std::pair{std::string("GRASPFLOW_GRIPPER_STATUS"), testing::encoded(fake_jaws)},
                                      std::pair{std::string("GRASPFLOW_ARM_REJECTED"), testing::encoded(fake_rejection)},
                                      std::pair{std::string("GRASPFLOW_GRIPPER_REJECTED"), testing::encoded(fake_rejection)}})
    testing::flood(*bus_, channel, valid, testing::kLiveFuzzPackets, rng);
  const int status = run->wait(280s);
  ASSERT_EQ(status, 0) << run->log_text();
  ASSERT_TRUE(eventually([&] { return stats.last() && stats.last()->completed == kSmallTowelViews; }, 5s));
  // What decoded of the flood, act.grasp did not believe (unsigned), and said so at the end.
  EXPECT_NE(run->log_text().find("driver messages not believed: unsigned"), std::string::npos) << run->log_text();

  // The arm ends where act.grasp's lift step sends it: 15 cm above a feasible grasp of a plan.
  ASSERT_TRUE(eventually([&] { return arm.last()->last_phase == "lift" && arm.last()->at_goal; }, 5s));
  const auto a = *arm.last();
  EXPECT_EQ(a.state, "at_goal");
  bool above_a_grasp = false;
  for (const auto& plan : plans.all())
    for (const auto& c : plan.candidates)
      if (c.feasible && std::abs(a.position[0] - c.base_position[0]) < 1e-3 &&
          std::abs(a.position[1] - c.base_position[1]) < 1e-3 &&
          std::abs(a.position[2] - (c.base_position[2] + 0.15)) < 1e-3)
        above_a_grasp = true;
  EXPECT_TRUE(above_a_grasp) << "arm at " << a.position[0] << ", " << a.position[1] << ", " << a.position[2];
  EXPECT_EQ(a.accepted, 3) << "approach, grasp, lift";
  EXPECT_EQ(a.rejected, 0);
  const auto g = *gripper.last();
  EXPECT_EQ(g.state, "closed");
  EXPECT_TRUE(g.holding);
  EXPECT_GT(g.force_n, 0);
  const graspflow_msgs::pipeline_stats_t final_stats = *stats.last();
  EXPECT_EQ(final_stats.num_stages, 13);
  int64_t published = -1;
  for (const auto& st : final_stats.stages)
    if (st.name == "publish_corners") published = st.frames;
  EXPECT_GT(published, 0);
  EXPECT_EQ(static_cast<int64_t>(corners.count()), published) << "every frame with corners arrives, once";

  arm_proc->signal(SIGINT);
  gripper_proc->signal(SIGINT);
  EXPECT_EQ(arm_proc->wait(5s), 0) << "a clean exit on SIGINT";
  EXPECT_EQ(gripper_proc->wait(5s), 0);
  EXPECT_NE(arm_proc->log_text().find("stopped; 3 commands accepted, 0 rejected"), std::string::npos)
      << arm_proc->log_text();
}

TEST_F(LcmIntegration, AFrameIsFollowedFromTheCameraToTheArmAcrossProcesses) {
  Latest<graspflow_msgs::arm_status_t> arm(*bus_, "GRASPFLOW_ARM_STATUS");
  Latest<graspflow_msgs::gripper_status_t> gripper(*bus_, "GRASPFLOW_GRIPPER_STATUS");
  Latest<graspflow_msgs::arm_command_t> arm_commands(*bus_, "GRASPFLOW_ARM_COMMAND");
  Latest<graspflow_msgs::gripper_command_t> gripper_commands(*bus_, "GRASPFLOW_GRIPPER_COMMAND");
  const std::string arm_trace = (dir_ / "arm.json").string(), gripper_trace = (dir_ / "gripper.json").string(),
                    run_trace = (dir_ / "run.json").string();
  auto arm_proc = arm_driver({"--trace", arm_trace});
  auto gripper_proc = std::make_unique<Process>(
      std::vector<std::string>{GRASPFLOW_GRIPPER_DRIVER, "--lcm-url", url_, "--key-file", key_path_, "--trace",
                               gripper_trace},
      (dir_ / "gripper.log").string());
  ASSERT_TRUE(eventually([&] { return arm.count() > 0 && gripper.count() > 0; }, 10s)) << driver_logs();
  auto run = graspflow_run(kGraspGraph, with_small_towel({"--set", "act.key_file=" + key_path_, "--trace", run_trace}));
  ASSERT_EQ(run->wait(280s), 0) << run->log_text();
  ASSERT_TRUE(eventually([&] { return arm_commands.count() == 3 && gripper_commands.count() == 2; }, 5s));

  // Every command of the grasp carries the record of the frame it came from: captured, and
  // through every stage the grasp stands on, in the graph's process.
  const auto first = arm_commands.all().front().header;
  const auto& p = first.provenance;
  EXPECT_EQ(p.origin, "graspflow/towel_grasp");
  EXPECT_GT(p.capture_utime, 0);
  std::map<std::string, int> seen;
  std::vector<std::string> order;
  for (const auto& c : p.stages) {
    EXPECT_EQ(c.process, "graspflow/towel_grasp");
    EXPECT_LE(c.start_utime, c.end_utime) << c.stage;
    EXPECT_LE(c.end_utime, first.utime) << c.stage << " ended before the command was sent";
    ++seen[c.stage];
    order.push_back(c.stage);
  }
  for (const char* stage : {"capture", "segment", "flow", "border", "corners", "stereo", "localize", "grasp", "filter"})
    EXPECT_EQ(seen[stage], 1) << stage;
  EXPECT_EQ(seen["act"], 0) << "the call that sends it is not over";
  ASSERT_FALSE(order.empty());
  EXPECT_EQ(order.front(), "capture");
  const auto at = [&](const std::string& s) { return std::find(order.begin(), order.end(), s) - order.begin(); };
  EXPECT_LT(at("localize"), at("grasp"));
  EXPECT_LT(at("grasp"), at("filter"));
  for (const auto& c : arm_commands.all()) {
    EXPECT_EQ(c.header.seq, first.seq) << "one frame's grasp";
    EXPECT_EQ(c.header.provenance.stages.size(), p.stages.size());
  }
  for (const auto& c : gripper_commands.all()) EXPECT_EQ(c.header.provenance.capture_utime, p.capture_utime);

  // The drivers' traces, written as they stop, and the graph's: one timeline, the frame's hops
  // to each driver measured, none arriving before it was sent.
  arm_proc->signal(SIGINT);
  gripper_proc->signal(SIGINT);
  ASSERT_EQ(arm_proc->wait(5s), 0);
  ASSERT_EQ(gripper_proc->wait(5s), 0);
  Process merge({GRASPFLOW_BIN, "trace", run_trace, arm_trace, gripper_trace, "--out", (dir_ / "all.json").string()},
                (dir_ / "merge.log").string());
  ASSERT_EQ(merge.wait(60s), 0) << merge.log_text();
  EXPECT_NE(merge.log_text().find("hop graspflow/towel_grasp -> graspflow-arm-driver: 1 frame,"), std::string::npos)
      << merge.log_text();
  EXPECT_NE(merge.log_text().find("hop graspflow/towel_grasp -> graspflow-gripper-driver: 1 frame,"), std::string::npos)
      << merge.log_text();
  std::ifstream in(dir_ / "arm.json");
  const nlohmann::json arm_doc = nlohmann::json::parse(in);
  std::vector<std::string> slices;
  for (const auto& e : arm_doc["traceEvents"])
    if (e["ph"] == "X") {
      slices.push_back(e["name"]);
      EXPECT_EQ(e["args"]["source_seq"].get<int64_t>(), first.seq);
    }
  EXPECT_EQ(slices, (std::vector<std::string>{"check", "approach (move)", "check", "grasp (move)", "check",
                                              "lift (move)"}));
}

TEST_F(LcmIntegration, ForgedReplayedStaleOutOfWorkspaceAndNaNCommandsAreRejectedAndCounted) {
  Latest<graspflow_msgs::arm_status_t> arm(*bus_, "GRASPFLOW_ARM_STATUS");
  Latest<graspflow_msgs::rejection_t> rejections(*bus_, "GRASPFLOW_ARM_REJECTED");
  Latest<graspflow_msgs::rejection_t> gripper_rejections(*bus_, "GRASPFLOW_GRIPPER_REJECTED");
  auto arm_proc = arm_driver();
  auto gripper_proc = gripper_driver();
  drivers::PlannerPresence heartbeat(bus_, *key_, "test planner");
  ASSERT_TRUE(eventually([&] { return arm.last() && arm.last()->planner_alive; }, 10s)) << driver_logs();

  const auto good = arm_move(100, 0.4, 0.0, 1.0);
  bus_->publish("GRASPFLOW_ARM_COMMAND", good);
  ASSERT_TRUE(eventually([&] { return arm.last()->last_command_seq == 100; }, 3s)) << "a good command is taken";

  auto forged = arm_move(101, 0.4, 0.1, 1.0);
  bus::CommandKey(std::vector<uint8_t>(32, 1)).sign(forged);
  auto unsigned_cmd = arm_move(102, 0.4, 0.1, 1.0);
  std::fill(std::begin(unsigned_cmd.hmac), std::end(unsigned_cmd.hmac), 0);
  auto stale = arm_move(103, 0.4, 0.1, 1.0);
  stale.header.utime -= 3'000'000;
  key_->sign(stale);
  const auto outside = arm_move(104, 2.5, 0.0, 1.0);
  const auto nan = arm_move(105, std::nan(""), 0.0, 1.0);
  const auto too_fast = arm_move(106, 0.4, 0.0, 1.0, 5.0);
  for (const auto& c : {forged, unsigned_cmd, good /* replayed */, stale, outside, nan, too_fast}) {
    bus_->publish("GRASPFLOW_ARM_COMMAND", c);
    std::this_thread::sleep_for(20ms);
  }
  // The gripper driver may still be starting (ThreadSanitizer's start is slow): once its status
  // names its boot, squeeze too hard until it has heard the planner too and refuses on the force.
  ASSERT_TRUE(eventually([&] { return gripper_boot_ != 0; }, 10s)) << driver_logs();
  int64_t squeeze_seq = 0;
  const bool refused_on_force = eventually(
      [&] {
        graspflow_msgs::gripper_command_t squeeze{};
        squeeze.header.utime = bus::now_utime();
        squeeze.header.sender = "test planner";
        squeeze.command_seq = ++squeeze_seq;
        squeeze.boot_id = gripper_boot_;
        squeeze.action = "close";
        squeeze.force_n = 400;
        squeeze.speed = 0.05;
        key_->sign(squeeze);
        bus_->publish("GRASPFLOW_GRIPPER_COMMAND", squeeze);
        return eventually([&] { return gripper_rejections.count() > 0 && gripper_rejections.last()->reason == "force"; },
                          300ms);
      },
      10s);
  ASSERT_TRUE(refused_on_force) << driver_logs();
  ASSERT_TRUE(eventually([&] { return rejections.count() == 7; }, 5s)) << rejections.count() << " arm rejections";
  std::vector<std::string> reasons;
  for (const auto& r : rejections.all()) reasons.push_back(r.reason + " " + std::to_string(r.command_seq));
  EXPECT_EQ(reasons, (std::vector<std::string>{"forged 101", "unsigned 102", "replayed 100", "stale 103",
                                               "workspace 104", "not_finite 105", "speed 106"}));
  EXPECT_EQ(gripper_rejections.last()->reason, "force");
  ASSERT_TRUE(eventually([&] { return arm.last()->rejected == 7; }, 3s));
  EXPECT_EQ(arm.last()->accepted, 1);
  EXPECT_EQ(arm.last()->last_command_seq, 100) << "no rejected command reached the arm";
  ASSERT_TRUE(eventually([&] { return arm.last()->at_goal; }, 5s));
  EXPECT_NEAR(arm.last()->position[0], 0.4, 1e-6);
  EXPECT_NEAR(arm.last()->position[1], 0.0, 1e-6);
}

TEST_F(LcmIntegration, LosingThePlannersHeartbeatHoldsTheArm) {
  Latest<graspflow_msgs::arm_status_t> arm(*bus_, "GRASPFLOW_ARM_STATUS");
  Latest<graspflow_msgs::rejection_t> rejections(*bus_, "GRASPFLOW_ARM_REJECTED");
  auto arm_proc = arm_driver({"--planner-timeout-s", "0.3"});
  auto heartbeat = std::make_unique<drivers::PlannerPresence>(bus_, *key_, "test planner");
  ASSERT_TRUE(eventually([&] { return arm.last() && arm.last()->planner_alive; }, 10s)) << driver_logs();
  bus_->publish("GRASPFLOW_ARM_COMMAND", arm_move(1, 0.9, 0.5, 1.5, 0.05));  // ~0.8 m at 5 cm/s
  ASSERT_TRUE(eventually([&] { return arm.last()->state == "moving"; }, 3s));
  std::this_thread::sleep_for(300ms);
  heartbeat.reset();
  ASSERT_TRUE(eventually([&] { return arm.last()->state == "holding"; }, 3s)) << arm.last()->state;
  ASSERT_TRUE(eventually([&] { return arm.last()->speed == 0; }, 2s));
  const auto held = *arm.last();
  std::this_thread::sleep_for(300ms);
  const auto later = *arm.last();
  EXPECT_FALSE(later.planner_alive);
  EXPECT_FALSE(later.at_goal);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(later.position[i], held.position[i]) << "the arm stays still";
  EXPECT_LT(later.position[0], 0.85) << "it stopped short of its goal";

  bus_->publish("GRASPFLOW_ARM_COMMAND", arm_move(2, 0.4, 0.0, 1.0));
  ASSERT_TRUE(eventually([&] { return rejections.count() == 1; }, 3s));
  EXPECT_EQ(rejections.last()->reason, "planner_lost") << "no motion without a planner";
}

// A driver restarted forgets the sequence numbers it accepted, but not that a command must name
// its current run: a command signed before the restart is refused after it, however fresh.
TEST_F(LcmIntegration, ACommandSignedBeforeADriverRestartIsRefusedAfterIt) {
  Latest<graspflow_msgs::arm_status_t> arm(*bus_, "GRASPFLOW_ARM_STATUS");
  Latest<graspflow_msgs::rejection_t> rejections(*bus_, "GRASPFLOW_ARM_REJECTED");
  // A freshness window wide enough that only the boot identifier can refuse the replay.
  auto arm_proc = arm_driver({"--max-age-s", "30"});
  drivers::PlannerPresence heartbeat(bus_, *key_, "test planner");
  ASSERT_TRUE(eventually([&] { return arm.last() && arm.last()->planner_alive; }, 10s)) << driver_logs();
  const auto command = arm_move(bus::now_utime(), 0.4, 0.0, 1.0);
  bus_->publish("GRASPFLOW_ARM_COMMAND", command);
  ASSERT_TRUE(eventually([&] { return arm.last()->last_command_seq == command.command_seq; }, 3s));
  const int64_t first_boot = arm.last()->boot_id;
  EXPECT_NE(first_boot, 0);

  arm_proc->signal(SIGKILL);
  EXPECT_EQ(arm_proc->wait(5s), 128 + SIGKILL);
  arm_proc->start();
  ASSERT_TRUE(eventually([&] { return arm.last()->boot_id != first_boot && arm.last()->planner_alive; }, 10s))
      << driver_logs();
  EXPECT_EQ(arm.last()->last_command_seq, 0) << "the new run has accepted nothing";
  bus_->publish("GRASPFLOW_ARM_COMMAND", command);  // the very same signed bytes
  ASSERT_TRUE(eventually([&] { return rejections.count() == 1; }, 3s)) << driver_logs();
  EXPECT_EQ(rejections.last()->reason, "other_boot");
  EXPECT_EQ(arm.last()->last_command_seq, 0);
  // A command for the new run is taken.
  const auto fresh = arm_move(bus::now_utime(), 0.45, 0.0, 1.0);
  bus_->publish("GRASPFLOW_ARM_COMMAND", fresh);
  EXPECT_TRUE(eventually([&] { return arm.last()->last_command_seq == fresh.command_seq; }, 3s)) << driver_logs();
}

TEST_F(LcmIntegration, AnArmDriverKilledAndRestartedMidRunResumes) {
  Latest<graspflow_msgs::arm_status_t> arm(*bus_, "GRASPFLOW_ARM_STATUS");
  Latest<graspflow_msgs::gripper_status_t> gripper(*bus_, "GRASPFLOW_GRIPPER_STATUS");
  std::unique_ptr<Process> arm_proc, gripper_proc;
  auto run = start_grasp(arm, gripper, arm_proc, gripper_proc);
  ASSERT_TRUE(run) << driver_logs();
  // As soon as the arm has taken the approach and is moving: kill it, and start a fresh one.
  ASSERT_TRUE(eventually([&] { return arm.last()->state == "moving"; }, 240s)) << run->log_text();
  arm_proc->signal(SIGKILL);
  EXPECT_EQ(arm_proc->wait(5s), 128 + SIGKILL);
  const size_t before = arm.count();
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(arm.count(), before) << "no arm status while the driver is down";
  arm_proc->start();
  ASSERT_EQ(run->wait(240s), 0) << run->log_text();
  ASSERT_TRUE(eventually([&] { return arm.last()->last_phase == "lift" && arm.last()->at_goal; }, 5s));
  EXPECT_TRUE(gripper.last()->holding);
  EXPECT_EQ(arm.last()->accepted, 3) << "the fresh driver took the approach again, then grasp and lift";
}

// Malformed packets on every channel the drivers read, then a good command: both drivers are
// alive, answer it, and counted what they refused. (tests/lcm/decode_fuzz_test.cc sends
// 100,000 per type through the decoder every subscriber uses; this is the same against the
// real processes, over UDP.)
TEST_F(LcmIntegration, MalformedPacketsOnEveryChannelTheDriversReadKillNeither) {
  Latest<graspflow_msgs::arm_status_t> arm(*bus_, "GRASPFLOW_ARM_STATUS");
  Latest<graspflow_msgs::gripper_status_t> gripper(*bus_, "GRASPFLOW_GRIPPER_STATUS");
  auto arm_proc = arm_driver();
  auto gripper_proc = gripper_driver();
  drivers::PlannerPresence heartbeat(bus_, *key_, "test planner");
  ASSERT_TRUE(eventually([&] { return arm.last() && arm.last()->planner_alive && gripper.count() > 0; }, 10s))
      << driver_logs();

  constexpr int kPerChannel = testing::kLiveFuzzPackets;  // issue 21: 100,000 of each type against a live process
  std::mt19937_64 rng(16);
  graspflow_msgs::gripper_command_t close{};
  close.header.utime = bus::now_utime();
  close.header.sender = "fuzz";
  close.action = "close";
  graspflow_msgs::heartbeat_t beat{};
  beat.header.sender = "fuzz";
  beat.state = "ok";
  const std::pair<std::string, std::vector<uint8_t>> channels[] = {
      {"GRASPFLOW_ARM_COMMAND", testing::encoded(arm_move(1, 0.4, 0, 1.0))},
      {"GRASPFLOW_GRIPPER_COMMAND", testing::encoded(close)},
      {"GRASPFLOW_PLANNER_HEARTBEAT", testing::encoded(beat)}};
  for (const auto& [channel, valid] : channels) testing::flood(*bus_, channel, valid, kPerChannel, rng);
  std::this_thread::sleep_for(500ms);
  ASSERT_TRUE(arm_proc->running()) << "exit " << arm_proc->exit_status() << "\n" << driver_logs();
  ASSERT_TRUE(gripper_proc->running()) << "exit " << gripper_proc->exit_status() << "\n" << driver_logs();
  const auto good = arm_move(bus::now_utime(), 0.45, 0.05, 1.0);
  const auto sent = Clock::now();
  bus_->publish("GRASPFLOW_ARM_COMMAND", good);
  EXPECT_TRUE(eventually([&] { return arm.last()->last_command_seq == good.command_seq; }, 3s))
      << "the arm driver still takes a good command\n" << driver_logs();
  // Its latency after the flood, for the record (the suite's machine is shared: not asserted).
  RecordProperty("good_command_after_fuzz_ms",
                 std::to_string(std::chrono::duration<double, std::milli>(Clock::now() - sent).count()));
  arm_proc->signal(SIGINT);
  gripper_proc->signal(SIGINT);
  EXPECT_EQ(arm_proc->wait(5s), 0);
  EXPECT_EQ(gripper_proc->wait(5s), 0);
  // Each driver says at exit how many packets it refused, by channel and reason (recorded: UDP
  // drops what the receivers could not keep up with, so fewer than were sent arrive).
  std::string refused;
  for (const std::string& log : {arm_proc->log_text(), gripper_proc->log_text()}) {
    std::istringstream lines(log);
    for (std::string line; std::getline(lines, line);)
      if (line.find(" on GRASPFLOW_") != std::string::npos && line.find("refused") != std::string::npos) refused += line + "; ";
  }
  RecordProperty("refused_by_the_drivers", refused);
  EXPECT_NE(arm_proc->log_text().find("malformed on GRASPFLOW_ARM_COMMAND"), std::string::npos) << driver_logs();
  EXPECT_NE(gripper_proc->log_text().find("malformed on GRASPFLOW_GRIPPER_COMMAND"), std::string::npos)
      << driver_logs();
}

// The same against graspflow run reading images over LCM: it lives through them and goes on
// to the next good image. The test knows the run is listening from its own metrics (a first
// good image completed), not from a sleep: under ThreadSanitizer the start takes seconds.
TEST_F(LcmIntegration, MalformedImagesDoNotEndGraspflowRun) {
  const std::string graph = write("fuzz.yaml", R"(
lcm: { stats_channel: FUZZ_STATS, stats_hz: 20 }
stages:
  capture: { type: capture.lcm, params: { channel: FUZZ_IMAGES, frames: 0, timeout_s: 60 } }
  seen:    { type: report.results, in: { in: capture.image }, params: { require: true } }
)");
  Latest<graspflow_msgs::pipeline_stats_t> stats(*bus_, "FUZZ_STATS");
  auto run = graspflow_run(graph);
  graspflow_msgs::image_t image{};
  image.header.sender = "fuzz";
  image.width = 8;
  image.height = 6;
  image.encoding = "bgr8";
  image.data.assign(8 * 6 * 3, 100);
  image.size = static_cast<int32_t>(image.data.size());
  const auto completed = [&] { return stats.count() > 0 ? stats.last()->completed : int64_t{0}; };
  // A good image every 100 ms until the run has completed one: it is subscribed by then.
  ASSERT_TRUE(eventually(
      [&] {
        image.header.seq = 1;
        image.header.utime = bus::now_utime();
        bus_->publish("FUZZ_IMAGES", image);
        return completed() >= 1;
      },
      30s, 100ms))
      << run->log_text();
  const auto valid = testing::encoded(image);
  std::mt19937_64 rng(24);
  const auto zero = testing::zero_length_string(valid);
  bus_->publish_raw("FUZZ_IMAGES", zero.data(), static_cast<unsigned>(zero.size()));
  // Only packets that cannot decode: one that does would be a frame.
  testing::flood_undecodable(*bus_, "FUZZ_IMAGES", valid, testing::kLiveFuzzPackets, rng);
  std::this_thread::sleep_for(300ms);
  ASSERT_TRUE(run->running()) << "exit " << run->exit_status() << "\n" << run->log_text();
  const int64_t before = completed();
  image.header.seq = 2;
  image.header.utime = bus::now_utime();
  bus_->publish("FUZZ_IMAGES", image);
  EXPECT_TRUE(eventually([&] { return completed() > before; }, 30s)) << "the good image after the fuzz\n"
                                                                     << run->log_text();
  run->signal(SIGINT);
  ASSERT_EQ(run->wait(30s), 0) << run->log_text();
  EXPECT_NE(run->log_text().find("dropped before the pipeline"), std::string::npos) << run->log_text();
}

// The watchdog trusts only signed, fresh, new heartbeats: unsigned and forged ones leave the
// planner lost, and a genuine one sent again and again (a recording replayed) counts once.
TEST_F(LcmIntegration, AForgedOrReplayedHeartbeatDoesNotKeepTheWatchdogQuiet) {
  Latest<graspflow_msgs::arm_status_t> arm(*bus_, "GRASPFLOW_ARM_STATUS");
  auto arm_proc = arm_driver();
  ASSERT_TRUE(eventually([&] { return arm.count() > 0; }, 10s)) << driver_logs();
  graspflow_msgs::heartbeat_t hb{};
  hb.header.sender = "intruder";
  hb.period_us = 50000;
  hb.state = "ok";
  const bus::CommandKey wrong(std::vector<uint8_t>(32, 3));
  for (int i = 0; i < 20; ++i) {
    hb.header.seq = hb.header.utime = bus::now_utime();
    std::fill(std::begin(hb.hmac), std::end(hb.hmac), 0);
    bus_->publish("GRASPFLOW_PLANNER_HEARTBEAT", hb);
    wrong.sign(hb);
    bus_->publish("GRASPFLOW_PLANNER_HEARTBEAT", hb);
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_FALSE(arm.last()->planner_alive) << "unsigned and forged beats do not count";

  hb.header.sender = "test planner";
  hb.header.seq = hb.header.utime = bus::now_utime();
  key_->sign(hb);
  bus_->publish("GRASPFLOW_PLANNER_HEARTBEAT", hb);
  ASSERT_TRUE(eventually([&] { return arm.last()->planner_alive; }, 2s)) << "a genuine beat counts";
  for (int i = 0; i < 30; ++i) {
    bus_->publish("GRASPFLOW_PLANNER_HEARTBEAT", hb);  // the same beat again
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_FALSE(arm.last()->planner_alive) << "1.5 s of the same beat: the planner is lost after 0.5 s";
  arm_proc->signal(SIGINT);
  EXPECT_EQ(arm_proc->wait(5s), 0);
  const std::string log = arm_proc->log_text();
  for (const char* reason : {"refused: unsigned", "refused: forged", "refused: replayed", "refused: stale"})
    EXPECT_NE(log.find(reason), std::string::npos) << reason << "\n" << log;
}

// The planner stalls mid-motion (SIGSTOP): its heartbeat stops, the arm driver holds the arm.
// When it goes on, act.grasp sees the held arm and sends its step again; the grasp completes.
TEST_F(LcmIntegration, AfterAHoldThePlannerSendsItsStepAgainAndTheGraspCompletes) {
  Latest<graspflow_msgs::arm_status_t> arm(*bus_, "GRASPFLOW_ARM_STATUS");
  Latest<graspflow_msgs::gripper_status_t> gripper(*bus_, "GRASPFLOW_GRIPPER_STATUS");
  std::unique_ptr<Process> arm_proc, gripper_proc;
  auto run = start_grasp(arm, gripper, arm_proc, gripper_proc);
  ASSERT_TRUE(run) << driver_logs();
  ASSERT_TRUE(eventually([&] { return arm.last()->state == "moving"; }, 240s)) << run->log_text();
  run->signal(SIGSTOP);
  const bool held = eventually([&] { return arm.last()->state == "holding"; }, 3s);
  std::this_thread::sleep_for(500ms);
  run->signal(SIGCONT);
  ASSERT_TRUE(held) << "the arm was not held while the planner was silent\n" << driver_logs();
  ASSERT_EQ(run->wait(240s), 0) << run->log_text() << driver_logs();
  ASSERT_TRUE(eventually([&] { return arm.last()->last_phase == "lift" && arm.last()->at_goal; }, 5s));
  EXPECT_TRUE(gripper.last()->holding);
  EXPECT_GE(arm.last()->accepted, 4) << "the held step once more, then the rest";
}

TEST_F(LcmIntegration, TheJavaTypesDecodeAMessageTheCppSidePublished) {
  Process java({"java", "-cp", std::string(GRASPFLOW_MSGS_JAR) + ":" + GRASPFLOW_LCM_JAVA_JAR + ":" + GRASPFLOW_JAVA_TEST_DIR,
                "DecodeCheck", url_, "TEST_PLAN"},
               (dir_ / "java.log").string());
  graspflow_msgs::grasp_plan_t plan;
  plan.header.seq = 42;
  plan.header.utime = bus::now_utime();
  plan.header.sender = "graspflow/test/publish";
  plan.candidates.resize(2);
  plan.num_candidates = 2;
  plan.candidates[0].base_position[0] = 0.375;
  plan.candidates[0].rejected_because = "table: too low";
  plan.candidates[1].feasible = true;
  int status = -1;
  for (int i = 0; i < 600 && status < 0; ++i) {  // until Java has started and heard one
    bus_->publish("TEST_PLAN", plan);
    status = java.wait(50ms);
  }
  ASSERT_EQ(status, 0) << java.log_text();
  EXPECT_NE(java.log_text().find("seq=42 sender=graspflow/test/publish candidates=2 base_x=0.375 feasible=true "
                                 "rejected=table: too low"),
            std::string::npos)
      << java.log_text();
}

TEST_F(LcmIntegration, ReplayingARecordedLogReproducesTheSameDetections) {
  // A small simulated run that publishes its left images and its corners, recorded by lcm-logger.
  const auto chain = [](const std::string& image) {
    return R"(
  segment: { type: segment.chroma_key, in: { image: )" + image + R"( } }
  flow:
    type: flow.dis
    in: { image: { from: )" + image + R"(, window: 2 }, foreground: { from: segment.foreground, window: 2 } }
  border:  { type: border.score, in: { foreground: segment.foreground, flow: flow.flow } }
  corners: { type: corners.ransac, in: { border: border.border, image: )" + image + R"( } }
)";
  };
  const std::string record = write("record.yaml", R"(
graph: record
stages:
  capture: { type: capture.synthetic_towel, params: { views: 8, width: 544, height: 408, noise: 0, rate: 2 } }
)" + chain("capture.left") + R"(
  images:  { type: publish.lcm, in: { in: capture.left }, params: { channel: REC_LEFT, encoding: png } }
  found:   { type: publish.lcm, in: { in: corners.corners }, params: { channel: REC_CORNERS } }
)");
  const std::string log_path = (dir_ / "run.lcmlog").string();
  // Images of a few hundred kB arrive in bursts of UDP fragments: give the logger a large buffer.
  Process logger({"lcm-logger", "--lcm-url=" + url_ + "&recv_buf_size=4194304", "-c", "REC_.*", "-f", log_path},
                 (dir_ / "logger.log").string());
  std::this_thread::sleep_for(500ms);  // the logger subscribes
  auto run = graspflow_run(record);
  ASSERT_EQ(run->wait(240s), 0) << run->log_text();
  std::this_thread::sleep_for(500ms);
  logger.signal(SIGINT);
  ASSERT_EQ(logger.wait(5s), 0) << logger.log_text();

  std::vector<graspflow_msgs::corners2d_t> recorded;
  int images = 0;
  std::string image_seqs;
  {
    lcm::LogFile log(log_path, "r");
    ASSERT_TRUE(log.good());
    while (const lcm::LogEvent* ev = log.readNextEvent()) {
      if (ev->channel == "REC_LEFT") {
        ++images;
        graspflow_msgs::image_t m;
        if (m.decode(ev->data, 0, ev->datalen) >= 0) image_seqs += " " + std::to_string(m.header.seq);
      }
      if (ev->channel != "REC_CORNERS") continue;
      graspflow_msgs::corners2d_t m;
      ASSERT_GE(m.decode(ev->data, 0, ev->datalen), 0);
      recorded.push_back(m);
    }
  }
  ASSERT_EQ(images, 8) << "every image is in the log; these are:" << image_seqs << "\n" << logger.log_text();
  ASSERT_GE(recorded.size(), 3u) << "corners.ransac publishes only frames where it found corners";

  Latest<graspflow_msgs::corners2d_t> replayed(*bus_, "REPLAY_CORNERS");
  const std::string replay = write("replay.yaml", R"(
graph: replay
stages:
  capture: { type: capture.lcm, params: { log: ")" + log_path + R"(", channel: REC_LEFT } }
)" + chain("capture.image") + R"(
  found:   { type: publish.lcm, in: { in: corners.corners }, params: { channel: REPLAY_CORNERS } }
)");
  auto second = graspflow_run(replay);
  ASSERT_EQ(second->wait(240s), 0) << second->log_text();
  ASSERT_TRUE(eventually([&] { return replayed.count() == recorded.size(); }, 5s)) << replayed.count();
  const auto again = replayed.all();
  for (size_t i = 0; i < recorded.size(); ++i) {
    ASSERT_EQ(again[i].header.seq, recorded[i].header.seq) << "the same frames have corners";
    ASSERT_EQ(again[i].corners.size(), recorded[i].corners.size()) << "frame " << recorded[i].header.seq;
    for (size_t k = 0; k < again[i].corners.size(); ++k) {
      EXPECT_EQ(again[i].corners[k].tip[0], recorded[i].corners[k].tip[0]) << "frame " << i;
      EXPECT_EQ(again[i].corners[k].tip[1], recorded[i].corners[k].tip[1]) << "frame " << i;
      EXPECT_EQ(again[i].corners[k].ray_a[0], recorded[i].corners[k].ray_a[0]) << "frame " << i;
      EXPECT_EQ(again[i].corners[k].inliers, recorded[i].corners[k].inliers) << "frame " << i;
    }
  }
}

}  // namespace
}  // namespace graspflow
