#include "stages/act/grasp.h"

#include <cmath>

#include "engine/log.h"
#include "bus/lcm_section.h"
#include "engine/registry.h"
#include "graspflow_msgs/arm_command_t.hpp"
#include "graspflow_msgs/gripper_command_t.hpp"
#include "graspflow_msgs/heartbeat_t.hpp"

namespace graspflow::vision {

Contract GraspActor::contract() {
  Contract c("act.grasp", "Carries out the best feasible grasp: signed arm and gripper commands over LCM, "
             "followed through the drivers' status");
  c.implements("source 000, section IV (the grasp sequence); design.md, drivers");
  c.input<GraspCandidates>("grasps", "grasp.filter's output: checked, in the arm's base frame");
  c.settings<Settings>();
  c.serial();
  return c;
}

void GraspActor::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::key_file, "key_file", "", "the key shared with the drivers (required; graspflow keygen FILE)");
  s.add(&Settings::url, "url", "", "LCM URL; empty: the graph's lcm.url");
  s.add(&Settings::arm_prefix, "arm_prefix", "", "the arm driver's channels: PREFIX_COMMAND, _STATUS, _REJECTED");
  s.add(&Settings::gripper_prefix, "gripper_prefix", "", "the gripper driver's channels");
  s.add(&Settings::heartbeat_channel, "heartbeat_channel", "", "where the planner's heartbeat goes");
  s.add(&Settings::heartbeat_hz, "heartbeat_hz", "Hz", "").range(0.5, 1000);
  s.add(&Settings::approach_m, "approach_m", "m", "the pre-grasp point's distance back along the approach").range(0, 1);
  s.add(&Settings::lift_m, "lift_m", "m", "how far the arm lifts the grasped cloth").range(0, 1);
  s.add(&Settings::speed, "speed", "m/s", "arm speed to the pre-grasp point and when lifting").range(0.001, 10);
  s.add(&Settings::approach_speed, "approach_speed", "m/s", "arm speed from the pre-grasp point to the grasp").range(0.001, 10);
  s.add(&Settings::grip_force_n, "grip_force_n", "N", "").range(0, 1000);
  s.add(&Settings::resend_s, "resend_s", "s", "send a step again when no status has taken it up by then").range(0.01, 60);
  s.add(&Settings::step_timeout_s, "step_timeout_s", "s", "a step not done by then fails the sequence").range(0.1, 3600);
  s.add(&Settings::finish_timeout_s, "finish_timeout_s", "s", "close() waits this long for a sequence under way").range(0, 3600);
  s.add(&Settings::max_grasps, "max_grasps", "", "sequences per run").range(0, 1000000);
}

cv::Vec3d GraspActor::tool_rpy(const cv::Vec3d& approach, const cv::Vec3d& closing) {
  const cv::Vec3d z = cv::normalize(approach), y = cv::normalize(closing), x = y.cross(z);
  // R = [x y z] = Rz(yaw) Ry(pitch) Rx(roll).
  const double roll = std::atan2(y[2], z[2]);
  const double pitch = std::asin(std::clamp(-x[2], -1.0, 1.0));
  const double yaw = std::atan2(x[1], x[0]);
  return {roll, pitch, yaw};
}

