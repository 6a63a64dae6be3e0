// A planner's side of the drivers, for scripts and tests that drive the robot step by step
// (graspflow-world-demo): signed commands that name the driver's current boot, sent and
// waited for until the driver's signed status says they are done, or its signed rejection says
// why not; and the planner's heartbeat, without which the drivers hold and refuse.
// act.grasp does the same inside a graph, frame by frame (stages/act/grasp.h).
#pragma once

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "bus/bus.h"
#include "bus/signed_screen.h"
#include "bus/signing.h"
#include "engine/diagnostics.h"
#include "graspflow_msgs/arm_command_t.hpp"
#include "graspflow_msgs/arm_status_t.hpp"
#include "graspflow_msgs/gripper_command_t.hpp"
#include "graspflow_msgs/gripper_status_t.hpp"
#include "graspflow_msgs/rejection_t.hpp"

namespace graspflow::drivers {

using Vec3d = std::array<double, 3>;

/// What one driver last said, screened (bus::SignedScreen): its status and its rejections.
template <class Status_>
class DriverView {
 public:
  DriverView(const std::shared_ptr<bus::LcmBus>& bus, const std::string& prefix, const bus::CommandKey& key);
  std::optional<Status_> status() const;
  /// Waits until the command numbered `seq` is done (`done(status)`) or rejected, at most
  /// `timeout_s`: ok, rejected with the reason and detail, or not done and the state then.
  template <class F>
  Status wait_for_command(int64_t seq, F done, double timeout_s, const std::string& what) const {
    std::unique_lock lock(mutex_);
    const auto rejected = [&] { return rejection_ && rejection_->command_seq == seq; };
    changed_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                      [&] { return rejected() || (status_ && status_->last_command_seq == seq && done(*status_)); });
    if (rejected()) return Status::refused(rejection_->reason, what + " rejected (" + rejection_->reason + "): " + rejection_->detail);
    if (status_ && status_->last_command_seq == seq && done(*status_)) return Status::ok();
    return Status::error(what + " not done within " + std::to_string(timeout_s) + " s (" +
                         (status_ ? "state " + status_->state : std::string("no signed status at all")) + ")");
  }
  /// The driver's boot, from its first status, waiting up to `timeout_s` for it.
  std::optional<int64_t> boot_id(double timeout_s) const {
    std::unique_lock lock(mutex_);
    changed_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return status_.has_value(); });
    if (!status_) return std::nullopt;
    return status_->boot_id;
  }

 private:
  bus::SignedScreen status_screen_, rejection_screen_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::optional<Status_> status_;
  std::optional<graspflow_msgs::rejection_t> rejection_;
  bus::LcmBus::Subscription status_sub_, rejection_sub_;
};

/// One driver's commands: each numbered, stamped, naming the driver's boot, signed, sent and
/// waited for. ArmClient and GripperClient say what their commands mean.
template <class Status_, class Command>
class CommandSender {
 public:
  CommandSender(std::shared_ptr<bus::LcmBus> bus, std::string prefix, bus::CommandKey key, std::string sender);
  /// Sends `c` (its fields but the envelope filled in) and waits up to `timeout_s` until the
  /// driver's status says `done` for it, or its rejection says why not.
  template <class Done>
  Status send(Command c, Done done, double timeout_s, const std::string& what);
  std::optional<Status_> status() const { return view_.status(); }
  const std::string& prefix() const { return prefix_; }

 private:
  std::shared_ptr<bus::LcmBus> bus_;
  std::string prefix_, sender_;
  bus::CommandKey key_;
  DriverView<Status_> view_;
  int64_t next_seq_;
};

class ArmClient {
 public:
  ArmClient(std::shared_ptr<bus::LcmBus> bus, std::string prefix, bus::CommandKey key, std::string sender);
  /// Moves the tool to `position` and `rpy` (the arms' base frame) at `speed` m/s and waits for
  /// the driver to say it is there; why not (rejected and the reason, or timed out) otherwise.
  Status move(const Vec3d& position, const Vec3d& rpy, double speed, const std::string& phase, double timeout_s = 30);
  std::optional<graspflow_msgs::arm_status_t> status() const { return sender_.status(); }
  const std::string& prefix() const { return sender_.prefix(); }

 private:
  CommandSender<graspflow_msgs::arm_status_t, graspflow_msgs::arm_command_t> sender_;
};

class GripperClient {
 public:
  GripperClient(std::shared_ptr<bus::LcmBus> bus, std::string prefix, bus::CommandKey key, std::string sender);
  /// Opens to `width_m`, or closes with `force_n`, and waits until the fingers stop.
  Status open(double width_m, double timeout_s = 10);
  Status close(double force_n, double timeout_s = 10);
  /// Rubs what the fingers hold (a gripper with a tactile fingertip) and waits until the rub's
  /// readings have gone out on PREFIX_TACTILE.
  Status rub(double timeout_s = 20);
  std::optional<graspflow_msgs::gripper_status_t> status() const { return sender_.status(); }

 private:
  Status command(const std::string& action, double width_m, double force_n, double timeout_s);
  CommandSender<graspflow_msgs::gripper_status_t, graspflow_msgs::gripper_command_t> sender_;
};

/// Motions carried out one after the other (each a call that sends a command and waits for
/// it); the first that fails ends them, and its Status is the result.
inline Status in_order(std::initializer_list<std::function<Status()>> motions) {
  for (const auto& motion : motions)
    if (Status s = motion(); !s.is_ok()) return s;
  return Status::ok();
}

/// The planner's heartbeat on its channel while this lives.
class PlannerPresence {
 public:
  PlannerPresence(std::shared_ptr<bus::LcmBus> bus, const bus::CommandKey& key, std::string sender,
                  std::string channel = "GRASPFLOW_PLANNER_HEARTBEAT", double hz = 20);
  ~PlannerPresence();
  PlannerPresence(const PlannerPresence&) = delete;
  PlannerPresence& operator=(const PlannerPresence&) = delete;

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace graspflow::drivers
