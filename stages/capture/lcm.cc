#include "stages/capture/lcm.h"

#include <thread>

#include "bus/lcm_section.h"
#include "engine/log.h"
#include "engine/registry.h"
#include "stages/lcm_codec.h"

namespace graspflow::vision {

Contract LcmCapture::contract() {
  Contract c("capture.lcm", "Camera images from an LCM channel, live or from an lcm-logger log");
  c.output<Image>("image", "the image, decoded");
  c.output<FrameInfo>("info", "index: the sender's sequence number (header.seq)");
  c.settings<Settings>();
  return c;
}

void LcmCapture::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::channel, "channel", "", "the channel of graspflow_msgs.image_t messages");
  s.add(&Settings::log, "log", "", "an lcm-logger log to read instead of listening live");
  s.add(&Settings::url, "url", "", "live: the LCM URL; empty: the graph's lcm.url");
  s.add(&Settings::frames, "frames", "frames", "end after this many images; 0: when the log ends or the timeout passes")
      .range(0, 1LL << 40);
  s.add(&Settings::timeout_s, "timeout_s", "s", "live: end when no image has come for this long; 0: wait forever")
      .range(0, 1e9);
  s.add(&Settings::queue, "queue", "images", "live: images kept while the pipeline is busy; beyond, the oldest "
              "is dropped and counted").range(1, 1024);
  s.add(&Settings::paced, "paced", "", "log: release images at the times they were recorded");
}

Status LcmCapture::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  if (!settings_.log.empty()) {
    log_ = std::make_unique<lcm::LogFile>(settings_.log, "r");
    if (!log_->good()) return Status::error(settings_.log + ": cannot read the LCM log");
    return Status::ok();
  }
  auto bus = bus::LcmBus::open(bus::stage_url(settings_.url, p));
  if (!bus) return bus.status();
  live_.open(*bus, settings_.channel, static_cast<size_t>(settings_.queue));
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
    if (ev->channel != settings_.channel) continue;
    if (Status s = bus::decode_message(ev->data, ev->datalen, msg); !s.is_ok())
      return Status::error(settings_.log + ": event " + std::to_string(event_) + " on " + settings_.channel +
                           " is not a graspflow_msgs.image_t: " + s.reason() + ": " + s.message());
    if (settings_.paced) {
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

Status LcmCapture::process(FrameContext& frame) {
  if (settings_.frames > 0 && emitted_ >= settings_.frames) {
    frame.end_of_stream();
    return Status::ok();
  }
  graspflow_msgs::image_t msg;
  bool end = false;
  if (log_) {
    if (Status s = next_from_log(msg, end); !s.is_ok()) return s;
  } else {
    end = !live_.next(frame, settings_.timeout_s, msg);
  }
  if (end) {
    frame.end_of_stream();
    return Status::ok();
  }
  frame.set_capture_time(Clock::now());
  if (msg.header.seq >= 0) frame.set_source_seq(static_cast<uint64_t>(msg.header.seq));
  // A frame in flight from another graph goes on with its record; a log's frames are replayed.
  if (!log_) frame.continue_provenance(arrived_with(msg.header));
  auto image = from_message(msg);
  if (!image)
    return Status::error((log_ ? settings_.log + ": event " + std::to_string(event_) : "channel " + settings_.channel) +
                         ", image " + std::to_string(msg.header.seq) + ": " + image.message());
  FrameInfo info;
  info.index = static_cast<int>(msg.header.seq);
  frame.out("image", std::move(*image));
  frame.out("info", info);
  ++emitted_;
  return Status::ok();
}

Status LcmCapture::close() {
  if (const int64_t dropped = live_.close(); dropped > 0)
    log_note("capture.lcm: " + std::to_string(dropped) + " messages on " + settings_.channel +
             " dropped before the pipeline (queue full or not an image_t)");
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::LcmCapture)
