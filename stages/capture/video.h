// capture.video: the frames of a video file (or a camera index) through OpenCV's videoio.
//
// One camera only: `left` carries each frame, while `right` and `rig` carry nothing, so every
// stage that needs the stereo pair is skipped on every frame; the stage says so once when it
// opens. Ports match capture.stereo_dir, so the same graph runs on either.
//
// Parameters:
//   path    string, the video file (required)
//   frames  int, at most this many frames; 0 for all (default 0)
#pragma once

#include <opencv2/videoio.hpp>

#include "engine/stage.h"

namespace graspflow::vision {

class VideoSource : public Stage {
 public:
  struct Settings {
    std::string path = "";
    int64_t frames = 0;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  Status close() override;

 private:
  Settings settings_;
  cv::VideoCapture video_;
  int64_t produced_ = 0;
};

}  // namespace graspflow::vision
