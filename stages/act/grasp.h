// act.grasp: carries out the best feasible grasp with the arm and gripper drivers, over LCM.
//
// From the first frame whose grasp.filter output holds a feasible candidate, it runs one
// sequence (up to max_grasps of them per run), each step a signed command that it sends and
// then follows in the driver's status until the driver reports it done:
//   open     gripper opens to the candidate's opening
//   approach arm to the pre-grasp point, approach_m back along the approach
//   grasp    arm to the grasp point, at approach_speed
//   close    gripper closes with grip_force_n; done when it reports closed
//   lift     arm up by lift_m
// Frames that arrive while a sequence runs are passed over (counted). A step the driver has
// not taken up within resend_s is sent again under a new command_seq (the driver may have
// been restarted); a step not done within step_timeout_s, or rejected by the driver, fails the
// sequence. command_seq starts at the clock's microseconds, so a restarted planner never
// reuses a sequence number a driver has seen; each command names the driver's boot_id from
// its newest status, so a command signed for a driver that has since been restarted is refused
// (other_boot) and sent again for the new run.
//
// It also publishes the planner's heartbeat, which the drivers need to move at all. The stage
// owns no thread: the engine calls tick() every tick_s between frames (engine/stage.h), and
// after the last frame keeps ticking while a sequence is under way (each step is bounded by
// step_timeout_s). close() fails the run if the last sequence failed.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "bus/bus.h"
#include "bus/heartbeat.h"
#include "bus/signed_screen.h"
#include "bus/signing.h"
#include "engine/stage.h"
#include "graspflow_msgs/arm_status_t.hpp"
#include "graspflow_msgs/gripper_status_t.hpp"
#include "graspflow_msgs/rejection_t.hpp"
#include "stages/payload/corners.h"

namespace graspflow::vision {

class GraspActor : public Stage {
 public:
  struct Settings {
    std::string key_file;
    std::string url;
    std::string arm_prefix = "GRASPFLOW_ARM";
    std::string gripper_prefix = "GRASPFLOW_GRIPPER";
    std::string heartbeat_channel = "GRASPFLOW_PLANNER_HEARTBEAT";
    double heartbeat_hz = 10;
    double approach_m = 0.10;
    double lift_m = 0.15;
    double speed = 0.25;
    double approach_speed = 0.10;
    double grip_force_n = 20;
    double resend_s = 1.0;
    double step_timeout_s = 10;
    double tick_s = 0.02;
    int64_t max_grasps = 1;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  Status close() override;
  Clock::duration tick_period() const override;
  Status tick() override;
  bool busy() const override;

  /// Roll, pitch, yaw (radians) of the tool frame whose z is `approach` and y is `closing`.
  static cv::Vec3d tool_rpy(const cv::Vec3d& approach, const cv::Vec3d& closing);

 private:
  struct Step {
    std::string phase;    // open, approach, grasp, close, lift
    bool arm = false;     // arm or gripper
    cv::Vec3d position;   // arm
    cv::Vec3d rpy;        // arm
    double speed = 0;
    double width_m = 0;   // gripper
    std::string action;   // move, open, close
  };
  void send(const Step& step);       // with mutex_ held
  bool step_done(const Step& step) const;  // with mutex_ held
  std::string why_not_done(const Step& step) const;  // with mutex_ held: the cause, for a timeout
  /// Whether a driver's message passes `screen`; counts it in refused_ if not. With mutex_ held.
  template <class Msg>
  bool believed(const Msg& msg, bus::SignedScreen& screen) {
    if (const Status s = screen.screen(msg, msg.header.seq); !s.is_ok()) {
      ++refused_[s.reason()];
      return false;
    }
    screen.accept(msg.header, msg.header.seq);
    return true;
  }

  std::shared_ptr<bus::LcmBus> bus_;
  std::optional<bus::CommandKey> key_;
  std::string sender_;
  std::string arm_command_, gripper_command_;
  Settings settings_;
  std::optional<bus::HeartbeatSender> heartbeat_;
  // Statuses and rejections are numbered apart by each driver: one screen for each kind.
  std::optional<bus::SignedScreen> status_screen_, rejection_screen_;
  std::map<std::string, int64_t> refused_;  // driver messages not believed, by reason

  std::vector<bus::LcmBus::Subscription> subs_;
  // The LCM handlers write the drivers' status from the bus's dispatch thread (bus/bus.h).
  mutable std::mutex mutex_;
  std::vector<Step> steps_;   // of the sequence under way
  size_t step_ = 0;
  int64_t step_seq_ = 0;      // the command_seq the current step was last sent under
  Clock::time_point step_started_{}, step_sent_{};
  int64_t next_seq_ = 0;
  int sequences_ = 0;
  uint64_t grasp_frame_ = 0;  // the frame the sequence under way came from
  Provenance grasp_provenance_;  // and that frame's record (header_t.provenance)
  uint64_t frames_passed_over_ = 0;
  std::optional<graspflow_msgs::arm_status_t> arm_status_;
  std::optional<graspflow_msgs::gripper_status_t> gripper_status_;
  std::string failure_;       // of the last sequence
  std::string outcome_;       // of the last sequence, for the log
};

}  // namespace graspflow::vision
