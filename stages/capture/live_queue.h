// LiveQueue: the messages of one LCM channel, queued for a source stage (capture.lcm's images,
// capture.tactile's windows); PairedQueues: two channels' messages paired by the sender's frame
// number (capture.lcm_stereo's eyes, capture.lcm_rgbd's colour and depth).
//
// The bus's thread decodes each message (bus::decode_message: a malformed or oversized one is
// counted by the bus and dropped here) and queues it; when `capacity` are waiting the oldest is
// dropped. Every drop is counted, for the stage to report at close. next() waits for a message
// until the pipeline stops or none has come for `timeout_s` (0: forever).
#pragma once

#include <chrono>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <string>

#include "bus/bus.h"
#include "engine/stage.h"

namespace graspflow::vision {

template <class Msg>
class LiveQueue {
 public:
  void open(const std::shared_ptr<bus::LcmBus>& bus, const std::string& channel, size_t capacity) {
    bus_ = bus;
    capacity_ = capacity;
    sub_ = bus_->subscribe_raw(channel, [this](const lcm::ReceiveBuffer& rbuf, const std::string& on) {
      Msg msg;
      const Status decoded = bus::decode_message(rbuf.data, static_cast<int>(rbuf.data_size), msg);
      if (!decoded.is_ok()) bus_->count_malformed(on, decoded);
      std::lock_guard lock(mutex_);
      if (!decoded.is_ok()) {
        ++dropped_;
        return;
      }
      if (queue_.size() >= capacity_) {
        queue_.pop_front();
        ++dropped_;
      }
      queue_.push_back(std::move(msg));
      arrived_.notify_one();
    });
  }

  /// The next message; false when the stream ends (a stop, or `timeout_s` without one).
  bool next(FrameContext& frame, double timeout_s, Msg& out) {
    std::unique_lock lock(mutex_);
    const auto last = std::chrono::steady_clock::now();
    while (queue_.empty()) {
      if (frame.stop_requested()) return false;
      arrived_.wait_for(lock, std::chrono::milliseconds(50));
      if (queue_.empty() && timeout_s > 0 &&
          std::chrono::duration<double>(std::chrono::steady_clock::now() - last).count() > timeout_s)
        return false;
    }
    out = std::move(queue_.front());
    queue_.pop_front();
    return true;
  }

  /// Stops listening; returns how many messages were dropped before the pipeline.
  int64_t close() {
    sub_.reset();
    std::lock_guard lock(mutex_);
    return dropped_;
  }

 private:
  std::shared_ptr<bus::LcmBus> bus_;
  bus::LcmBus::Subscription sub_;
  size_t capacity_ = 4;
  std::mutex mutex_;
  std::condition_variable arrived_;
  std::deque<Msg> queue_;
  int64_t dropped_ = 0;
};

/// Two channels whose messages carry the sender's frame number (header.seq), rising on both, paired
/// by it: of two messages with different numbers the older one's partner is lost, so it is
/// dropped and counted (unpaired()), and the next of its channel taken.
template <class A, class B = A>
class PairedQueues {
 public:
  void open(const std::shared_ptr<bus::LcmBus>& bus, const std::string& first, const std::string& second,
            size_t capacity) {
    first_.open(bus, first, capacity);
    second_.open(bus, second, capacity);
  }
  /// The next pair of one frame number; false when either stream ends.
  bool next(FrameContext& frame, double timeout_s, A& a, B& b) {
    if (!first_.next(frame, timeout_s, a) || !second_.next(frame, timeout_s, b)) return false;
    while (a.header.seq != b.header.seq) {
      ++unpaired_;
      const bool more = a.header.seq < b.header.seq ? first_.next(frame, timeout_s, a) : second_.next(frame, timeout_s, b);
      if (!more) return false;
    }
    return true;
  }
  /// Stops listening; returns how many messages were dropped before the pipeline (queues full,
  /// malformed), not counting the unpaired.
  int64_t close() { return first_.close() + second_.close(); }
  int64_t unpaired() const { return unpaired_; }

 private:
  LiveQueue<A> first_;
  LiveQueue<B> second_;
  int64_t unpaired_ = 0;
};

}  // namespace graspflow::vision
