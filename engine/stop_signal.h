// StopSignal: a stop request that a sleeping source wakes up for.
//
// SIGINT reaches the engine as request(); a source pacing itself with sleep_until() returns
// at once instead of finishing its sleep, so a drain starts without waiting out a frame period.
#pragma once

#include <atomic>
#include <condition_variable>
#include <mutex>

#include "engine/packet.h"

namespace graspflow {

class StopSignal {
 public:
  void request() {
    {
      std::lock_guard lock(mutex_);
      requested_.store(true, std::memory_order_relaxed);
    }
    cv_.notify_all();
  }
  bool requested() const { return requested_.load(std::memory_order_relaxed); }

  /// Sleeps until `deadline`; returns false when a stop was requested first.
  bool sleep_until(Clock::time_point deadline) {
    std::unique_lock lock(mutex_);
    return !cv_.wait_until(lock, deadline, [this] { return requested(); });
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::atomic<bool> requested_{false};
};

}  // namespace graspflow
