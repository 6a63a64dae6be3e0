// lcm_bench: what LCM costs graspflow, on loopback, with the real arm driver process.
//
// 1. Command latency: signed arm commands published at 200 Hz (the goal alternating, so each
//    one changes something) and, for each, the time until the first arm_status_t that names
//    it arrives back: the driver's immediate status after taking a command. p50, p99, max.
// 2. Publishing per frame: graphs/towel_grasp.yaml run with both drivers up; the time its
//    publish.lcm stages spend per frame (encoding and sending corners2d, corners3d and the grasp
//    plan): their CPU time per frame, from the engine's own per-stage figures; and the p99 of
//    one call's wall time, which also counts waiting for a core.
//
//   lcm_bench [--repeats N] [--commands N] [--json FILE] [--markdown FILE]
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <condition_variable>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

#include "bench/measure.h"
#include "bus/bus.h"
#include "bus/heartbeat.h"
#include "bus/signing.h"
#include "engine/scheduler.h"
#include "graspflow_msgs/arm_command_t.hpp"
#include "graspflow_msgs/arm_status_t.hpp"
#include "graspflow_msgs/heartbeat_t.hpp"

using namespace graspflow;
using Clock = std::chrono::steady_clock;

namespace {

pid_t spawn(std::vector<std::string> argv) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> args;
    for (auto& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    freopen("/dev/null", "w", stderr);
    execv(args[0], args.data());
    _exit(127);
  }
  return pid;
}

