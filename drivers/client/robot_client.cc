#include "drivers/client/robot_client.h"

#include <cmath>

#include "bus/heartbeat.h"

namespace graspflow::drivers {

template <class Status_>
DriverView<Status_>::DriverView(const std::shared_ptr<bus::LcmBus>& bus, const std::string& prefix,
                                const bus::CommandKey& key)
    : status_screen_(key, bus::Freshness{}), rejection_screen_(key, bus::Freshness{}) {
  status_sub_ = bus->subscribe<Status_>(prefix + "_STATUS", [this](const Status_& m, const bus::LcmBus::Received&) {
    std::lock_guard lock(mutex_);
    if (!status_screen_.screen(m, m.header.seq).is_ok()) return;
    status_screen_.accept(m.header, m.header.seq);
    status_ = m;
    changed_.notify_all();
  });
  rejection_sub_ = bus->subscribe<graspflow_msgs::rejection_t>(
      prefix + "_REJECTED", [this](const graspflow_msgs::rejection_t& m, const bus::LcmBus::Received&) {
        std::lock_guard lock(mutex_);
        if (!rejection_screen_.screen(m, m.header.seq).is_ok()) return;
        rejection_screen_.accept(m.header, m.header.seq);
        rejection_ = m;
        changed_.notify_all();
      });
}

template <class Status_>
std::optional<Status_> DriverView<Status_>::status() const {
  std::lock_guard lock(mutex_);
  return status_;
}

template class DriverView<graspflow_msgs::arm_status_t>;
template class DriverView<graspflow_msgs::gripper_status_t>;

template <class Status_, class Command>
CommandSender<Status_, Command>::CommandSender(std::shared_ptr<bus::LcmBus> bus, std::string prefix, bus::CommandKey key,
                                               std::string sender)
    : bus_(std::move(bus)),
      prefix_(std::move(prefix)),
      sender_(std::move(sender)),
      key_(key),
      view_(bus_, prefix_, key),
      next_seq_(bus::now_utime()) {}

template <class Status_, class Command>
template <class Done>
Status CommandSender<Status_, Command>::send(Command c, Done done, double timeout_s, const std::string& what) {
  // A command must name the driver's current boot, which its first status tells.
  const auto boot = view_.boot_id(5);
  if (!boot) return Status::error(prefix_ + ": no signed status within 5 s (is its driver running?)");
  c.command_seq = ++next_seq_;
  c.header.seq = c.command_seq;
  c.header.utime = bus::now_utime();
  c.header.sender = sender_;
  c.boot_id = *boot;
  key_.sign(c);
  bus_->publish(prefix_ + "_COMMAND", c);
  return view_.wait_for_command(c.command_seq, done, timeout_s, prefix_ + ": " + what);
}

ArmClient::ArmClient(std::shared_ptr<bus::LcmBus> bus, std::string prefix, bus::CommandKey key, std::string sender)
    : sender_(std::move(bus), std::move(prefix), std::move(key), std::move(sender)) {}

Status ArmClient::move(const Vec3d& position, const Vec3d& rpy, double speed, const std::string& phase,
                       double timeout_s) {
  graspflow_msgs::arm_command_t c{};
  c.action = "move";
  c.phase = phase;
  for (int i = 0; i < 3; ++i) c.position[i] = position[i], c.rpy[i] = rpy[i];
  c.max_speed = speed;
  return sender_.send(
      c, [](const graspflow_msgs::arm_status_t& st) { return st.at_goal; }, timeout_s, phase);
}

GripperClient::GripperClient(std::shared_ptr<bus::LcmBus> bus, std::string prefix, bus::CommandKey key,
                             std::string sender)
    : sender_(std::move(bus), std::move(prefix), std::move(key), std::move(sender)) {}

Status GripperClient::open(double width_m, double timeout_s) { return command("open", width_m, 0, timeout_s); }
Status GripperClient::close(double force_n, double timeout_s) { return command("close", 0, force_n, timeout_s); }

Status GripperClient::rub(double timeout_s) {
  graspflow_msgs::gripper_command_t c{};
  c.action = "rub";
  c.speed = 0.1;
  return sender_.send(
      c, [](const graspflow_msgs::gripper_status_t& st) { return st.state != "rubbing"; }, timeout_s, "rub");
}

Status GripperClient::command(const std::string& action, double width_m, double force_n, double timeout_s) {
  graspflow_msgs::gripper_command_t c{};
  c.action = action;
  c.width_m = width_m;
  c.force_n = force_n;
  c.speed = 0.1;
  return sender_.send(
      c, [](const graspflow_msgs::gripper_status_t& st) { return st.state != "moving"; }, timeout_s, action);
}

PlannerPresence::PlannerPresence(std::shared_ptr<bus::LcmBus> bus, const bus::CommandKey& key, std::string sender,
                                 std::string channel, double hz) {
  thread_ = std::thread([this, bus, key, sender, channel, hz] {
    bus::HeartbeatSender beat(bus, channel, sender, hz, key);
    while (!stop_) {
      beat.beat_if_due([] { return std::string("ok"); });
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
}

PlannerPresence::~PlannerPresence() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

}  // namespace graspflow::drivers
