#include "bus/signed_screen.h"

namespace graspflow::bus {

Status SignedScreen::fresh(const graspflow_msgs::header_t& header, int64_t seq) const {
  const int64_t now = now_utime();
  if (now - header.utime > static_cast<int64_t>(freshness_.max_age_s * 1e6)) return Status::refused("stale", "");
  if (header.utime - now > static_cast<int64_t>(freshness_.max_future_s * 1e6)) return Status::refused("future", "");
  std::lock_guard lock(mutex_);
  auto it = last_seq_.find(header.sender);
  if (it != last_seq_.end() && seq <= it->second) return Status::refused("replayed", "");
  return Status::ok();
}

void SignedScreen::accept(const graspflow_msgs::header_t& header, int64_t seq) {
  std::lock_guard lock(mutex_);
  last_seq_[header.sender] = seq;
}

}  // namespace graspflow::bus
