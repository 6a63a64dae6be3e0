// capture.rgbd_dir: a recorded RGB-D sequence from a folder, as RealSense, Azure Kinect, ZED
// and ROS tools write them once split into images.
//
// Layout (docs/real-cameras.md):
//   DIR/color/NAME_0000.png ...  colour images, PNG or JPEG, numbered (the last number in the name)
//   DIR/depth/NAME_0000.png ...  16-bit single-channel PNGs of the same numbers, registered to the
//                                colour images: depth in units of `depth_unit_mm` (1: millimetres),
//                                0 where the sensor gave no reading
//   DIR/intrinsics.yml           the colour camera's intrinsics, in one of four forms (YAML or JSON):
//                                  fx, fy, cx, cy [, width, height]         (this project's)
//                                  camera_matrix: { data: [9] }, image_width, image_height
//                                                                           (ROS camera_calibration)
//                                  K: [9] (or k:), width, height            (a ROS CameraInfo message)
//                                  focal_lengths_in_pixels: {fx, fy}, principal_point_in_pixels:
//                                  {cx, cy}, image_resolution: {width, height} (ICRA 2024 cloth competition)
//   DIR/frames.yml               optional, as capture.stereo_dir's: grips per frame
//
// Every problem names the file: a depth image that is not 16-bit, a size that differs from the
// colour image's or the intrinsics', numbers that do not pair up, a file cut short.
//
// Parameters:
//   dir            string, the sequence's folder (required)
//   intrinsics     string, the intrinsics file, relative to dir (default intrinsics.yml)
//   depth_unit_mm  double, millimetres per depth unit (default 1)
//   frames         int, at most this many frames; 0 for all (default 0)
//   grips          string, a grip track file (stages/capture/grip_track.h), instead of frames.yml's grips
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "engine/stage.h"
#include "stages/capture/grip_track.h"
#include "stages/payload/depth.h"
#include "stages/payload/image.h"

namespace graspflow::vision {

/// A colour camera's pinhole intrinsics.
struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;  ///< 0 when the file does not say
  /// Reads any of the four forms capture.rgbd_dir documents; an error names the file.
  static Result<Intrinsics> read(const std::string& path);
};

class RgbdDirSource : public Stage {
 public:
  struct Settings {
    std::string dir;
    std::string intrinsics = "intrinsics.yml";
    double depth_unit_mm = 1;
    int64_t frames = 0;
    std::string grips;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;

 private:
  Settings settings_;
  Intrinsics intrinsics_;
  std::vector<std::string> color_, depth_;
  std::vector<FrameInfo> info_;
  size_t next_ = 0, count_ = 0;
};

}  // namespace graspflow::vision
