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

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "bus/limits.h"
#include "engine/diagnostics.h"

namespace graspflow::bus {

/// The URL a graph's LCM stages use when the graph file says none (docs/lcm.md): the standard
/// LCM group, and ttl=0 so that nothing leaves this machine.
inline constexpr const char* kDefaultUrl = "udpm://239.255.76.67:7667?ttl=0";

/// Microseconds since the Unix epoch, the clock every `utime` is on (shared across processes).
int64_t now_utime();

/// Decodes the `size` bytes received as one Msg, guarded: every message a graspflow process
/// reads from the bus goes through here (LcmBus::subscribe, capture.lcm), so that no packet,
/// however malformed, can end the process. The generated decoders are hardened at build time
/// (msgs/harden_decoders.cmake); what they still throw (std::bad_alloc, say) is caught. That
/// and a decode that fails are refused as `malformed`. Bytes that are not exactly the
/// message's own encoding (junk appended, a string with a NUL inside, a boolean byte other than
/// 0 or 1) are refused as `non_canonical`: what is accepted re-encodes to the very bytes
/// received, so a signature checked on the decoded message (bus/signing.h) is a signature over
/// the bytes that came. A string or array longer than its limit (bus/limits.h) is refused as
/// `oversized`, naming the field.
template <class Msg>
Status decode_message(const void* data, int size, Msg& msg);

/// The same for a message carried inside another, as a port's payload inside a split graph's
/// part_frame_t (split/link.h): guarded and limited alike, but not encoded again to compare,
/// since its bytes are part of a message that decode_message() found canonical as a whole
/// (an image encoded again and compared is two more passes over 6 MB a frame).
template <class Msg>
Status decode_carried_message(const void* data, int size, Msg& msg) {
  int used = -1;
  try {
    used = msg.decode(data, 0, size);
  } catch (const std::exception& e) {
    return Status::refused("malformed", std::string("the decoder threw: ") + e.what());
  }
  if (used < 0) return Status::refused("malformed", "does not decode as " + std::string(Msg::getTypeName()));
  if (used != size)
    return Status::refused("non_canonical", std::to_string(size) + " bytes, of which the message is " + std::to_string(used));
  return within_limits(msg);
}

template <class Msg>
Status decode_message(const void* data, int size, Msg& msg) {
  if (Status s = decode_carried_message(data, size, msg); !s.is_ok()) return s;
  std::vector<uint8_t> again(static_cast<size_t>(std::max(msg.getEncodedSize(), 0)));
  if (msg.encode(again.data(), 0, static_cast<int>(again.size())) != size ||
      std::memcmp(again.data(), data, static_cast<size_t>(size)) != 0)
    return Status::refused("non_canonical", "the message re-encodes to other bytes than those received");
  return Status::ok();
}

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
  /// expression, as LCM's subscribe takes) that decode_message() accepts as a Msg; the others
  /// are counted by channel and reason (malformed()) and passed over. The message is the
  /// handler's: it may move from it (a frame of images is kept without a copy).
  template <class Msg>
  Subscription subscribe(const std::string& channel,
                         std::function<void(Msg&, const Received&)> handler) {
    auto adapter = std::make_unique<Adapter<Msg>>(std::move(handler), this);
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

  /// Messages refused by decode_message(), every channel and reason together.
  uint64_t decode_failures() const;
  /// The same by channel, then by reason (`malformed`, `non_canonical`).
  std::map<std::string, std::map<std::string, uint64_t>> malformed() const;
  /// Counts one refused message; for subscribers that decode raw buffers themselves.
  void count_malformed(const std::string& channel, const Status& why);

 private:
  struct AdapterBase {
    virtual ~AdapterBase() = default;
  };
  template <class Msg>
  struct Adapter : AdapterBase {
    Adapter(std::function<void(Msg&, const Received&)> h, LcmBus* bus) : handler(std::move(h)), bus(bus) {}
    void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
      Msg msg;
      if (Status s = decode_message(rbuf->data, static_cast<int>(rbuf->data_size), msg); !s.is_ok()) {
        bus->count_malformed(channel, s);
        return;
      }
      handler(msg, Received{channel, rbuf->recv_utime, static_cast<int>(rbuf->data_size)});
    }
    std::function<void(Msg&, const Received&)> handler;
    LcmBus* bus;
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
  mutable std::mutex malformed_mutex_;
  std::map<std::string, std::map<std::string, uint64_t>> malformed_;  // by channel, by reason
  std::once_flag dispatch_started_;
  std::atomic<bool> stopping_{false};
  std::thread dispatch_;
};

}  // namespace graspflow::bus
