// A stereo pair's calibration, read from the formats people have, turned into the rectified
// rig and the maps that rectify raw images (stages/payload/image.h's StereoRig).
//
// Formats, chosen by the file name:
//   FILE.yml / FILE.yaml / FILE.xml  OpenCV FileStorage, this project's (capture.stereo_dir):
//                                    K1 D1 K2 D2 R T with image_width, image_height (raw images,
//                                    rectified here), or P1 P2 (images rectified already)
//   FILE.conf                        a ZED camera's factory calibration (SN<serial>.conf, as the
//                                    ZED SDK downloads it): [LEFT_CAM_<RES>] and [RIGHT_CAM_<RES>]
//                                    fx fy cx cy k1 k2 p1 p2 k3, [STEREO] Baseline (mm) TY TZ and
//                                    the rotation RX_<RES> CV_<RES> RZ_<RES> (radians, Rodrigues);
//                                    <RES> picked by the image size: 2K 2208x1242, FHD 1920x1080,
//                                    FHD1200 1920x1200, HD 1280x720, SVGA 960x600, VGA 672x376
//   LEFT.yaml,RIGHT.yaml             a ROS camera_info pair (camera_calibration's files:
//                                    camera_matrix, distortion_coefficients, rectification_matrix,
//                                    projection_matrix; or CameraInfo messages: K D R P, or ROS 2's
//                                    k d r p): each camera rectified by its own R and P, the
//                                    baseline from the right P's Tx = -fx * baseline
// Every problem names the file (and for ZED the section and key).
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "engine/stage.h"
#include "stages/payload/image.h"

namespace graspflow::vision {

/// One camera of a ROS camera_info (camera_calibration's file, or a CameraInfo message as YAML,
/// ROS 1's K D R P or ROS 2's k d r p). R defaults to the identity and P to [K | 0] where a
/// file leaves them out (a colour camera's intrinsics alone).
struct CameraInfo {
  cv::Mat K, D, R, P;  // CV_64F: 3x3, 1xN, 3x3, 3x4
  cv::Size size;
};
/// Reads a ROS camera_info file; an error names the file (and the line, for bad YAML).
Status read_camera_info(const std::string& path, CameraInfo& camera);

/// Reads `path` into `rig` and `maps` (left x, left y, right x, right y; released when the
/// images are rectified already). `image_size` is the size of one camera's images, needed by
/// the formats that do not say it (ZED's holds every resolution); empty when unknown.
Status read_stereo_calibration(const std::string& path, cv::Size image_size, StereoRig& rig, cv::Mat maps[4]);

/// Rectifies a raw pair in place with the maps read_stereo_calibration gave; nothing to do when
/// they are empty (the images are rectified already).
void rectify_pair(const cv::Mat maps[4], cv::Mat& left, cv::Mat& right);

}  // namespace graspflow::vision
