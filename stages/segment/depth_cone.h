// segment.depth_cone: the cloth a gripper holds, from depth: the points inside a cone hanging
// from the grip, and not far in front of or behind it (source 003, section 3.3.1: "the points
// inside a cone from the holding gripper's tool point, 1.5 m long with a 30-degree aperture,
// masking everything else", cables and the floor). No colour, so no background to learn and no
// green screen: it works on any room, wherever a depth camera (RGB-D, or stereo's points) sees
// the cloth.
//
// The grip's pixel comes with the frame (FrameInfo.grips); its 3-D point is the median of the
// nearest readings within `grip_window_px` of it (the fingers and the cloth they hold). A pixel is cloth when its point Q, against the grip
// point P and the unit vector `down` (the robot's vertical, in the camera's frame), has
//   -above_m <= t = (Q - P) . down <= length_m,   |Q - P - t down| <= grip_radius_m + t tan(aperture / 2),
//   and Q.z - P.z <= behind_m (the wall behind), P.z - Q.z <= front_m (an arm in front).
// The mask is then closed by `morph_px` (the sensor's holes inside the cloth) and reduced to its
// largest part. The confidence is the share of the mask's pixels that had a reading.
//
// Parameters:
//   length_m        double, the cone's length below the grip (default 1.5)
//   aperture_deg    double, the cone's full opening angle (default 30)
//   grip_radius_m   double, the cone's radius at the grip: the cloth is that wide there (default 0.06)
//   above_m         double, how far above the grip the cloth may reach, over the fingers (default 0.05)
//   behind_m        double, points further than this behind the grip are background (default 0.3)
//   front_m         double, points nearer than this in front of the grip are not the cloth (default 0.3)
//   down            string, the robot's vertical in the camera's frame, "x,y,z" (default "0,1,0":
//                   a camera looking level, image rows going down)
//   grip_window_px  int, the readings around the grip's pixel that place it in 3-D (default 15)
//   morph_px        int, the closing that fills the sensor's holes (default 5)
#pragma once

#include <atomic>

#include "engine/stage.h"
#include "stages/debug_images.h"
#include "stages/payload/depth.h"
#include "stages/payload/foreground.h"
#include "stages/payload/image.h"
#include "stages/payload/points.h"
#include "stages/segment/plausibility.h"

namespace graspflow::vision {

/// A direction given as text "x,y,z" (the parameter `name`), as a unit vector, or why not.
Result<cv::Vec3f> parse_direction(const std::string& text, const std::string& name);

class DepthConeSegment : public Stage {
 public:
  struct Settings {
    double length_m = 1.5;
    double aperture_deg = 30;
    double grip_radius_m = 0.06;
    double above_m = 0.05;
    double behind_m = 0.3;
    double front_m = 0.3;
    std::string down = "0,1,0";
    int64_t grip_window_px = 15;
    int64_t morph_px = 5;
    static void declare(SettingList<Settings>& s);
    /// `down` as a unit vector, or why it is not one.
    Result<cv::Vec3f> down_vector() const;
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  std::string report() const override { return debug_.report(); }

  /// The cloth's mask in `xyz` (CV_32FC3, camera frame, NaN where there is no reading), hanging
  /// from the pixel `grip`; empty when the grip has no reading near it. `confidence` receives
  /// the share of the mask's pixels with a reading. Exposed for tests.
  static cv::Mat segment(const cv::Mat& xyz, cv::Point2f grip, const Settings& s, cv::Vec3f down,
                         double* confidence = nullptr);
  /// A depth image's points, NaN where it has no reading.
  static cv::Mat points_of(const DepthImage& depth);

 private:
  Settings settings_;
  cv::Vec3f down_;
  MaskPlausibility plausibility_{"segment.depth_cone"};
  DebugImages debug_;
  std::atomic<bool> said_no_grip_reading_{false};  // a parallel stage: several workers may say it
};

}  // namespace graspflow::vision
