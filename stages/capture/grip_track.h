// A grip track: where the robot holds the cloth in a recording's image, frame by frame, for
// FrameInfo.grips, when the recording has no kinematics beside it.
//
// A text file of lines `FRAME X_PX Y_PX` (the grip from that frame on, moving linearly to the
// next such line) or `FRAME -` (nothing held in view from that frame on), in increasing frame
// order; `#` starts a comment. Before its first line nothing is held.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/stage.h"

namespace graspflow::vision {

/// Where a robot holds the cloth in a video, per frame, from a grip track file.
class GripTrack {
 public:
  /// Reads PATH; an error names the file and line.
  static Result<GripTrack> read(const std::string& path);
  /// The grip on frame `frame`, or nothing when none is held in view.
  std::optional<cv::Point2f> at(int64_t frame) const;

 private:
  struct Key {
    int64_t frame;
    std::optional<cv::Point2f> grip;
  };
  std::vector<Key> keys_;
};

}  // namespace graspflow::vision