void stop(pid_t pid) {
  kill(pid, SIGINT);
  waitpid(pid, nullptr, 0);
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 3, commands = 1000;
  std::string json_path, markdown_path;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--commands") && i + 1 < argc) commands = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--json") && i + 1 < argc) json_path = argv[++i];
    else if (!std::strcmp(argv[i], "--markdown") && i + 1 < argc) markdown_path = argv[++i];
    else {
      std::fprintf(stderr, "usage: lcm_bench [--repeats N] [--commands N] [--json FILE] [--markdown FILE]\n");
      return 2;
    }
  }
  const auto dir = std::filesystem::temp_directory_path() / ("lcm_bench_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string key_path = (dir / "key").string();
  std::ofstream(key_path) << *bus::CommandKey::generate_file_text();
  const auto key = bus::CommandKey::load(key_path);
  const std::string url = "udpm://239.255.76.67:" + std::to_string(20000 + getpid() % 30000) + "?ttl=0";
  auto opened = bus::LcmBus::open(url);
  if (!opened || !key) {
    std::fprintf(stderr, "lcm_bench: %s\n", (key ? opened.message() : key.message()).c_str());
    return 1;
  }
  const std::shared_ptr<bus::LcmBus> lcm = *opened;

  // --- 1. command to status --------------------------------------------------------------
  std::mutex mutex;
  std::condition_variable cv;
  std::map<int64_t, Clock::time_point> sent, answered;
  std::atomic<int64_t> boot_id{0};
  auto sub = lcm->subscribe<graspflow_msgs::arm_status_t>(
      "GRASPFLOW_ARM_STATUS", [&](const graspflow_msgs::arm_status_t& s, const bus::LcmBus::Received&) {
        const auto now = Clock::now();
        std::lock_guard lock(mutex);
        boot_id = s.boot_id;  // commands must name the driver's current run
        if (sent.count(s.last_command_seq) && !answered.count(s.last_command_seq)) answered[s.last_command_seq] = now;
        cv.notify_all();
      });
  std::atomic<bool> beating{true};
  std::thread heartbeat([&] {
    bus::HeartbeatSender beat(lcm, "GRASPFLOW_PLANNER_HEARTBEAT", "lcm_bench", 20, *key);
    while (beating) {
      beat.beat_if_due([] { return std::string("ok"); });
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  const pid_t arm = spawn({GRASPFLOW_ARM_DRIVER, "--lcm-url", url, "--key-file", key_path});
  std::this_thread::sleep_for(std::chrono::seconds(1));

  nlohmann::json out;
  std::vector<double> p50s, p99s, maxes;
  int64_t seq = bus::now_utime();
  int lost = 0;
  for (int r = 0; r < repeats; ++r) {
    std::vector<double> ms;
    {
      std::lock_guard lock(mutex);
      sent.clear();
      answered.clear();
    }
    for (int i = 0; i < commands; ++i) {
      graspflow_msgs::arm_command_t c{};
      c.header.seq = i;
      c.header.sender = "lcm_bench";
      c.command_seq = ++seq;
      c.boot_id = boot_id;
      c.action = "move";
      c.phase = "bench";
      c.position[0] = i % 2 ? 0.5 : 0.4;
      c.position[2] = 1.0;
      c.max_speed = 0.2;
      c.header.utime = bus::now_utime();
      key->sign(c);
      {
        std::lock_guard lock(mutex);
        sent[c.command_seq] = Clock::now();
      }
      lcm->publish("GRASPFLOW_ARM_COMMAND", c);
      std::unique_lock lock(mutex);
      cv.wait_for(lock, std::chrono::milliseconds(5), [&] { return answered.count(c.command_seq) > 0; });
      lock.unlock();
      std::this_thread::sleep_for(std::chrono::microseconds(2000));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    std::lock_guard lock(mutex);
    for (const auto& [s, t] : sent) {
      auto it = answered.find(s);
      if (it == answered.end()) {
        ++lost;
        continue;
      }
      ms.push_back(std::chrono::duration<double, std::milli>(it->second - t).count());
    }
    if (ms.empty()) {
      std::fprintf(stderr, "lcm_bench: the arm driver answered nothing (is multicast routed? tools/lcm-loopback)\n");
      stop(arm);
      return 1;
    }
    p50s.push_back(quantile(ms, 0.5));
    p99s.push_back(quantile(ms, 0.99));
    maxes.push_back(*std::max_element(ms.begin(), ms.end()));
  }
  stop(arm);
  beating = false;
  heartbeat.join();
  const auto p50 = bench::spread(p50s), p99 = bench::spread(p99s), mx = bench::spread(maxes);
  out["command_latency_ms"] = {{"commands_per_run", commands}, {"runs", repeats}, {"p50", p50.median},
                               {"p50_min", p50.min}, {"p50_max", p50.max}, {"p99", p99.median},
                               {"p99_min", p99.min}, {"p99_max", p99.max}, {"max", mx.median}, {"unanswered", lost}};

  // --- 2. publishing per frame in the grasp graph ----------------------------------------
  const pid_t arm2 = spawn({GRASPFLOW_ARM_DRIVER, "--lcm-url", url, "--key-file", key_path});
  const pid_t gripper = spawn({GRASPFLOW_GRIPPER_DRIVER, "--lcm-url", url, "--key-file", key_path});
  std::this_thread::sleep_for(std::chrono::seconds(1));
  Overrides o;
  o.sets = {"lcm.url=" + url, "act.key_file=" + key_path};
  const Graph g = bench::load_or_exit(std::string(GRASPFLOW_SOURCE_DIR) + "/graphs/towel_grasp.yaml", o, false);
  std::vector<double> publish_ms, publish_p99, frame_ms;
  for (int r = 0; r < repeats; ++r) {
    RunOptions options;
    options.cpu_time = true;  // wall time would also count the waits for a core, as towel_bench explains
    Scheduler s(g, options);
    RunResult result = s.run();
    if (!result.status.is_ok()) {
      std::fprintf(stderr, "lcm_bench: %s\n", result.status.message().c_str());
      stop(arm2);
      stop(gripper);
      return 1;
    }
    double busy = 0, worst = 0, all = 0;
    for (size_t i = 0; i < result.stats.stages.size(); ++i) {
      all += static_cast<double>(result.stats.stages[i].cpu_ns);
      if (result.stats.stage_names[i].rfind("publish_", 0) != 0) continue;
      busy += static_cast<double>(result.stats.stages[i].cpu_ns);
      worst = std::max(worst, static_cast<double>(result.stats.stages[i].latency.quantile_ns(0.99)) / 1e6);
    }
    const double frames = static_cast<double>(result.stats.frames_completed);
    publish_ms.push_back(busy / 1e6 / frames);
    publish_p99.push_back(worst);
    frame_ms.push_back(all / 1e6 / frames);
  }
  stop(arm2);
  stop(gripper);
  std::filesystem::remove_all(dir);
  const auto pub = bench::spread(publish_ms), pub99 = bench::spread(publish_p99), work = bench::spread(frame_ms);
  out["publish_per_frame_ms"] = {{"median", pub.median}, {"min", pub.min}, {"max", pub.max},
                                 {"worst_stage_p99_ms", pub99.median}, {"all_stages_ms_per_frame", work.median}};

  char md[2048];
  std::snprintf(md, sizeof md,
                "| figure | median | min | max | goal |\n|---|---:|---:|---:|---|\n"
                "| command to the arm's status, p50 (ms) | %.3f | %.3f | %.3f | |\n"
                "| command to the arm's status, p99 (ms) | %.3f | %.3f | %.3f | under 5 |\n"
                "| command to the arm's status, max (ms) | %.3f | %.3f | %.3f | |\n"
                "| publishing per frame, towel_grasp.yaml, CPU (ms) | %.3f | %.3f | %.3f | under 1 |\n"
                "| slowest publish.lcm call, p99 wall (ms) | %.3f | %.3f | %.3f | |\n\n"
                "%d runs of %d commands at 200 Hz (%d unanswered); %d runs of the 16-frame grasp graph, whose "
                "stages take %.0f ms of CPU per frame in all.\n",
                p50.median, p50.min, p50.max, p99.median, p99.min, p99.max, mx.median, mx.min, mx.max, pub.median,
                pub.min, pub.max, pub99.median, pub99.min, pub99.max, repeats, commands, lost, repeats, work.median);
  std::printf("%s", md);
  if (!json_path.empty()) std::ofstream(json_path) << out.dump(2) << "\n";
  if (!markdown_path.empty()) std::ofstream(markdown_path) << md;
  return 0;
}
