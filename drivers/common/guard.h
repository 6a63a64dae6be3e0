// CommandGuard: what every driver checks before it lets a command near its backend, in this
// order (docs/drivers.md):
//   oversized           header.sender is longer than kMaxSenderBytes (it would be copied into
//                       every rejection and log line; checked before anything is printed)
//   unsigned / forged   the HMAC-SHA256 is all zero / does not match the shared key
//   other_boot          boot_id is not this run's (a command signed for the driver before it
//                       was restarted: its sequence numbers are forgotten, this is not)
//   stale / future      header.utime is older than max_age_s, or ahead of this clock by more
//                       than max_future_s
//   replayed            command_seq is not above every one accepted from this sender (a
//                       replay, or a message overtaken by a newer one)
//   planner_lost        the planner's heartbeat is missing (commands then wait for it)
// then the driver's own checks of the numbers (not_finite, workspace, joint_limit, speed,
// width, force, unknown_action). Every rejection is counted by reason and published as a
// rejection_t; only a command that passes all is recorded as accepted.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "bus/bus.h"
#include "bus/signing.h"
#include "engine/diagnostics.h"
#include "graspflow_msgs/header_t.hpp"
#include "graspflow_msgs/rejection_t.hpp"

namespace graspflow::drivers {

/// The longest sender name a driver takes ("graspflow/GRAPH/STAGE" is far shorter).
inline constexpr size_t kMaxSenderBytes = 128;

/// `text` as it may be printed or published: at most `max` bytes, the rest counted.
std::string clipped(const std::string& text, size_t max = 64);

struct GuardLimits {
  double max_age_s = 0.5;
  double max_future_s = 0.05;
};

class CommandGuard {
 public:
  /// `boot_id`: this run's (random_boot_id()); commands must name it; 0 checks none (a guard
  /// that screens heartbeats, which name no boot).
  CommandGuard(std::string driver, std::shared_ptr<bus::LcmBus> bus, std::string rejection_channel,
               bus::CommandKey key, GuardLimits limits, int64_t boot_id = 0);
  int64_t boot_id() const { return boot_id_; }

  /// The envelope checks (authentication, freshness, order): ok, or refused with the
  /// rejection's reason. `planner_alive` comes from the driver's heartbeat watch.
  template <class Msg>
  Status screen(const Msg& cmd, bool planner_alive) const {
    if (cmd.header.sender.size() > kMaxSenderBytes)
      return Status::refused("oversized", "a sender of " + std::to_string(cmd.header.sender.size()) + " bytes, above " +
                                              std::to_string(kMaxSenderBytes));
    if (bus::unsigned_command(cmd)) return Status::refused("unsigned", "");
    if (!key_.verify(cmd)) return Status::refused("forged", "");
    if (cmd.boot_id != boot_id_)
      return Status::refused("other_boot", "boot_id " + std::to_string(cmd.boot_id) + ", not this run's " +
                                               std::to_string(boot_id_));
    return screen_envelope(cmd.header, cmd.command_seq, planner_alive);
  }
  /// The same for any signed message whose sequence number is `seq` (a heartbeat's header.seq).
  template <class Msg>
  Status screen_as(const Msg& msg, int64_t seq, bool planner_alive) const {
    if (bus::unsigned_command(msg)) return Status::refused("unsigned", "");
    if (!key_.verify(msg)) return Status::refused("forged", "");
    return screen_envelope(msg.header, seq, planner_alive);
  }

  /// screen(), then the driver's `check_numbers(cmd)` (ok, or refused with a reason and a
  /// detail). A command that fails either is rejected: counted, published and written to
  /// stderr; false is returned. True: the caller carries it out and calls accept().
  template <class Msg, class Check>
  bool admit(const Msg& cmd, bool planner_alive, const std::string& channel, Check check_numbers) {
    Status verdict = screen(cmd, planner_alive);
    if (verdict.is_ok()) verdict = check_numbers(cmd);
    if (verdict.is_ok()) return true;
    const std::string& detail = verdict.message();
    const int64_t n = reject(cmd.header, cmd.command_seq, channel, verdict.reason(), detail);
    std::fprintf(stderr, "%s: rejected command %lld from '%s': %s%s%s (%lld so far)\n", driver_.c_str(),
                 static_cast<long long>(cmd.command_seq), clipped(cmd.header.sender).c_str(), verdict.reason().c_str(),
                 detail.empty() ? "" : ": ", detail.c_str(), static_cast<long long>(n));
    return false;
  }

  /// Counts a refusal without publishing it (a heartbeat's: too many to put on the bus).
  void count(const std::string& reason);
  /// Counts and publishes a rejection; returns the count for that reason.
  int64_t reject(const graspflow_msgs::header_t& header, int64_t command_seq, const std::string& channel,
                 const std::string& reason, const std::string& detail);
  void accept(const graspflow_msgs::header_t& header, int64_t command_seq);

  int64_t accepted() const;
  int64_t rejected() const;
  std::map<std::string, int64_t> rejected_by_reason() const;

 private:
  Status screen_envelope(const graspflow_msgs::header_t& header, int64_t command_seq, bool planner_alive) const;

  std::string driver_;
  std::shared_ptr<bus::LcmBus> bus_;
  std::string rejection_channel_;
  bus::CommandKey key_;
  GuardLimits limits_;
  int64_t boot_id_;
  mutable std::mutex mutex_;
  std::map<std::string, int64_t> last_seq_;  // by sender
  std::map<std::string, int64_t> rejected_;  // by reason
  int64_t accepted_ = 0;
  int64_t status_seq_ = 0;
};

/// A fresh, non-zero boot identifier from the system's random source.
int64_t random_boot_id();

/// True when every value is a finite number.
template <class... T>
bool all_finite(const T&... arrays) {
  bool ok = true;
  auto one = [&](const auto& a) {
    for (double v : a) ok = ok && std::isfinite(v);
  };
  (one(arrays), ...);
  return ok;
}

}  // namespace graspflow::drivers
