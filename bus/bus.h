// LcmBus: the process's LCM connections, one per URL, shared by every stage and tool that
// talks on it.
//
// LCM lets any thread publish, but only one thread may dispatch received messages. A bus
// therefore starts its own dispatch thread the first time something subscribes, and every
// handler runs on it: a handler must be quick and must take its own lock for what it shares
// with other threads (a stage's process(), say).
//
//   auto opened = LcmBus::open(url);              // an error when LCM cannot start
//   std::shared_ptr<LcmBus> bus = *opened;
//   bus->publish("GRASPFLOW_ARM_COMMAND", command);
//   auto sub = bus->subscribe<graspflow_msgs::arm_status_t>("GRASPFLOW_ARM_STATUS",
//       [&](const graspflow_msgs::arm_status_t& status, const LcmBus::Received& r) { ... });
//   // the subscription ends when `sub` is destroyed
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "engine/diagnostics.h"

namespace graspflow::bus {

/// The URL a graph's LCM stages use when the graph file says none (docs/lcm.md): the standard
/// LCM group, and ttl=0 so that nothing leaves this machine.
inline constexpr const char* kDefaultUrl = "udpm://239.255.76.67:7667?ttl=0";

/// Microseconds since the Unix epoch, the clock every `utime` is on (shared across processes).
int64_t now_utime();

class LcmBus : public std::enable_shared_from_this<LcmBus> {
 public:
  /// What came with a message besides its fields.
  struct Received {
    const std::string& channel;
    int64_t recv_utime;  ///< when LCM received it
    int size;            ///< encoded bytes
  };

  /// Ends a subscription when destroyed; movable.
  class Subscription {
   public:
    Subscription() = default;
    Subscription(Subscription&&) noexcept;
    Subscription& operator=(Subscription&&) noexcept;
    ~Subscription();
    void reset();

   private:
    friend class LcmBus;
    std::shared_ptr<LcmBus> bus_;
    lcm::Subscription* sub_ = nullptr;
  };

  /// The shared connection for `url` (kDefaultUrl when empty), or why LCM cannot start on it
  /// (a URL it does not understand, no multicast route, ...).
  static Result<std::shared_ptr<LcmBus>> open(const std::string& url);

  ~LcmBus();
  LcmBus(const LcmBus&) = delete;
  LcmBus& operator=(const LcmBus&) = delete;

  const std::string& url() const { return url_; }

  /// Thread-safe. False when LCM refused the message (too large for the transport, say).
  template <class Msg>
  bool publish(const std::string& channel, const Msg& msg) {
    return lcm_.publish(channel, &msg) == 0;
  }
  bool publish_raw(const std::string& channel, const void* data, unsigned size) {
    return lcm_.publish(channel, data, size) == 0;
  }

  /// `handler` runs on the bus's dispatch thread for every message on `channel` (a regular
  /// expression, as LCM's subscribe takes) that decodes as Msg; messages that do not decode
  /// are counted in decode_failures() and passed over.
  template <class Msg>
  Subscription subscribe(const std::string& channel,
                         std::function<void(const Msg&, const Received&)> handler) {
    auto adapter = std::make_unique<Adapter<Msg>>(std::move(handler), &decode_failures_);
    Subscription s;
    {
      Waiting w(waiting_);
      std::lock_guard lock(dispatch_mutex_);
      s.sub_ = lcm_.subscribe(channel, &Adapter<Msg>::on_message, adapter.get());
      adapters_.push_back(std::move(adapter));
    }
    s.bus_ = shared_from_this();
    start_dispatch();
    return s;
  }
  /// Every message on `channel`, undecoded (a recorder, a relay).
  Subscription subscribe_raw(const std::string& channel,
                             std::function<void(const lcm::ReceiveBuffer&, const std::string&)> handler);

  uint64_t decode_failures() const { return decode_failures_.load(); }

 private:
  struct AdapterBase {
    virtual ~AdapterBase() = default;
  };
  template <class Msg>
  struct Adapter : AdapterBase {
    Adapter(std::function<void(const Msg&, const Received&)> h, std::atomic<uint64_t>* failures)
        : handler(std::move(h)), failures(failures) {}
    void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
      Msg msg;
      if (msg.decode(rbuf->data, 0, rbuf->data_size) < 0) {
        ++*failures;
        return;
      }
      handler(msg, Received{channel, rbuf->recv_utime, static_cast<int>(rbuf->data_size)});
    }
    std::function<void(const Msg&, const Received&)> handler;
    std::atomic<uint64_t>* failures;
  };
  struct RawAdapter : AdapterBase {
    void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel) { handler(*rbuf, channel); }
    std::function<void(const lcm::ReceiveBuffer&, const std::string&)> handler;
  };

  explicit LcmBus(std::string url);
  void start_dispatch();
  void unsubscribe(lcm::Subscription* sub);

  std::string url_;
  lcm::LCM lcm_;
  // Held by the dispatch thread while LCM dispatches, and by (un)subscribe: lcm-cpp deletes a
  // subscription's handler object on unsubscribe, which must not happen mid-callback.
  // Recursive: a handler may itself subscribe or unsubscribe.
  std::recursive_mutex dispatch_mutex_;
  std::atomic<int> waiting_{0};  // threads waiting for dispatch_mutex_
  struct Waiting {
    explicit Waiting(std::atomic<int>& n) : n(n) { ++n; }
    ~Waiting() { --n; }
    std::atomic<int>& n;
  };
  std::vector<std::unique_ptr<AdapterBase>> adapters_;  // kept until the bus goes: LCM may be
                                                        // dispatching to one as it unsubscribes
  std::atomic<uint64_t> decode_failures_{0};
  std::once_flag dispatch_started_;
  std::atomic<bool> stopping_{false};
  std::thread dispatch_;
};

}  // namespace graspflow::bus
