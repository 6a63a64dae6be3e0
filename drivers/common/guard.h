// CommandGuard: what every driver checks before it lets a command near its backend, in this
// order (docs/drivers.md):
//   oversized, unsigned, forged   bus::SignedScreen::authentic (the sender is checked before
//                       anything of it is printed)
//   other_boot          boot_id is not this run's (a command signed for the driver before it
//                       was restarted: its sequence numbers are forgotten, this is not)
//   stale, future, replayed       bus::SignedScreen::fresh, on command_seq (a replay, or a
//                       message overtaken by a newer one)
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
#include "bus/signed_screen.h"
#include "bus/signing.h"
#include "engine/diagnostics.h"
#include "graspflow_msgs/header_t.hpp"
#include "graspflow_msgs/rejection_t.hpp"

namespace graspflow::drivers {

/// `text` as it may be printed or published: at most `max` bytes, the rest counted.
std::string clipped(const std::string& text, size_t max = 64);

using GuardLimits = bus::Freshness;

class CommandGuard {
 public:
  /// `boot_id`: this run's (random_boot_id()); commands must name it.
  CommandGuard(std::string driver, std::shared_ptr<bus::LcmBus> bus, std::string rejection_channel,
               bus::CommandKey key, GuardLimits limits, int64_t boot_id);
  int64_t boot_id() const { return boot_id_; }
  /// Signs a message this driver publishes (its status), as its rejections are signed.
  template <class Msg>
  void sign(Msg& msg) const {
    screen_.key().sign(msg);
  }

  /// The envelope checks (authentication, freshness, order): ok, or refused with the
  /// rejection's reason. `planner_alive` comes from the driver's heartbeat watch.
  template <class Msg>
  Status screen(const Msg& cmd, bool planner_alive) const {
    if (Status s = screen_.authentic(cmd); !s.is_ok()) return s;
    if (cmd.boot_id != boot_id_)
      return Status::refused("other_boot", "boot_id " + std::to_string(cmd.boot_id) + ", not this run's " +
                                               std::to_string(boot_id_));
    if (Status s = screen_.fresh(cmd.header, cmd.command_seq); !s.is_ok()) return s;
    if (!planner_alive) return Status::refused("planner_lost", "");
    return Status::ok();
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

  /// Counts and publishes a rejection; returns the count for that reason.
  int64_t reject(const graspflow_msgs::header_t& header, int64_t command_seq, const std::string& channel,
                 const std::string& reason, const std::string& detail);
  void accept(const graspflow_msgs::header_t& header, int64_t command_seq);

  int64_t accepted() const;
  int64_t rejected() const;
  std::map<std::string, int64_t> rejected_by_reason() const;

 private:
  std::string driver_;
  std::shared_ptr<bus::LcmBus> bus_;
  std::string rejection_channel_;
  bus::SignedScreen screen_;
  int64_t boot_id_;
  mutable std::mutex mutex_;
  std::map<std::string, int64_t> rejected_;  // by reason
  int64_t accepted_ = 0;
  int64_t status_seq_;  // the rejections' header.seq, from the clock's microseconds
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
