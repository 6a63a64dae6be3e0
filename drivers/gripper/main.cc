// graspflow-gripper-driver: takes signed gripper commands over LCM, checks each, opens and
// closes a simulated two-finger gripper (drivers/gripper/backend.h is the seam for a real one),
// and publishes its status and a heartbeat. docs/drivers.md.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>

#include <CLI/CLI.hpp>

#include "bus/bus.h"
#include "bus/signing.h"
#include "drivers/common/activity_trace.h"
#include "drivers/common/guard.h"
#include "drivers/common/runtime.h"
#include "drivers/gripper/simulated_fingertip.h"
#include "drivers/gripper/simulated_gripper.h"
#include "graspflow_msgs/gripper_command_t.hpp"
#include "graspflow_msgs/gripper_status_t.hpp"
#include "graspflow_msgs/world_truth_t.hpp"
#include "tactile/message.h"

using namespace graspflow;
using namespace graspflow::drivers;

int main(int argc, char** argv) {
  std::string url = bus::kDefaultUrl, key_file, prefix = "GRASPFLOW_GRIPPER",
              planner_heartbeat = "GRASPFLOW_PLANNER_HEARTBEAT";
  double status_hz = 50, heartbeat_hz = 10, planner_timeout_s = 0.5, max_age_s = 0.5;
  double max_width = 0.10, max_force = 40, max_speed = 0.1, object_width = 0.004, world_wait_s = 3;
  std::string world_truth, holding_world, tool = "right", tactile_dir, trace_file;
  int tactile_material = 2;
  double rub_s = -1;
  CLI::App app{"graspflow-gripper-driver: checks signed gripper commands from LCM and carries them out on a "
               "simulated gripper"};
  app.add_option("--lcm-url", url, "LCM URL (ttl=0: this machine only)")->capture_default_str();
  app.add_option("--key-file", key_file, "The key shared with the planner (graspflow keygen FILE)")->required();
  app.add_option("--channel-prefix", prefix, "Channels PREFIX_COMMAND, _STATUS, _REJECTED, _HEARTBEAT")
      ->capture_default_str();
  app.add_option("--planner-heartbeat", planner_heartbeat, "The planner's heartbeat channel")->capture_default_str();
  app.add_option("--planner-timeout-s", planner_timeout_s, "Commands wait for a planner heard within this")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--status-hz", status_hz, "Status messages per second")->capture_default_str()
      ->check(CLI::Range(1.0, 1000.0));
  app.add_option("--heartbeat-hz", heartbeat_hz, "Heartbeats per second")->capture_default_str()
      ->check(CLI::Range(0.1, 100.0));
  app.add_option("--max-age-s", max_age_s, "Reject commands older than this")->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--max-width", max_width, "Widest opening (m)")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--max-force", max_force, "Strongest grip (N)")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--max-speed", max_speed, "Fastest finger speed (m/s)")->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--object-width", object_width, "Simulation: the width of what lies between the fingers (m)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app.add_option("--start-from-world", world_truth,
                 "Simulation: start as open as this world truth channel (graspflow-world's WORLD_TRUTH) says --tool is");
  app.add_option("--holding-from-world", holding_world,
                 "Simulation: whether closed fingers hold cloth comes from this world truth channel (its --tool "
                 "gripper's held nodes), not from --object-width alone: a grasp beside the cloth, or cloth that slid "
                 "out, is not holding");
  app.add_option("--trace", trace_file,
                 "Write a Chrome/Perfetto trace of the commands (one slice per command, until the jaws stood "
                 "still or the rub's readings went out) to FILE at exit; graspflow trace merges it with the graphs'");
  app.add_option("--tool", tool, "Simulation: the world's name of this gripper (left, right)")->capture_default_str();
  app.add_option("--world-wait-s", world_wait_s, "Simulation: how long to wait for the world's truth at start")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app.add_option("--tactile-recordings", tactile_dir,
                 "Simulation: BioTac recordings (matM/matM_N_bio.csv) a rub replays on PREFIX_TACTILE; without, a rub "
                 "is refused");
  app.add_option("--tactile-material", tactile_material, "Simulation: the material the fingers hold (its M)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--rub-s", rub_s, "Simulation: how long a rub takes; below 0: as long as its recording")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  const std::string sender = "graspflow-gripper-driver";
  int exit_code = 0;
  auto connection = connect(sender, key_file, url, exit_code);
  if (!connection) return exit_code;
  const std::shared_ptr<bus::LcmBus> lcm = connection->bus;
  install_stop_signals();

  const std::string command_channel = prefix + "_COMMAND", status_channel = prefix + "_STATUS";
  CommandGuard guard(sender, lcm, prefix + "_REJECTED", connection->key, {max_age_s, 0.05}, random_boot_id());
  HeartbeatWatch planner(lcm, planner_heartbeat, planner_timeout_s, connection->key, {max_age_s, 0.05});

  std::mutex mutex;
  double start_width = max_width;
  std::string last_action = "open";  // the simulated gripper starts open, or as the world has it
  if (!world_truth.empty()) {
    if (const auto found = tool_from_world(lcm, world_truth, tool, world_wait_s)) {
      start_width = std::clamp(found->opening_m, 0.0, max_width);
      if (found->closed) last_action = "close";
      std::fprintf(stderr, "graspflow-gripper-driver: starting as %s says the %s gripper is: %.4f m open%s\n",
                   world_truth.c_str(), tool.c_str(), start_width, found->closed ? ", closed" : "");
    } else {
      std::fprintf(stderr, "graspflow-gripper-driver: no '%s' gripper on %s within %.1f s: starting open\n",
                   tool.c_str(), world_truth.c_str(), world_wait_s);
    }
  }
  // Closed on cloth, as the world says: the fingers stand on it, pressing, holding (a cell that
  // starts with a towel held, graspflow-world --scene hanging or two_corners).
  const bool start_holding = last_action == "close" && object_width > 0;
  SimulatedGripper gripper(start_holding ? std::max(start_width, object_width) : start_width, object_width);
  ActivityTrace trace(sender);
  if (start_holding) {
    gripper.move_to(0, std::min(20.0, max_force), max_speed);
    gripper.step(0);
  }
  // --holding-from-world: what the world last said this tool holds (nothing until it speaks).
  bool world_holds = false;
  double world_slid_m = 0;  // and how far it says the held cloth has slid in the fingers
  bus::LcmBus::Subscription world_sub;
  if (!holding_world.empty())
    world_sub = lcm->subscribe<graspflow_msgs::world_truth_t>(
        holding_world, [&](const graspflow_msgs::world_truth_t& m, const bus::LcmBus::Received&) {
          for (const auto& g : m.grippers)
            if (g.name == tool) {
              std::lock_guard lock(mutex);
              world_holds = g.num_held > 0;
              world_slid_m = g.slid_m;
            }
        });
  const auto holding = [&] {  // with `mutex` held
    return gripper.state().holding && (holding_world.empty() || world_holds);
  };
  std::optional<SimulatedFingertip> fingertip;
  if (!tactile_dir.empty()) {
    auto opened = SimulatedFingertip::open(tactile_dir, tactile_material);
    if (!opened) {
      std::fprintf(stderr, "graspflow-gripper-driver: %s\n", opened.message().c_str());
      return 2;
    }
    fingertip = std::move(*opened);
  }
  // A rub in progress: its readings go out on PREFIX_TACTILE when it ends.
  std::optional<tactile::TactileWindow> rubbing;
  std::chrono::steady_clock::time_point rub_ends{};
  int64_t rubs = 0, tactile_seq = 0;
  int64_t last_seq = 0, status_seq = bus::now_utime();  // numbered from the clock: see bus/signed_screen.h

  const auto publish_status = [&] {  // with `mutex` held
    const GripperState s = gripper.state();
    graspflow_msgs::gripper_status_t m;
    m.header.seq = ++status_seq;
    m.boot_id = guard.boot_id();
    m.header.utime = bus::now_utime();
    m.header.sender = sender;
    m.state = s.moving ? "moving" : rubbing ? "rubbing" : last_action == "open" ? "open" : "closed";
    m.last_command_seq = last_seq;
    m.width_m = s.width_m;
    m.force_n = s.force_n;
    m.holding = holding();
    m.slip_m = holding_world.empty() || !m.holding ? 0.0 : world_slid_m;
    m.accepted = guard.accepted();
    m.rejected = guard.rejected();
    guard.sign(m);
    lcm->publish(status_channel, m);
  };

  char buf[200];
  const auto check_numbers = [&](const graspflow_msgs::gripper_command_t& c) -> Status {
    if (c.action != "open" && c.action != "close" && c.action != "rub")
      return Status::refused("unknown_action", "action '" + clipped(c.action) + "' (open, close or rub)");
    if (c.action == "rub") {
      if (!fingertip) return Status::refused("no_tactile", "this gripper has no tactile fingertip (--tactile-recordings)");
      std::lock_guard lock(mutex);
      if (!holding()) return Status::refused("not_holding", "a rub needs the fingers closed on something");
      if (rubbing) return Status::refused("busy", "a rub is in progress");
    }
    if (!std::isfinite(c.width_m) || !std::isfinite(c.force_n) || !std::isfinite(c.speed))
      return Status::refused("not_finite", "a NaN or infinite value");
    if (c.width_m < 0 || c.width_m > max_width) {
      std::snprintf(buf, sizeof buf, "width %.4f m outside 0 to %.4f", c.width_m, max_width);
      return Status::refused("width", buf);
    }
    if (c.force_n < 0 || c.force_n > max_force) {
      std::snprintf(buf, sizeof buf, "force %.1f N outside 0 to %.1f", c.force_n, max_force);
      return Status::refused("force", buf);
    }
    if (!(c.speed > 0) || c.speed > max_speed) {
      std::snprintf(buf, sizeof buf, "speed %.3f m/s outside (0, %.3f]", c.speed, max_speed);
      return Status::refused("speed", buf);
    }
    return Status::ok();
  };

  auto sub = lcm->subscribe<graspflow_msgs::gripper_command_t>(
      command_channel, [&](const graspflow_msgs::gripper_command_t& c, const bus::LcmBus::Received& r) {
        if (!guard.admit(c, planner.alive(), command_channel, check_numbers)) return;
        std::lock_guard lock(mutex);
        guard.accept(c.header, c.command_seq);
        trace.begin(c.action, c.command_seq, c.header, r.recv_utime);
        last_seq = c.command_seq;
        if (c.action == "rub") {
          auto window = fingertip->next_rub();
          if (!window) {
            std::fprintf(stderr, "graspflow-gripper-driver: rub %lld: %s\n", static_cast<long long>(c.command_seq),
                         window.message().c_str());
          } else {
            const double s = rub_s >= 0 ? rub_s : window->duration_s();
            rub_ends = std::chrono::steady_clock::now() + std::chrono::microseconds(static_cast<int64_t>(s * 1e6));
            rubbing = std::move(*window);
          }
          publish_status();
          return;
        }
        rubbing.reset();  // opening or closing again ends a rub before its readings are whole
        last_action = c.action;
        gripper.move_to(c.action == "open" ? c.width_m : std::min(c.width_m, max_width), c.force_n, c.speed);
        publish_status();
      });

  std::fprintf(stderr, "graspflow-gripper-driver: listening on %s (%s)\n", command_channel.c_str(), lcm->url().c_str());
  Every status_due(status_hz);
  run_loop(
      lcm, connection->key, sender, prefix + "_HEARTBEAT", std::chrono::microseconds(static_cast<int64_t>(1e6 / heartbeat_hz)),
      std::chrono::microseconds(2000),
      [&](double dt) {
        std::lock_guard lock(mutex);
        gripper.step(dt);
        if (!gripper.state().moving && !rubbing) trace.end();
        if (rubbing && std::chrono::steady_clock::now() >= rub_ends) {
          graspflow_msgs::header_t h;
          h.seq = ++tactile_seq;
          h.utime = bus::now_utime();
          h.sender = sender;
          lcm->publish(prefix + "_TACTILE", tactile::to_message(*rubbing, h, prefix + "/fingertip"));
          ++rubs;
          rubbing.reset();
          publish_status();
        }
        if (status_due.due()) publish_status();
      },
      [] { return std::string("ok"); });

  report_refused_packets(sender, *lcm, planner);
  if (!trace_file.empty() && !trace.write(trace_file))
    std::fprintf(stderr, "%s: cannot write %s\n", sender.c_str(), trace_file.c_str());
  std::fprintf(stderr, "graspflow-gripper-driver: stopped; %lld commands accepted, %lld rejected, %lld rubs\n",
               static_cast<long long>(guard.accepted()), static_cast<long long>(guard.rejected()),
               static_cast<long long>(rubs));
  return 0;
}
