// capture.stereo_dir: a recorded stereo sequence from a folder.
//
// Layout (docs/stages.md):
//   DIR/left/NAME_0000.png ...   numbered images, PNG or JPEG; sorted by the last number in
//   DIR/right/NAME_0000.png ...  the name, and left and right must carry the same numbers
//   DIR/calibration.yml          OpenCV FileStorage: either K1 D1 K2 D2 R T (+ image_width,
//                                image_height), rectified here once, or P1 P2 of images
//                                that are rectified already; or a ZED's SN<serial>.conf, or a
//                                ROS camera_info pair "left.yaml,right.yaml"
//                                (stages/capture/stereo_calibration.h)
//   DIR/frames.yml               optional: `frames: [{ index: 0, rotation_deg: 12, grips: [x, y] }, ...]`
//                                (grips: where the gripper holds the cloth in the left image, px)
//
// Every problem is reported with the file: at open, a missing folder or calibration, counts
// or numbers that do not pair up, a bad calibration; per frame, an image that cannot be read,
// is truncated, or whose size differs from the calibration.
//
// Parameters:
//   dir          string, the sequence's folder (required)
//   calibration  string, the calibration file, relative to dir (default calibration.yml); a ROS
//                pair as "left.yaml,right.yaml"
//   frames       int, at most this many frames; 0 for all (default 0)
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/stage.h"
#include "stages/payload/image.h"

namespace graspflow::vision {

class StereoDirSource : public Stage {
 public:
  struct Settings {
    std::string dir = "";
    std::string calibration = "calibration.yml";
    int64_t frames = 0;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;

  /// The image files of one camera's folder, sorted by their number; an error names the file.
  static Status list_images(const std::string& dir, std::vector<std::string>& files, std::vector<long>& numbers);
  /// The frames' info: their index, and from META (frames.yml, when it exists) rotations and grips.
  static Status read_frame_info(const std::string& meta, size_t count, std::vector<FrameInfo>& info);
  /// False (with why) for a PNG without its IEND chunk or a JPEG without its end marker.
  static bool complete_image_file(const std::string& path, std::string& why);

 private:
  Settings settings_;
  Status read(const std::string& path, cv::Mat& out) const;

  std::vector<std::string> left_, right_;
  std::vector<FrameInfo> info_;
  StereoRig rig_;
  cv::Mat maps_[4];  // left x, left y, right x, right y; empty when already rectified
  size_t next_ = 0;
  size_t count_ = 0;
};

}  // namespace graspflow::vision
