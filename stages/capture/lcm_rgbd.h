// capture.lcm_rgbd: a live RGB-D camera from two LCM channels (graspflow_msgs.image_t), colour
// and depth, as graspflow-world publishes its RGB-D cameras (WORLD_HANGING_RGBD_COLOR and
// _DEPTH), paired by the sender's frame number (header.seq) as capture.lcm_stereo pairs its eyes.
//
// The depth is mono16 (raw rows of little-endian 16-bit millimetres, 0 where the sensor gave no
// reading), registered to the colour image and of its size; the camera is a pinhole with its
// principal point at the image's centre and `focal_px` at `focal_width_px` width (scaled with the
// images' width, as graspflow-world's --image-scale renders smaller images).
//
// Where the robot holds the cloth (FrameInfo.grips, which segment.depth_cone's cone hangs from):
// with `grip_channel` set, the holding arm's status (graspflow_msgs.arm_status_t, its tool point
// in the arm's base frame) nearest in time to the image's header.utime (of the last 2 s of
// statuses) is projected into the image through the camera's mount (camera_x_m ...: the robot's
// calibration of this camera, stages/camera_mount.h); a tool behind the camera or out of the
// image gives no grip. The status is read as a perception input, not verified: it moves nothing.
//
// Outputs `left` (the colour), `depth` and `info` as capture.rgbd_dir does, so a graph swaps a
// recording for a live camera by its capture alone; info.index is the sender's frame number.
#pragma once

#include <deque>
#include <mutex>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "engine/stage.h"
#include "graspflow_msgs/arm_status_t.hpp"
#include "graspflow_msgs/image_t.hpp"
#include "stages/camera_mount.h"
#include "stages/capture/live_queue.h"

namespace graspflow::vision {

class LcmRgbdCapture : public Stage {
 public:
  struct Settings {
    std::string color_channel = "WORLD_HANGING_RGBD_COLOR";
    std::string depth_channel = "WORLD_HANGING_RGBD_DEPTH";
    std::string url = "";
    int64_t frames = 0;
    double timeout_s = 10;
    int64_t queue = 8;
    double focal_px = 525;
    int64_t focal_width_px = 640;
    std::string grip_channel = "";
    CameraMount camera;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  Status close() override;

  /// Where a tool point of the base frame appears in an image of `size` with focal length `f`
  /// (principal point at the centre), seen from `pose`; nothing when it is behind the camera or
  /// outside the image.
  static std::optional<cv::Point2f> project(const CameraPose& pose, const cv::Vec3d& base, double f, cv::Size size);

 private:
  /// The tool point of the holding arm's status nearest in time to `utime`, if any came.
  std::optional<cv::Vec3d> grip_at(int64_t utime);

  Settings settings_;
  CameraPose pose_;
  PairedQueues<graspflow_msgs::image_t> images_;
  std::shared_ptr<bus::LcmBus> bus_;
  bus::LcmBus::Subscription grip_sub_;
  std::mutex grip_mutex_;
  std::deque<std::pair<int64_t, cv::Vec3d>> grips_;  ///< (header.utime, tool point), the last 2 s
  int64_t emitted_ = 0, without_grip_ = 0;
};

}  // namespace graspflow::vision