Status GraspActor::open(const Params& p) {
  const auto settings = read_settings<Settings>(p);
  const std::string key_file = settings.key_file;
  if (key_file.empty()) return Status::error("act.grasp needs key_file: the key it signs commands with");
  auto key = bus::CommandKey::load(key_file);
  if (!key) return key.status();
  key_ = std::move(*key);
  auto bus = bus::LcmBus::open(bus::stage_url(settings.url, p));
  if (!bus) return bus.status();
  bus_ = *bus;
  sender_ = "graspflow/" + p.surroundings().graph + "/" + p.surroundings().stage;
  const std::string arm = settings.arm_prefix, gripper = settings.gripper_prefix;
  arm_command_ = arm + "_COMMAND";
  gripper_command_ = gripper + "_COMMAND";
  heartbeat_channel_ = settings.heartbeat_channel;
  heartbeat_period_s_ = 1.0 / settings.heartbeat_hz;
  approach_m_ = settings.approach_m;
  lift_m_ = settings.lift_m;
  speed_ = settings.speed;
  approach_speed_ = settings.approach_speed;
  grip_force_n_ = settings.grip_force_n;
  resend_s_ = settings.resend_s;
  step_timeout_s_ = settings.step_timeout_s;
  finish_timeout_s_ = settings.finish_timeout_s;
  max_grasps_ = static_cast<int>(settings.max_grasps);
  next_seq_ = bus::now_utime();

  subs_.push_back(bus_->subscribe<graspflow_msgs::arm_status_t>(
      arm + "_STATUS", [this](const graspflow_msgs::arm_status_t& s, const bus::LcmBus::Received&) {
        std::lock_guard lock(mutex_);
        arm_status_ = s;
        wake_.notify_all();
      }));
  subs_.push_back(bus_->subscribe<graspflow_msgs::gripper_status_t>(
      gripper + "_STATUS", [this](const graspflow_msgs::gripper_status_t& s, const bus::LcmBus::Received&) {
        std::lock_guard lock(mutex_);
        gripper_status_ = s;
        wake_.notify_all();
      }));
  for (const std::string& channel : {arm + "_REJECTED", gripper + "_REJECTED"})
    subs_.push_back(bus_->subscribe<graspflow_msgs::rejection_t>(
        channel, [this](const graspflow_msgs::rejection_t& r, const bus::LcmBus::Received&) {
          std::lock_guard lock(mutex_);
          // A driver that has not heard the planner yet (just restarted, say) refuses for now:
          // the step is sent again after resend_s, not given up.
          if (r.reason == "planner_lost") return;
          if (step_ < steps_.size() && r.command_sender == sender_ && r.command_seq == step_seq_) {
            failure_ = r.driver + " rejected the " + steps_[step_].phase + " step: " + r.reason +
                       (r.detail.empty() ? "" : " (" + r.detail + ")");
            steps_.clear();
            step_ = 0;
            wake_.notify_all();
          }
        }));
  actor_ = std::thread([this] { actor_loop(); });
  return Status::ok();
}

void GraspActor::send(const Step& s) {
  step_seq_ = ++next_seq_;
  step_sent_ = Clock::now();
  graspflow_msgs::header_t h;
  h.seq = static_cast<int64_t>(grasp_frame_);  // the frame whose grasp this carries out
  h.utime = bus::now_utime();
  h.sender = sender_;
  if (s.arm) {
    graspflow_msgs::arm_command_t c{};
    c.header = h;
    c.command_seq = step_seq_;
    c.action = s.action;
    c.phase = s.phase;
    for (int i = 0; i < 3; ++i) {
      c.position[i] = s.position[i];
      c.rpy[i] = s.rpy[i];
    }
    c.max_speed = s.speed;
    key_->sign(c);
    bus_->publish(arm_command_, c);
  } else {
    graspflow_msgs::gripper_command_t c{};
    c.header = h;
    c.command_seq = step_seq_;
    c.action = s.action;
    c.width_m = s.width_m;
    c.force_n = s.action == "close" ? grip_force_n_ : 0;
    c.speed = 0.05;
    key_->sign(c);
    bus_->publish(gripper_command_, c);
  }
}

bool GraspActor::step_done(const Step& s) const {
  if (s.arm) return arm_status_ && arm_status_->last_command_seq == step_seq_ && arm_status_->at_goal;
  if (!gripper_status_ || gripper_status_->last_command_seq != step_seq_) return false;
  return gripper_status_->state == (s.action == "open" ? "open" : "closed");
}

