// Heartbeats: what every process that others must know alive publishes at a fixed rate (the
// planner for the drivers' watchdog, each driver for the planner), and the rate it keeps.
// Each beat is signed with the command key and numbered from the clock's microseconds, so a
// watcher can refuse forged, stale and replayed beats as a driver refuses such commands
// (drivers/common/runtime.h, HeartbeatWatch), also across a restart of the sender.
//
//   HeartbeatSender beat(bus, "GRASPFLOW_PLANNER_HEARTBEAT", "graspflow/towel_grasp/act", 10.0, key);
//   beat.beat_if_due([&] { return state(); });   // from a loop or a stage's tick(): at most 10 a second
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "bus/bus.h"
#include "bus/signing.h"

namespace graspflow::bus {

/// A fixed rate: due() is true once per period (catching up at most one period when late).
class Every {
 public:
  explicit Every(double hz)
      : period_(std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(1.0 / hz))),
        next_(std::chrono::steady_clock::now()) {}
  bool due() {
    const auto now = std::chrono::steady_clock::now();
    if (now < next_) return false;
    next_ = std::max(next_ + period_, now);
    return true;
  }
  std::chrono::steady_clock::duration period() const { return period_; }

 private:
  std::chrono::steady_clock::duration period_;
  std::chrono::steady_clock::time_point next_;
};

/// Publishes heartbeat_t on one channel at `hz`, numbered from 1, with the sender's state.
class HeartbeatSender {
 public:
  HeartbeatSender(std::shared_ptr<LcmBus> bus, std::string channel, std::string sender, double hz, CommandKey key);
  /// Publishes one, with the state `state()` gives, when the period has passed; true when it
  /// did. The state is only made when a beat is due.
  template <class State>
  bool beat_if_due(State&& state) {
    if (!due_.due()) return false;
    beat(state());
    return true;
  }
  void beat(const std::string& state);

 private:
  std::shared_ptr<LcmBus> bus_;
  std::string channel_, sender_;
  Every due_;
  CommandKey key_;
  int64_t seq_;  // the last beat's header.seq
};

}  // namespace graspflow::bus
