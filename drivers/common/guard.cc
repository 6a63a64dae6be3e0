#include "drivers/common/guard.h"

#include <cmath>
#include <random>

namespace graspflow::drivers {

CommandGuard::CommandGuard(std::string driver, std::shared_ptr<bus::LcmBus> bus, std::string rejection_channel,
                           bus::CommandKey key, GuardLimits limits, int64_t boot_id)
    : driver_(std::move(driver)),
      bus_(std::move(bus)),
      rejection_channel_(std::move(rejection_channel)),
      screen_(std::move(key), limits),
      boot_id_(boot_id),
      status_seq_(bus::now_utime()) {}

std::string clipped(const std::string& text, size_t max) {
  if (text.size() <= max) return text;
  return text.substr(0, max) + "... (" + std::to_string(text.size()) + " bytes)";
}

int64_t random_boot_id() {
  std::random_device source;  // the system's random source
  int64_t id = 0;
  while (id == 0) id = (static_cast<int64_t>(source()) << 31) ^ static_cast<int64_t>(source());
  return id;
}

int64_t CommandGuard::reject(const graspflow_msgs::header_t& header, int64_t command_seq, const std::string& channel,
                             const std::string& reason, const std::string& detail) {
  graspflow_msgs::rejection_t r;
  {
    std::lock_guard lock(mutex_);
    r.rejected_total = ++rejected_[reason];
    r.header.seq = ++status_seq_;
  }
  r.header.utime = bus::now_utime();
  r.header.sender = driver_;
  r.driver = driver_;
  r.channel = channel;
  r.command_seq = command_seq;
  r.command_sender = clipped(header.sender, bus::kMaxSenderBytes);
  r.reason = reason;
  r.detail = clipped(detail, 256);
  screen_.key().sign(r);
  bus_->publish(rejection_channel_, r);
  return r.rejected_total;
}

void CommandGuard::accept(const graspflow_msgs::header_t& header, int64_t command_seq) {
  screen_.accept(header, command_seq);
  std::lock_guard lock(mutex_);
  ++accepted_;
}

int64_t CommandGuard::accepted() const {
  std::lock_guard lock(mutex_);
  return accepted_;
}

int64_t CommandGuard::rejected() const {
  std::lock_guard lock(mutex_);
  int64_t n = 0;
  for (const auto& [reason, k] : rejected_) n += k;
  return n;
}

std::map<std::string, int64_t> CommandGuard::rejected_by_reason() const {
  std::lock_guard lock(mutex_);
  return rejected_;
}

}  // namespace graspflow::drivers
