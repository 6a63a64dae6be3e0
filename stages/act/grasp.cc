#include "stages/act/grasp.h"

#include <cmath>

#include "bus/lcm_section.h"
#include "engine/log.h"
#include "engine/registry.h"
#include "stages/lcm_codec.h"
#include "graspflow_msgs/arm_command_t.hpp"
#include "graspflow_msgs/gripper_command_t.hpp"

namespace graspflow::vision {

Contract GraspActor::contract() {
  Contract c("act.grasp", "Carries out the best feasible grasp: signed arm and gripper commands over LCM, "
             "followed through the drivers' status");
  c.implements("source 000, section IV (the grasp sequence); design.md, drivers");
  c.input<GraspCandidates>("grasps", "grasp.filter's output: checked, in the arm's base frame");
  c.settings<Settings>();
  c.serial();
  c.reads_provenance();  // every command of a sequence carries its frame's
  return c;
}

void GraspActor::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::key_file, "key_file", "", "the key shared with the drivers (required; graspflow keygen FILE)");
  s.add(&Settings::url, "url", "", "LCM URL; empty: the graph's lcm.url");
  s.add(&Settings::arm_prefix, "arm_prefix", "", "the arm driver's channels: PREFIX_COMMAND, _STATUS, _REJECTED");
  s.add(&Settings::gripper_prefix, "gripper_prefix", "", "the gripper driver's channels");
  s.add(&Settings::heartbeat_channel, "heartbeat_channel", "", "where the planner's heartbeat goes");
  s.add(&Settings::heartbeat_hz, "heartbeat_hz", "Hz", "the planner's heartbeat rate, which the drivers' watchdog hears")
      .range(0.5, 1000);
  s.add(&Settings::approach_m, "approach_m", "m", "the pre-grasp point's distance back along the approach").range(0, 1);
  s.add(&Settings::lift_m, "lift_m", "m", "how far the arm lifts the grasped cloth").range(0, 1);
  s.add(&Settings::speed, "speed", "m/s", "arm speed to the pre-grasp point and when lifting").range(0.001, 10);
  s.add(&Settings::approach_speed, "approach_speed", "m/s", "arm speed from the pre-grasp point to the grasp").range(0.001, 10);
  s.add(&Settings::grip_force_n, "grip_force_n", "N", "the gripper's closing force").range(0, 1000);
  s.add(&Settings::resend_s, "resend_s", "s", "send a step again when no status has taken it up by then").range(0.01, 60);
  s.add(&Settings::step_timeout_s, "step_timeout_s", "s", "a step not done by then fails the sequence").range(0.1, 3600);
  s.add(&Settings::tick_s, "tick_s", "s", "how often the sequence is followed between frames (the engine's tick)")
      .range(0.001, 1);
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
  settings_ = read_settings<Settings>(p);
  if (settings_.key_file.empty()) return Status::error("act.grasp needs key_file: the key it signs commands with");
  auto key = bus::CommandKey::load(settings_.key_file);
  if (!key) return key.status();
  key_ = std::move(*key);
  auto bus = bus::LcmBus::open(bus::stage_url(settings_.url, p));
  if (!bus) return bus.status();
  bus_ = *bus;
  sender_ = "graspflow/" + p.surroundings().graph + "/" + p.surroundings().stage;
  const std::string arm = settings_.arm_prefix, gripper = settings_.gripper_prefix;
  arm_command_ = arm + "_COMMAND";
  gripper_command_ = gripper + "_COMMAND";
  heartbeat_.emplace(bus_, settings_.heartbeat_channel, sender_, settings_.heartbeat_hz, *key_);
  next_seq_ = bus::now_utime();

  // What the drivers say is believed only when signed, fresh and new (bus/signed_screen.h): a
  // process without the key cannot make a step look done or a sequence look rejected.
  status_screen_.emplace(*key_, bus::Freshness{});
  rejection_screen_.emplace(*key_, bus::Freshness{});
  subs_.push_back(bus_->subscribe<graspflow_msgs::arm_status_t>(
      arm + "_STATUS", [this](const graspflow_msgs::arm_status_t& s, const bus::LcmBus::Received&) {
        std::lock_guard lock(mutex_);
        if (believed(s, *status_screen_)) arm_status_ = s;
      }));
  subs_.push_back(bus_->subscribe<graspflow_msgs::gripper_status_t>(
      gripper + "_STATUS", [this](const graspflow_msgs::gripper_status_t& s, const bus::LcmBus::Received&) {
        std::lock_guard lock(mutex_);
        if (believed(s, *status_screen_)) gripper_status_ = s;
      }));
  for (const std::string& channel : {arm + "_REJECTED", gripper + "_REJECTED"})
    subs_.push_back(bus_->subscribe<graspflow_msgs::rejection_t>(
        channel, [this](const graspflow_msgs::rejection_t& r, const bus::LcmBus::Received&) {
          std::lock_guard lock(mutex_);
          if (!believed(r, *rejection_screen_)) return;
          // A driver that has not heard the planner yet, or was restarted since its last status
          // (a new boot_id), refuses for now: the step is sent again after resend_s, with the
          // boot_id of its newest status, not given up.
          if (r.reason == "planner_lost" || r.reason == "other_boot") return;
          if (step_ < steps_.size() && r.command_sender == sender_ && r.command_seq == step_seq_) {
            failure_ = r.driver + " rejected the " + steps_[step_].phase + " step: " + r.reason +
                       (r.detail.empty() ? "" : " (" + r.detail + ")");
            steps_.clear();
            step_ = 0;
          }
        }));
  return Status::ok();
}

