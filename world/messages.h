// The cell's state as the world's LCM messages (msgs/world_*_t.lcm): its truth, and the images
// of its cameras.
#pragma once

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "graspflow_msgs/image_t.hpp"
#include "graspflow_msgs/world_truth_t.hpp"
#include "world/cell.h"

namespace graspflow::world {

graspflow_msgs::world_truth_t to_message(const CellTruth& truth, const std::string& scene, int64_t boot_id,
                                         int64_t frame);
/// encoding: bgr8 (raw rows, what capture.lcm reads fastest), png or jpeg (quality 95) for a
/// BGR image; mono16 (raw rows of 16-bit millimetres) for an RGB-D camera's depth.
/// `provenance`: the picture's (its rendering), which a graph reading it continues.
graspflow_msgs::image_t to_image_message(const cv::Mat& bgr, int64_t frame, const std::string& sender,
                                         const std::string& encoding, const graspflow_msgs::provenance_t& provenance);
/// The image channels of camera `name`: PREFIX_NAME for one image, PREFIX_NAME_LEFT and
/// PREFIX_NAME_RIGHT for a stereo pair, PREFIX_NAME_COLOR and PREFIX_NAME_DEPTH for an RGB-D
/// camera; the name upper-cased.
std::string image_channel(const std::string& prefix, const std::string& camera, const std::string& eye = "");

}  // namespace graspflow::world