void GraspActor::actor_loop() {
  std::unique_lock lock(mutex_);
  auto next_heartbeat = Clock::now();
  int64_t beats = 0;
  while (!stopping_) {
    const auto now = Clock::now();
    if (now >= next_heartbeat) {
      graspflow_msgs::heartbeat_t hb;
      hb.header.seq = ++beats;
      hb.header.utime = bus::now_utime();
      hb.header.sender = sender_;
      hb.period_us = static_cast<int64_t>(heartbeat_period_s_ * 1e6);
      hb.state = steps_.empty() ? "idle" : "grasping: " + steps_[step_].phase;
      bus_->publish(heartbeat_channel_, hb);
      next_heartbeat = now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(heartbeat_period_s_));
    }
    if (step_ < steps_.size()) {
      const Step& s = steps_[step_];
      if (step_seq_ == 0) {
        step_started_ = now;
        send(s);
      } else if (step_done(s)) {
        ++step_;
        step_seq_ = 0;
        if (step_ == steps_.size()) {
          outcome_ = gripper_status_ && gripper_status_->holding ? "lifted, the gripper holding the cloth"
                                                                  : "lifted, but the gripper holds nothing";
          steps_.clear();
          step_ = 0;
          wake_.notify_all();
        }
        continue;
      } else if (std::chrono::duration<double>(now - step_started_).count() > step_timeout_s_) {
        failure_ = "the " + s.phase + " step was not done within " + std::to_string(step_timeout_s_) +
                   " s (is graspflow-" + (s.arm ? "arm" : "gripper") + "-driver running?)";
        steps_.clear();
        step_ = 0;
        wake_.notify_all();
      } else {
        // Taken up means the driver's status names this command; otherwise send it again.
        const bool taken = s.arm ? arm_status_ && arm_status_->last_command_seq == step_seq_
                                 : gripper_status_ && gripper_status_->last_command_seq == step_seq_;
        if (!taken && std::chrono::duration<double>(now - step_sent_).count() > resend_s_) send(s);
      }
    }
    wake_.wait_until(lock, std::min(next_heartbeat, Clock::now() + std::chrono::milliseconds(20)));
  }
}

Status GraspActor::process(FrameContext& frame) {
  const GraspCandidates& grasps = frame.in<GraspCandidates>("grasps");
  const GraspCandidate* best = nullptr;
  for (const auto& g : grasps)
    if (g.checked && g.feasible) {
      best = &g;
      break;
    }
  if (!best) return Status::ok();
  std::lock_guard lock(mutex_);
  if (!steps_.empty() || sequences_ >= max_grasps_) {
    ++frames_passed_over_;
    return Status::ok();
  }
  const cv::Vec3d rpy = tool_rpy(best->base_approach, best->base_closing);
  const cv::Vec3d pre = best->base_position - approach_m_ * cv::normalize(best->base_approach);
  const cv::Vec3d lifted = best->base_position + cv::Vec3d(0, 0, lift_m_);
  steps_ = {
      {"open", false, {}, {}, 0, best->opening_m, "open"},
      {"approach", true, pre, rpy, speed_, 0, "move"},
      {"grasp", true, best->base_position, rpy, approach_speed_, 0, "move"},
      {"close", false, {}, {}, 0, 0.0, "close"},
      {"lift", true, lifted, rpy, speed_, 0, "move"},
  };
  step_ = 0;
  step_seq_ = 0;
  failure_.clear();
  ++sequences_;
  grasp_frame_ = frame.seq();
  log_note("act.grasp: frame " + std::to_string(frame.seq()) + ": grasping at (" + std::to_string(best->base_position[0]) +
           ", " + std::to_string(best->base_position[1]) + ", " + std::to_string(best->base_position[2]) +
           ") m, base frame");
  wake_.notify_all();
  return Status::ok();
}

Status GraspActor::close() {
  std::unique_lock lock(mutex_);
  const bool finished = wake_.wait_for(lock, std::chrono::duration<double>(finish_timeout_s_),
                                       [this] { return steps_.empty(); });
  std::string failure = failure_;
  if (!finished) failure = "the grasp sequence was still at its " + steps_[step_].phase + " step after " +
                           std::to_string(finish_timeout_s_) + " s";
  stopping_ = true;
  wake_.notify_all();
  lock.unlock();
  if (actor_.joinable()) actor_.join();
  subs_.clear();
  if (frames_passed_over_ > 0)
    log_note("act.grasp: " + std::to_string(frames_passed_over_) + " frames with a feasible grasp passed over "
             "(a sequence was under way, or max_grasps reached)");
  if (!failure.empty()) return Status::error("act.grasp: " + failure);
  if (sequences_ > 0) log_note("act.grasp: " + outcome_);
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::GraspActor)
