#include "stages/capture/lcm.h"

#include <thread>

#include "engine/log.h"
#include "engine/registry.h"
#include "stages/lcm_codec.h"

namespace graspflow::vision {

Contract LcmCapture::contract() {
  Contract c("capture.lcm", "Camera images from an LCM channel, live or from an lcm-logger log");
  c.output<Image>("image", "the image, decoded");
  c.output<FrameInfo>("info", "index: the sender's sequence number (header.seq)");
  c.param_string("channel", "GRASPFLOW_IMAGE_LEFT", "", "the channel of graspflow_msgs.image_t messages");
  c.param_string("log", "", "", "an lcm-logger log to read instead of listening live");
  c.param_string("url", "", "", "live: the LCM URL; empty: the graph's lcm.url");
  c.param_int("frames", 0, "frames", "end after this many images; 0: when the log ends or the timeout passes")
      .range(0, 1LL << 40);
  c.param_double("timeout_s", 10, "s", "live: end when no image has come for this long; 0: wait forever")
      .range(0, 1e9);
  c.param_int("queue", 4, "images", "live: images kept while the pipeline is busy; beyond, the oldest "
              "is dropped and counted").range(1, 1024);
  c.param_bool("paced", false, "", "log: release images at the times they were recorded");
  return c;
}

Status LcmCapture::open(const Params& p) {
  channel_ = p.get_string("channel");
  frames_ = p.get_int("frames");
  timeout_s_ = p.get_double("timeout_s");
  queue_max_ = static_cast<size_t>(p.get_int("queue"));
  paced_ = p.get_bool("paced");
  log_path_ = p.get_string("log");
  if (!log_path_.empty()) {
    log_ = std::make_unique<lcm::LogFile>(log_path_, "r");
    if (!log_->good()) return Status::error(log_path_ + ": cannot read the LCM log");
    return Status::ok();
  }
  std::string error;
  bus_ = bus::LcmBus::open(p.get_string("url").empty() ? p.surroundings().lcm_url : p.get_string("url"), error);
  if (!bus_) return Status::error(error);
  sub_ = bus_->subscribe_raw(channel_, [this](const lcm::ReceiveBuffer& rbuf, const std::string&) {
    graspflow_msgs::image_t msg;
    const bool ok = msg.decode(rbuf.data, 0, rbuf.data_size) >= 0;
    std::lock_guard lock(mutex_);
    if (!ok) {
      ++dropped_;  // not an image_t: counted with the drops, reported at close
      return;
    }
    if (queue_.size() >= queue_max_) {
      queue_.pop_front();
      ++dropped_;
    }
    queue_.push_back(std::move(msg));
    arrived_.notify_one();
  });
  return Status::ok();
}

Status LcmCapture::next_from_log(graspflow_msgs::image_t& msg, bool& end) {
  for (;;) {
    const lcm::LogEvent* ev = log_->readNextEvent();
    if (!ev) {
      end = true;
      return Status::ok();
    }
    ++event_;
    if (ev->channel != channel_) continue;
    if (msg.decode(ev->data, 0, ev->datalen) < 0)
      return Status::error(log_path_ + ": event " + std::to_string(event_) + " on " + channel_ +
                           " is not a graspflow_msgs.image_t");
    if (paced_) {
      const auto now = Clock::now();
      if (first_log_utime_ < 0) {
        first_log_utime_ = ev->timestamp;
        first_wall_ = now;
      }
      const auto due = first_wall_ + std::chrono::microseconds(ev->timestamp - first_log_utime_);
      if (due > now) std::this_thread::sleep_until(due);
    }
    return Status::ok();
  }
}

Status LcmCapture::next_live(FrameContext& frame, graspflow_msgs::image_t& msg, bool& end) {
  std::unique_lock lock(mutex_);
  auto last = Clock::now();
  while (queue_.empty()) {
    if (frame.stop_requested()) {
      end = true;
      return Status::ok();
    }
    arrived_.wait_for(lock, std::chrono::milliseconds(50));
    if (queue_.empty() && timeout_s_ > 0 &&
        std::chrono::duration<double>(Clock::now() - last).count() > timeout_s_) {
      end = true;
      return Status::ok();
    }
  }
  msg = std::move(queue_.front());
  queue_.pop_front();
  return Status::ok();
}

Status LcmCapture::process(FrameContext& frame) {
  if (frames_ > 0 && emitted_ >= frames_) {
    frame.end_of_stream();
    return Status::ok();
  }
  graspflow_msgs::image_t msg;
  bool end = false;
  Status s = log_ ? next_from_log(msg, end) : next_live(frame, msg, end);
  if (!s.is_ok()) return s;
  if (end) {
    frame.end_of_stream();
    return Status::ok();
  }
  frame.set_capture_time(Clock::now());
  std::string error;
  auto image = from_message(msg, error);
  if (!image)
    return Status::error((log_ ? log_path_ + ": event " + std::to_string(event_) : "channel " + channel_) +
                         ", image " + std::to_string(msg.header.seq) + ": " + error);
  FrameInfo info;
  info.index = static_cast<int>(msg.header.seq);
  frame.out("image", std::move(*image));
  frame.out("info", info);
  ++emitted_;
  return Status::ok();
}

Status LcmCapture::close() {
  sub_.reset();
  std::lock_guard lock(mutex_);
  if (dropped_ > 0)
    log_note("capture.lcm: " + std::to_string(dropped_) + " messages on " + channel_ +
             " dropped before the pipeline (queue full or not an image_t)");
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::LcmCapture)
