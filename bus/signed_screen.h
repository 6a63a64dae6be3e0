// SignedScreen: the checks every signed message passes before anyone believes it, in this
// order (docs/drivers.md, "Threat model"):
//   oversized           header.sender is longer than kMaxSenderBytes
//   unsigned / forged   the HMAC-SHA256 is all zero / does not match the shared key
//   stale / future      header.utime is older than max_age_s, or ahead of this clock by more
//                       than max_future_s
//   replayed            the message's sequence number is not above every one taken from
//                       this sender
// The drivers screen commands (CommandGuard, which adds its own checks) and the planner's
// heartbeats with it; the planner (act.grasp) screens the drivers' status and rejections.
// Senders number their messages from the clock's microseconds, so a restarted sender's
// messages still count.
#pragma once

#include <cstddef>
#include <map>
#include <mutex>
#include <string>

#include "bus/bus.h"
#include "bus/limits.h"
#include "bus/signing.h"
#include "engine/diagnostics.h"
#include "graspflow_msgs/header_t.hpp"

namespace graspflow::bus {


struct Freshness {
  double max_age_s = 0.5;
  double max_future_s = 0.05;
};

class SignedScreen {
 public:
  SignedScreen(CommandKey key, Freshness freshness) : key_(std::move(key)), freshness_(freshness) {}

  /// oversized, unsigned, forged: whether the message is what a key holder sent.
  template <class Msg>
  Status authentic(const Msg& msg) const {
    if (msg.header.sender.size() > kMaxSenderBytes)
      return Status::refused("oversized", "a sender of " + std::to_string(msg.header.sender.size()) + " bytes, above " +
                                              std::to_string(kMaxSenderBytes));
    if (unsigned_command(msg)) return Status::refused("unsigned", "");
    if (!key_.verify(msg)) return Status::refused("forged", "");
    return Status::ok();
  }
  /// stale, future, replayed: whether an authentic message is new, `seq` its number.
  Status fresh(const graspflow_msgs::header_t& header, int64_t seq) const;
  /// authentic(), then fresh().
  template <class Msg>
  Status screen(const Msg& msg, int64_t seq) const {
    if (Status s = authentic(msg); !s.is_ok()) return s;
    return fresh(msg.header, seq);
  }
  /// Remembers `seq` as the last taken from the header's sender.
  void accept(const graspflow_msgs::header_t& header, int64_t seq);

  const CommandKey& key() const { return key_; }

 private:
  CommandKey key_;
  Freshness freshness_;
  mutable std::mutex mutex_;
  std::map<std::string, int64_t> last_seq_;  // by sender
};

}  // namespace graspflow::bus