void GraspActor::send(const Step& s) {
  step_seq_ = ++next_seq_;
  step_sent_ = Clock::now();
  // The frame whose grasp this carries out, and where that frame had been.
  const graspflow_msgs::header_t h = make_header(grasp_frame_, sender_, grasp_provenance_);
  if (s.arm) {
    graspflow_msgs::arm_command_t c{};
    c.header = h;
    c.command_seq = step_seq_;
    c.boot_id = arm_status_ ? arm_status_->boot_id : 0;  // 0 before any status: refused, sent again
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
    c.boot_id = gripper_status_ ? gripper_status_->boot_id : 0;
    c.action = s.action;
    c.width_m = s.width_m;
    c.force_n = s.action == "close" ? settings_.grip_force_n : 0;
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

Clock::duration GraspActor::tick_period() const {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(settings_.tick_s));
}

bool GraspActor::busy() const {
  std::lock_guard lock(mutex_);
  return !steps_.empty();
}

Status GraspActor::tick() {
  std::lock_guard lock(mutex_);
  heartbeat_->beat_if_due([this] { return steps_.empty() ? std::string("idle") : "grasping: " + steps_[step_].phase; });
  const auto now = Clock::now();
  // A step the drivers report done lets the next one go out in the same tick.
  while (step_ < steps_.size()) {
    const Step& s = steps_[step_];
    if (step_seq_ == 0) {
      step_started_ = now;
      send(s);
      return Status::ok();
    }
    if (step_done(s)) {
      ++step_;
      step_seq_ = 0;
      if (step_ == steps_.size()) {
        outcome_ = gripper_status_ && gripper_status_->holding ? "lifted, the gripper holding the cloth"
                                                                : "lifted, but the gripper holds nothing";
        steps_.clear();
        step_ = 0;
      }
      continue;
    }
    // Taken up means the driver's status names this command; otherwise send it again.
    const bool taken = s.arm ? arm_status_ && arm_status_->last_command_seq == step_seq_
                             : gripper_status_ && gripper_status_->last_command_seq == step_seq_;
    // The arm driver holds the arm when it loses the planner's heartbeat (this process was
    // stalled, say) and keeps it held until a new command: once it hears the planner again,
    // the step is sent again, and its time starts anew.
    const bool held = s.arm && taken && arm_status_->state == "holding";
    const double since_sent = std::chrono::duration<double>(now - step_sent_).count();
    if (held && arm_status_->planner_alive && since_sent > settings_.resend_s) {
      step_started_ = now;
      send(s);
      return Status::ok();
    }
    if (std::chrono::duration<double>(now - step_started_).count() > settings_.step_timeout_s) {
      failure_ = "the " + s.phase + " step was not done within " + std::to_string(settings_.step_timeout_s) +
                 " s: " + why_not_done(s);
      steps_.clear();
      step_ = 0;
      return Status::ok();
    }
    if (!taken && since_sent > settings_.resend_s) send(s);
    return Status::ok();
  }
  return Status::ok();
}

std::string GraspActor::why_not_done(const Step& s) const {
  const std::string driver = std::string("graspflow-") + (s.arm ? "arm" : "gripper") + "-driver";
  const bool heard = s.arm ? arm_status_.has_value() : gripper_status_.has_value();
  if (!heard) return "no status from " + driver + " at all (is it running, on this LCM URL?)";
  const int64_t last = s.arm ? arm_status_->last_command_seq : gripper_status_->last_command_seq;
  const std::string state = s.arm ? arm_status_->state : gripper_status_->state;
  if (last != step_seq_)
    return driver + " never took it up (its last command is " + std::to_string(last) + ", its state " + state + ")";
  return driver + " took it up but reports " + state + (s.arm && !arm_status_->planner_alive ? ", without the planner" : "");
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
  if (!steps_.empty() || sequences_ >= settings_.max_grasps) {
    ++frames_passed_over_;
    return Status::ok();
  }
  const cv::Vec3d rpy = tool_rpy(best->base_approach, best->base_closing);
  const cv::Vec3d pre = best->base_position - settings_.approach_m * cv::normalize(best->base_approach);
  const cv::Vec3d lifted = best->base_position + cv::Vec3d(0, 0, settings_.lift_m);
  steps_ = {
      {"open", false, {}, {}, 0, best->opening_m, "open"},
      {"approach", true, pre, rpy, settings_.speed, 0, "move"},
      {"grasp", true, best->base_position, rpy, settings_.approach_speed, 0, "move"},
      {"close", false, {}, {}, 0, 0.0, "close"},
      {"lift", true, lifted, rpy, settings_.speed, 0, "move"},
  };
  step_ = 0;
  step_seq_ = 0;
  failure_.clear();
  ++sequences_;
  grasp_frame_ = frame.source_seq();  // as publish.lcm names it
  grasp_provenance_ = frame.provenance();
  log_note("act.grasp: frame " + std::to_string(frame.seq()) + ": grasping at (" + std::to_string(best->base_position[0]) +
           ", " + std::to_string(best->base_position[1]) + ", " + std::to_string(best->base_position[2]) +
           ") m, base frame");
  return Status::ok();
}

Status GraspActor::close() {
  // The engine has ticked until no sequence was under way (busy()); the status handlers go.
  subs_.clear();
  std::lock_guard lock(mutex_);
  for (const auto& [reason, n] : refused_)
    log_note("act.grasp: " + std::to_string(n) + " driver messages not believed: " + reason);
  if (frames_passed_over_ > 0)
    log_note("act.grasp: " + std::to_string(frames_passed_over_) + " frames with a feasible grasp passed over "
             "(a sequence was under way, or max_grasps reached)");
  if (!failure_.empty()) return Status::error("act.grasp: " + failure_);
  if (sequences_ > 0) log_note("act.grasp: " + outcome_);
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::GraspActor)
