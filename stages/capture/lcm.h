// capture.lcm: a source of camera images (graspflow_msgs.image_t) from an LCM channel, live or
// from a log that lcm-logger wrote.
//
// Live: images are queued as they arrive (up to `queue`; beyond it the oldest is dropped and
// counted) and the stream ends after `frames` images, or when none has come for `timeout_s`.
// From a log: every image on the channel, in the log's order, as fast as the pipeline takes
// them (offline mode) or at the times they were recorded (realtime mode's pacing is the log's).
// A message that does not decode is an error naming the log or the channel and the event.
//
// Outputs `image` and `info` (info.index is the sender's sequence number, header.seq, so a
// replay's frames can be matched to the recording's).
#pragma once

#include <memory>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include "bus/bus.h"
#include "engine/stage.h"
#include "graspflow_msgs/image_t.hpp"
#include "stages/capture/live_queue.h"

namespace graspflow::vision {

class LcmCapture : public Stage {
 public:
  struct Settings {
    std::string channel = "GRASPFLOW_IMAGE_LEFT";
    std::string log = "";
    std::string url = "";
    int64_t frames = 0;
    double timeout_s = 10;
    int64_t queue = 4;
    bool paced = false;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  Status close() override;

 private:
  Settings settings_;
  Status next_from_log(graspflow_msgs::image_t& msg, bool& end);

  int64_t emitted_ = 0;
  std::unique_ptr<lcm::LogFile> log_;
  int64_t event_ = 0;
  int64_t first_log_utime_ = -1;
  Clock::time_point first_wall_{};
  LiveQueue<graspflow_msgs::image_t> live_;
};

}  // namespace graspflow::vision
