#include "bus/bus.h"

#include "engine/provenance.h"

#include <chrono>
#include <map>

namespace graspflow::bus {

int64_t now_utime() { return utime_now(); }

namespace {
std::mutex g_buses_mutex;
std::map<std::string, std::weak_ptr<LcmBus>> g_buses;  // by URL
}  // namespace

Result<std::shared_ptr<LcmBus>> LcmBus::open(const std::string& url_in) {
  const std::string url = url_in.empty() ? kDefaultUrl : url_in;
  std::lock_guard lock(g_buses_mutex);
  if (auto existing = g_buses[url].lock()) return existing;
  std::shared_ptr<LcmBus> bus(new LcmBus(url));
  if (!bus->lcm_.good()) {
    return Status::error("LCM cannot start on '" + url +
                         "' (for udpm on a machine whose only interface is lo: ip link set lo multicast on; "
                         "ip route add 224.0.0.0/4 dev lo)");
  }
  g_buses[url] = bus;
  return bus;
}

LcmBus::LcmBus(std::string url) : url_(std::move(url)), lcm_(url_) {}

void LcmBus::count_malformed(const std::string& channel, const Status& why) {
  std::lock_guard lock(malformed_mutex_);
  ++malformed_[channel][why.reason()];
}

uint64_t LcmBus::decode_failures() const {
  std::lock_guard lock(malformed_mutex_);
  uint64_t n = 0;
  for (const auto& [channel, reasons] : malformed_)
    for (const auto& [reason, count] : reasons) n += count;
  return n;
}

std::map<std::string, std::map<std::string, uint64_t>> LcmBus::malformed() const {
  std::lock_guard lock(malformed_mutex_);
  return malformed_;
}

LcmBus::~LcmBus() {
  stopping_ = true;
  if (dispatch_.joinable()) dispatch_.join();
}

void LcmBus::start_dispatch() {
  std::call_once(dispatch_started_, [this] {
    dispatch_ = std::thread([this] {
      while (!stopping_) {
        // Let a waiting (un)subscribe in: the mutex is not fair.
        while (waiting_.load() > 0) std::this_thread::sleep_for(std::chrono::microseconds(100));
        std::lock_guard lock(dispatch_mutex_);
        lcm_.handleTimeout(20);
      }
    });
  });
}

void LcmBus::unsubscribe(lcm::Subscription* sub) {
  Waiting w(waiting_);
  std::lock_guard lock(dispatch_mutex_);
  lcm_.unsubscribe(sub);
}

LcmBus::Subscription LcmBus::subscribe_raw(
    const std::string& channel, std::function<void(const lcm::ReceiveBuffer&, const std::string&)> handler) {
  auto adapter = std::make_unique<RawAdapter>();
  adapter->handler = std::move(handler);
  Subscription s;
  {
    Waiting w(waiting_);
    std::lock_guard lock(dispatch_mutex_);
    s.sub_ = lcm_.subscribe(channel, &RawAdapter::on_message, adapter.get());
    adapters_.push_back(std::move(adapter));
  }
  s.bus_ = shared_from_this();
  start_dispatch();
  return s;
}

LcmBus::Subscription::Subscription(Subscription&& o) noexcept : bus_(std::move(o.bus_)), sub_(o.sub_) {
  o.sub_ = nullptr;
}

LcmBus::Subscription& LcmBus::Subscription::operator=(Subscription&& o) noexcept {
  if (this != &o) {
    reset();
    bus_ = std::move(o.bus_);
    sub_ = o.sub_;
    o.sub_ = nullptr;
  }
  return *this;
}

LcmBus::Subscription::~Subscription() { reset(); }

void LcmBus::Subscription::reset() {
  if (bus_ && sub_) bus_->unsubscribe(sub_);
  sub_ = nullptr;
  bus_.reset();
}

}  // namespace graspflow::bus
