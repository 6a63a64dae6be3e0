#include "bus/heartbeat.h"

#include "graspflow_msgs/heartbeat_t.hpp"

namespace graspflow::bus {

HeartbeatSender::HeartbeatSender(std::shared_ptr<LcmBus> bus, std::string channel, std::string sender, double hz,
                                 CommandKey key)
    : bus_(std::move(bus)),
      channel_(std::move(channel)),
      sender_(std::move(sender)),
      due_(hz),
      key_(std::move(key)),
      seq_(now_utime()) {}

void HeartbeatSender::beat(const std::string& state) {
  graspflow_msgs::heartbeat_t hb{};
  hb.header.seq = ++seq_;
  hb.header.utime = now_utime();
  hb.header.sender = sender_;
  hb.period_us = std::chrono::duration_cast<std::chrono::microseconds>(due_.period()).count();
  hb.state = state;
  key_.sign(hb);
  bus_->publish(channel_, hb);
}

}  // namespace graspflow::bus
