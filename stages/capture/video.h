// capture.video: the frames of a video file through OpenCV's FFmpeg backend.
//
// One camera: `left` carries each frame, while `right` and `rig` carry nothing, so every stage
// that needs the stereo pair is skipped on every frame; the stage says so once when it opens.
// A side-by-side stereo video (a ZED's, left eye on the left half): `side_by_side: true` with
// a `calibration` (stages/capture/stereo_calibration.h: OpenCV, ZED .conf or a ROS pair)
// splits each frame, rectifies both halves and gives `right` and `rig` too. Ports match
// capture.stereo_dir, so the same graph runs on either.
//
// A video that ends before the frame count its container declares was cut short or is corrupt
// there: the stage fails on that frame ("read 269 of 1049 frames: the file is truncated or
// corrupt at frame 269"), after the frames before it have gone through the graph, unless
// `allow_truncated` says to end there with a warning. FFmpeg's own messages are silenced
// (OPENCV_FFMPEG_LOGLEVEL, unless the user set it), so the stage's message is what one reads.
//
// Parameters:
//   path             string, the video file (required)
//   frames           int, at most this many frames; 0 for all (default 0)
//   start_frame      int, the first frame to send, counted from 0 (default 0)
//   start_s          double, or the first frame at this time in seconds; -1: unset (default -1)
//   allow_truncated  bool, end with a warning, not an error, when the file holds fewer frames
//                    than declared (default false)
//   side_by_side     bool, each frame holds the left and right images side by side (default false)
//   calibration      string, the stereo calibration of a side-by-side video (default "")
//   grips            string, a grip track: where the robot holds the cloth in the image, per
//                    frame, for FrameInfo.grips (default "": unknown)
//                    (stages/capture/grip_track.h)
#pragma once

#include <optional>
#include <vector>

#include <opencv2/videoio.hpp>

#include "engine/stage.h"
#include "stages/capture/grip_track.h"
#include "stages/payload/image.h"

namespace graspflow::vision {

class VideoSource : public Stage {
 public:
  struct Settings {
    std::string path = "";
    int64_t frames = 0;
    int64_t start_frame = 0;
    double start_s = -1;
    bool allow_truncated = false;
    bool side_by_side = false;
    std::string calibration;
    std::string grips;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  Status close() override;

 private:
  /// The end of the file: an error when it came before the declared count.
  Status end_of_file(FrameContext& frame);

  Settings settings_;
  std::optional<GripTrack> grips_;
  StereoRig rig_;     // side by side only
  cv::Mat maps_[4];   // rectification of the two halves; empty when rectified already
  cv::VideoCapture video_;
  int64_t declared_ = 0;  // frames the container declares; 0 when it says none
  int64_t start_ = 0;     // the first frame sent
  int64_t next_ = 0;      // the file's number of the next frame read
  int64_t produced_ = 0;
  bool ended_ = false;
};

}  // namespace graspflow::vision
