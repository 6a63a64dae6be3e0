#include "drivers/common/runtime.h"

#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <thread>

#include "graspflow_msgs/world_truth_t.hpp"

namespace graspflow::drivers {

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_stop_signal(int) { g_stop = 1; }
}  // namespace

void install_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool stop_requested() { return g_stop != 0; }

HeartbeatWatch::HeartbeatWatch(const std::shared_ptr<bus::LcmBus>& bus, const std::string& channel, double timeout_s,
                               bus::CommandKey key, bus::Freshness freshness)
    : timeout_s_(timeout_s), screen_(std::move(key), freshness) {
  sub_ = bus->subscribe<graspflow_msgs::heartbeat_t>(
      channel, [this](const graspflow_msgs::heartbeat_t& hb, const bus::LcmBus::Received& r) {
        if (const Status verdict = screen_.screen(hb, hb.header.seq); !verdict.is_ok()) {
          std::lock_guard lock(mutex_);
          ++refused_[verdict.reason()];
          return;
        }
        screen_.accept(hb.header, hb.header.seq);
        last_utime_ = r.recv_utime;
      });
}

std::map<std::string, int64_t> HeartbeatWatch::refused() const {
  std::lock_guard lock(mutex_);
  return refused_;
}

bool HeartbeatWatch::alive() const {
  const int64_t last = last_utime_.load();
  return last > 0 && bus::now_utime() - last <= static_cast<int64_t>(timeout_s_ * 1e6);
}

void run_loop(const std::shared_ptr<bus::LcmBus>& bus, const bus::CommandKey& key, const std::string& sender,
              const std::string& heartbeat_channel, std::chrono::microseconds heartbeat_period,
              std::chrono::microseconds period, const std::function<void(double dt)>& tick,
              const std::function<std::string()>& state) {
  using clock = std::chrono::steady_clock;
  auto next = clock::now();
  auto last = next;
  bus::HeartbeatSender heartbeat(bus, heartbeat_channel, sender, 1e6 / static_cast<double>(heartbeat_period.count()), key);
  while (!stop_requested()) {
    const auto now = clock::now();
    tick(std::chrono::duration<double>(now - last).count());
    last = now;
    heartbeat.beat_if_due(state);
    next += period;
    std::this_thread::sleep_until(next);
  }
}

std::optional<graspflow_msgs::gripper_truth_t> tool_from_world(const std::shared_ptr<bus::LcmBus>& bus,
                                                               const std::string& channel, const std::string& name,
                                                               double wait_s) {
  std::mutex mutex;
  std::condition_variable seen;
  std::optional<graspflow_msgs::gripper_truth_t> found;
  auto sub = bus->subscribe<graspflow_msgs::world_truth_t>(
      channel, [&](const graspflow_msgs::world_truth_t& m, const bus::LcmBus::Received&) {
        for (const auto& g : m.grippers)
          if (g.name == name) {
            std::lock_guard lock(mutex);
            found = g;
            seen.notify_all();
          }
      });
  std::unique_lock lock(mutex);
  seen.wait_for(lock, std::chrono::duration<double>(wait_s), [&] { return found.has_value() || stop_requested(); });
  std::optional<graspflow_msgs::gripper_truth_t> out = found;
  lock.unlock();
  sub.reset();  // before `found` goes: the handler writes it
  return out;
}

Result<std::vector<double>> parse_list(const std::string& text, size_t count, const std::string& what) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const double v = item.empty() ? 0 : std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size()) return Status::error(what + ": '" + item + "' is not a number");
    out.push_back(v);
  }
  if (out.size() != count)
    return Status::error(what + ": " + std::to_string(count) + " numbers separated by commas, not '" + text + "'");
  return out;
}

void report_refused_packets(const std::string& driver, const bus::LcmBus& bus, const HeartbeatWatch& planner) {
  for (const auto& [channel, reasons] : bus.malformed())
    for (const auto& [reason, count] : reasons)
      std::fprintf(stderr, "%s: %llu %s on %s, refused\n", driver.c_str(), static_cast<unsigned long long>(count),
                   reason.c_str(), channel.c_str());
  for (const auto& [reason, count] : planner.refused())
    std::fprintf(stderr, "%s: %lld of the planner's heartbeats refused: %s\n", driver.c_str(),
                 static_cast<long long>(count), reason.c_str());
}

Result<Connection> connect(const std::string& driver, const std::string& key_file, const std::string& url,
                           int& exit_code) {
  auto key = bus::CommandKey::load(key_file);
  if (!key) {
    std::fprintf(stderr, "%s: %s\n", driver.c_str(), key.message().c_str());
    exit_code = 2;
    return key.status();
  }
  auto opened = bus::LcmBus::open(url);
  if (!opened) {
    std::fprintf(stderr, "%s: %s\n", driver.c_str(), opened.message().c_str());
    exit_code = 1;
    return opened.status();
  }
  return Connection{std::move(*key), *opened};
}

}  // namespace graspflow::drivers
