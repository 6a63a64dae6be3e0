// graspflow-arm-driver: takes signed arm commands over LCM, checks each, moves the arm
// (simulated here; drivers/arm/backend.h is the seam for a real one), publishes its status and
// a heartbeat, and holds the arm still when the planner's heartbeat stops. docs/drivers.md.
#include <cmath>
#include <cstdio>
#include <mutex>

#include <CLI/CLI.hpp>

#include "bus/bus.h"
#include "bus/signing.h"
#include "drivers/arm/simulated_arm.h"
#include "drivers/common/activity_trace.h"
#include "drivers/common/guard.h"
#include "drivers/common/runtime.h"
#include "graspflow_msgs/arm_command_t.hpp"
#include "graspflow_msgs/arm_status_t.hpp"

using namespace graspflow;
using namespace graspflow::drivers;

namespace {

struct Options {
  std::string url = bus::kDefaultUrl;
  std::string key_file;
  std::string prefix = "GRASPFLOW_ARM";
  std::string planner_heartbeat = "GRASPFLOW_PLANNER_HEARTBEAT";
  double status_hz = 50;
  double heartbeat_hz = 10;
  double planner_timeout_s = 0.5;
  double max_age_s = 0.5;
  std::string workspace = "0.1,1.0,-0.6,0.6,0.3,1.6";
  std::string wrist_limits_deg = "180,110,180";
  std::string home = "0.3,0,1.0";
  std::string world_truth;
  std::string tool = "right";
  double world_wait_s = 3;
  std::string trace;
  ArmDynamics dynamics;
};

char g_detail[256];
const char* detail(const char* format, double a = 0, double b = 0, double c = 0) {
  std::snprintf(g_detail, sizeof g_detail, format, a, b, c);
  return g_detail;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"graspflow-arm-driver: checks signed arm commands from LCM and carries them out on a simulated arm"};
  app.add_option("--lcm-url", o.url, "LCM URL (ttl=0: this machine only)")->capture_default_str();
  app.add_option("--key-file", o.key_file, "The key shared with the planner (graspflow keygen FILE)")->required();
  app.add_option("--channel-prefix", o.prefix, "Channels PREFIX_COMMAND, _STATUS, _REJECTED, _HEARTBEAT")
      ->capture_default_str();
  app.add_option("--planner-heartbeat", o.planner_heartbeat, "The planner's heartbeat channel")->capture_default_str();
  app.add_option("--planner-timeout-s", o.planner_timeout_s, "Hold the arm when the planner is silent this long")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--status-hz", o.status_hz, "Status messages per second")->capture_default_str()
      ->check(CLI::Range(1.0, 1000.0));
  app.add_option("--heartbeat-hz", o.heartbeat_hz, "Heartbeats per second")->capture_default_str()
      ->check(CLI::Range(0.1, 100.0));
  app.add_option("--max-age-s", o.max_age_s, "Reject commands older than this")->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--workspace", o.workspace, "Workspace box, base frame: xmin,xmax,ymin,ymax,zmin,zmax (m)")
      ->capture_default_str();
  app.add_option("--wrist-limits-deg", o.wrist_limits_deg, "Joint limits of the wrist: |roll|,|pitch|,|yaw| at most")
      ->capture_default_str();
  app.add_option("--home", o.home, "Where the simulated arm starts: x,y,z (m)")->capture_default_str();
  app.add_option("--max-speed", o.dynamics.max_speed, "Speed limit of the tool point (m/s)")->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--max-accel", o.dynamics.max_accel, "Acceleration limit (m/s^2)")->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--start-from-world", o.world_truth,
                 "Simulation: start where this world truth channel (graspflow-world's WORLD_TRUTH) says --tool is");
  app.add_option("--trace", o.trace,
                 "Write a Chrome/Perfetto trace of the commands (one slice per command, until its motion ended) "
                 "to FILE at exit; graspflow trace merges it with the graphs'");
  app.add_option("--tool", o.tool, "Simulation: the world's name of this arm's tool (left, right)")->capture_default_str();
  app.add_option("--world-wait-s", o.world_wait_s, "Simulation: how long to wait for the world's truth at start")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);

  const std::string sender = "graspflow-arm-driver";
  auto ws_list = parse_list(o.workspace, 6, "--workspace");
  auto wrist_list = parse_list(o.wrist_limits_deg, 3, "--wrist-limits-deg");
  auto home_list = parse_list(o.home, 3, "--home");
  for (const auto* list : {&ws_list, &wrist_list, &home_list})
    if (!*list) {
      std::fprintf(stderr, "%s: %s\n", sender.c_str(), list->message().c_str());
      return 2;
    }
  const std::vector<double>&ws = *ws_list, &wrist = *wrist_list, &home = *home_list;
  int exit_code = 0;
  auto connection = connect(sender, o.key_file, o.url, exit_code);
  if (!connection) return exit_code;
  const std::shared_ptr<bus::LcmBus> lcm = connection->bus;
  install_stop_signals();

  const std::string command_channel = o.prefix + "_COMMAND", status_channel = o.prefix + "_STATUS";
  CommandGuard guard(sender, lcm, o.prefix + "_REJECTED", connection->key, {o.max_age_s, 0.05}, random_boot_id());
  HeartbeatWatch planner(lcm, o.planner_heartbeat, o.planner_timeout_s, connection->key, {o.max_age_s, 0.05});

  std::mutex mutex;  // the arm and what the status says of the commands
  ArmPose start{{home[0], home[1], home[2]}, {0, 0, 0}};
  if (!o.world_truth.empty()) {
    if (const auto tool = tool_from_world(lcm, o.world_truth, o.tool, o.world_wait_s)) {
      start = ArmPose{{tool->position[0], tool->position[1], tool->position[2]}, {tool->rpy[0], tool->rpy[1], tool->rpy[2]}};
      std::fprintf(stderr, "graspflow-arm-driver: starting where %s says the %s tool is: %.3f, %.3f, %.3f\n",
                   o.world_truth.c_str(), o.tool.c_str(), start.position[0], start.position[1], start.position[2]);
    } else {
      std::fprintf(stderr, "graspflow-arm-driver: no '%s' tool on %s within %.1f s: starting at --home\n", o.tool.c_str(),
                   o.world_truth.c_str(), o.world_wait_s);
    }
  }
  SimulatedArm arm(start, o.dynamics);
  ActivityTrace trace(sender);
  int64_t last_seq = 0, status_seq = bus::now_utime();  // numbered from the clock: see bus/signed_screen.h
  std::string last_phase;
  bool commanded = false, held_for_planner = false, told_to_hold = false;

  const auto publish_status = [&] {  // with `mutex` held
    const ArmState s = arm.state();
    graspflow_msgs::arm_status_t m;
    m.header.seq = ++status_seq;
    m.boot_id = guard.boot_id();
    m.header.utime = bus::now_utime();
    m.header.sender = sender;
    m.planner_alive = planner.alive();
    m.at_goal = commanded && !s.moving && !held_for_planner && !told_to_hold;
    m.state = held_for_planner || told_to_hold ? "holding" : s.moving ? "moving" : m.at_goal ? "at_goal" : "idle";
    m.last_command_seq = last_seq;
    m.last_phase = last_phase;
    for (int i = 0; i < 3; ++i) {
      m.position[i] = s.pose.position[i];
      m.rpy[i] = s.pose.rpy[i];
      m.goal[i] = s.goal.position[i];
    }
    m.speed = s.speed;
    m.accepted = guard.accepted();
    m.rejected = guard.rejected();
    guard.sign(m);
    lcm->publish(status_channel, m);
  };

  // The numbers, once the envelope has passed: ok, or refused with the reason and the detail.
  const auto check_numbers = [&](const graspflow_msgs::arm_command_t& c) -> Status {
    if (c.action != "move" && c.action != "hold") return Status::refused("unknown_action", "action '" + clipped(c.action) + "'");
    if (c.action == "hold") return Status::ok();
    if (!all_finite(c.position, c.rpy) || !std::isfinite(c.max_speed)) return Status::refused("not_finite", "a NaN or infinite value");
    for (int i = 0; i < 3; ++i)
      if (c.position[i] < ws[2 * i] || c.position[i] > ws[2 * i + 1])
        return Status::refused("workspace", std::string(1, "xyz"[i]) + detail(" = %.3f m outside %.3f to %.3f", c.position[i],
                                                               ws[2 * i], ws[2 * i + 1]));
    for (int i = 0; i < 3; ++i)
      if (std::abs(c.rpy[i]) > wrist[i] * M_PI / 180)
        return Status::refused("joint_limit", std::string(i == 0 ? "roll" : i == 1 ? "pitch" : "yaw") +
                                   detail(" %.1f deg beyond %.1f", c.rpy[i] * 180 / M_PI, wrist[i]));
    if (!(c.max_speed > 0) || c.max_speed > o.dynamics.max_speed)
      return Status::refused("speed", detail("max_speed %.3f m/s outside (0, %.3f]", c.max_speed, o.dynamics.max_speed));
    return Status::ok();
  };

  auto sub = lcm->subscribe<graspflow_msgs::arm_command_t>(
      command_channel, [&](const graspflow_msgs::arm_command_t& c, const bus::LcmBus::Received& r) {
        if (!guard.admit(c, planner.alive(), command_channel, check_numbers)) return;
        std::lock_guard lock(mutex);
        guard.accept(c.header, c.command_seq);
        trace.begin(clipped(c.phase, 32) + " (" + c.action + ")", c.command_seq, c.header, r.recv_utime);
        last_seq = c.command_seq;
        last_phase = clipped(c.phase, 32);
        commanded = true;
        held_for_planner = false;
        told_to_hold = c.action == "hold";
        if (told_to_hold)
          arm.hold();
        else
          arm.move_to(ArmPose{{c.position[0], c.position[1], c.position[2]}, {c.rpy[0], c.rpy[1], c.rpy[2]}},
                      c.max_speed);
        publish_status();  // at once: the planner's wait for it is the command's latency
      });

  std::fprintf(stderr, "graspflow-arm-driver: listening on %s (%s), status at %.0f Hz, boot %lld\n",
               command_channel.c_str(), lcm->url().c_str(), o.status_hz, static_cast<long long>(guard.boot_id()));
  Every status_due(o.status_hz);
  run_loop(
      lcm, connection->key, sender, o.prefix + "_HEARTBEAT",
      std::chrono::microseconds(static_cast<int64_t>(1e6 / o.heartbeat_hz)), std::chrono::microseconds(2000),
      [&](double dt) {
        std::lock_guard lock(mutex);
        if (!planner.alive() && !held_for_planner && arm.state().moving) {
          arm.hold();
          held_for_planner = true;
          std::fprintf(stderr, "graspflow-arm-driver: the planner's heartbeat is gone: holding the arm\n");
        }
        arm.step(dt);
        if (!arm.state().moving) trace.end();
        if (status_due.due()) publish_status();
      },
      [&] {
        std::lock_guard lock(mutex);
        return std::string(held_for_planner ? "holding" : "ok");
      });

  report_refused_packets(sender, *lcm, planner);
  if (!o.trace.empty() && !trace.write(o.trace)) std::fprintf(stderr, "%s: cannot write %s\n", sender.c_str(), o.trace.c_str());
  std::fprintf(stderr, "graspflow-arm-driver: stopped; %lld commands accepted, %lld rejected\n",
               static_cast<long long>(guard.accepted()), static_cast<long long>(guard.rejected()));
  return 0;
}
