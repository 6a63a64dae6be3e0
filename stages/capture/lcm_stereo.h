// capture.lcm_stereo: a live stereo pair from two LCM channels (graspflow_msgs.image_t), as
// graspflow-world publishes its stereo camera (WORLD_STEREO_LEFT and _RIGHT), paired by the
// sender's frame number (header.seq), with the rig's geometry from the parameters.
//
// Pairing: frame numbers rise on both channels, so of two images with different numbers the
// older one's other eye is lost: it is dropped, and the next image of its eye taken. Every drop
// is counted and said at close, as capture.lcm does.
//
// The images are rectified already (a simulated pair, or a driver that rectifies): principal
// points at the images' centres, the right camera `baseline_m` along the left one's x.
// `focal_px` is at 1632 px width, scaled with the images' width (graspflow-world's
// --image-scale renders smaller images with a proportionally shorter focal length).
//
// Outputs `left`, `right`, `rig` and `info` (info.index is the sender's frame number).
#pragma once

#include <string>

#include "engine/stage.h"
#include "graspflow_msgs/image_t.hpp"
#include "stages/capture/live_queue.h"

namespace graspflow::vision {

class LcmStereoCapture : public Stage {
 public:
  struct Settings {
    std::string left_channel = "WORLD_STEREO_LEFT";
    std::string right_channel = "WORLD_STEREO_RIGHT";
    std::string url = "";
    int64_t frames = 0;
    double timeout_s = 10;
    int64_t queue = 16;
    double focal_px = 1400;
    double baseline_m = 0.1;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  Status close() override;

 private:
  Settings settings_;
  PairedQueues<graspflow_msgs::image_t> eyes_;
  int64_t emitted_ = 0;
};

}  // namespace graspflow::vision
