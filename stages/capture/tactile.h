// capture.tactile: tactile windows, from recordings or live from LCM (docs/tactile.md).
//
// From recordings (`data`): one window per BioTac recording, `matM/matM_N_bio.csv` under the
// folder (or the one CSV file named), in material then recording order; `materials` keeps only
// those listed. A file that cannot be read fails its frame with the file and line, and the
// stream goes on with the next.
// Live (`channel`): each graspflow_msgs.tactile_t on the channel is one window (the gripper
// driver's simulated fingertip sends one per rub), queued as capture.lcm queues images.
//
// Parameters: data, materials, channel, url, frames, timeout_s, queue (graspflow stages).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "bus/bus.h"
#include "engine/stage.h"
#include "graspflow_msgs/tactile_t.hpp"
#include "stages/capture/live_queue.h"
#include "tactile/biotac_csv.h"

namespace graspflow::vision {

class TactileCapture : public Stage {
 public:
  struct Settings {
    std::string data = "";
    std::string materials = "";
    std::string channel = "";
    std::string url = "";
    int64_t frames = 0;
    double timeout_s = 10;
    int64_t queue = 16;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  Status close() override;

 private:
  Settings settings_;
  std::vector<tactile::RecordingFile> files_;
  size_t next_ = 0;
  int64_t emitted_ = 0;
  LiveQueue<graspflow_msgs::tactile_t> live_;
  bool live_mode_ = false;
};

}  // namespace graspflow::vision
