// What both drivers run on: a clean stop on SIGINT/SIGTERM, the planner's heartbeat watch,
// their own heartbeat, and a fixed-rate loop for the backend and the status.
#pragma once

#include <atomic>
#include <chrono>
#include <algorithm>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "bus/bus.h"
#include "bus/heartbeat.h"
#include "bus/signing.h"
#include "bus/signed_screen.h"
#include "drivers/common/guard.h"
#include "engine/diagnostics.h"
#include "graspflow_msgs/gripper_truth_t.hpp"
#include "graspflow_msgs/heartbeat_t.hpp"

namespace graspflow::drivers {

/// SIGINT and SIGTERM end run_loop() after the current tick.
void install_stop_signals();
bool stop_requested();

/// Whether a signed, fresh heartbeat of the planner came within `timeout_s`; false before the
/// first one. A beat must pass bus::SignedScreen (oversized, unsigned, forged, stale, future,
/// replayed), or it does not count; refused ones are counted by reason, not published (ten a
/// second would flood the bus).
class HeartbeatWatch {
 public:
  HeartbeatWatch(const std::shared_ptr<bus::LcmBus>& bus, const std::string& channel, double timeout_s,
                 bus::CommandKey key, bus::Freshness freshness);
  bool alive() const;
  std::map<std::string, int64_t> refused() const;

 private:
  double timeout_s_;
  bus::SignedScreen screen_;
  std::atomic<int64_t> last_utime_{0};
  mutable std::mutex mutex_;
  std::map<std::string, int64_t> refused_;  // by reason
  bus::LcmBus::Subscription sub_;
};

/// Calls `tick(dt)` every `period` until a stop signal, publishing a heartbeat_t on
/// `heartbeat_channel` every `heartbeat_period`.
void run_loop(const std::shared_ptr<bus::LcmBus>& bus, const bus::CommandKey& key, const std::string& sender,
              const std::string& heartbeat_channel, std::chrono::microseconds heartbeat_period,
              std::chrono::microseconds period, const std::function<void(double dt)>& tick,
              const std::function<std::string()>& state);

using bus::Every;

/// Writes to stderr how many packets the bus refused (bus::decode_message), by channel and
/// reason ("DRIVER: N malformed on CHANNEL, refused"), and how many of the planner's
/// heartbeats did not count ("DRIVER: N heartbeats refused: forged"); nothing when none were.
void report_refused_packets(const std::string& driver, const bus::LcmBus& bus, const HeartbeatWatch& planner);

/// The simulated backends' start (`--start-from-world`): the tool `name` as the world's truth on
/// `channel` has it, waiting up to `wait_s` for it; nothing when no truth named it by then. A
/// real backend reads its encoders instead; a driver restarted mid-run so comes up where its
/// tool is, not at a fixed home.
std::optional<graspflow_msgs::gripper_truth_t> tool_from_world(const std::shared_ptr<bus::LcmBus>& bus,
                                                               const std::string& channel, const std::string& name,
                                                               double wait_s);

/// "a,b,c" as `count` numbers, or an error naming `what`.
Result<std::vector<double>> parse_list(const std::string& text, size_t count, const std::string& what);

/// What a driver starts with: the key its commands must be signed with, and the bus.
struct Connection {
  bus::CommandKey key;
  std::shared_ptr<bus::LcmBus> bus;
};
/// Loads the key and opens the bus; on failure prints "DRIVER: why" and says the exit code:
/// 2 for a bad key file (a usage error), 1 when LCM cannot start.
Result<Connection> connect(const std::string& driver, const std::string& key_file, const std::string& url,
                           int& exit_code);

}  // namespace graspflow::drivers
