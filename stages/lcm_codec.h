// The LCM messages of the payloads that travel on ports (docs/lcm.md), both ways where
// something reads them back: what publish.lcm sends, what capture.lcm receives, and what goes
// from one part of a split graph to another.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <typeindex>
#include <vector>

#include "engine/diagnostics.h"
#include "engine/packet.h"
#include "bus/provenance.h"
#include "engine/provenance.h"
#include "graspflow_msgs/corners2d_t.hpp"
#include "graspflow_msgs/corners3d_t.hpp"
#include "graspflow_msgs/fabric_class_t.hpp"
#include "graspflow_msgs/foreground_t.hpp"
#include "graspflow_msgs/frame_info_t.hpp"
#include "graspflow_msgs/garment_landmarks_t.hpp"
#include "graspflow_msgs/rotated_boxes_t.hpp"
#include "graspflow_msgs/grasp_plan_t.hpp"
#include "graspflow_msgs/header_t.hpp"
#include "graspflow_msgs/image_t.hpp"
#include "graspflow_msgs/stereo_rig_t.hpp"
#include "graspflow_msgs/tick_t.hpp"
#include "stages/debug/tick.h"
#include "stages/payload/corners.h"
#include "stages/payload/foreground.h"
#include "stages/payload/garment.h"
#include "stages/payload/rotated_boxes.h"
#include "stages/payload/image.h"
#include "stages/payload/tactile.h"

namespace graspflow::vision {

/// The header of a message for the frame the source numbered `seq`, with the frame's
/// provenance so far (FrameContext::provenance; empty for a message of no frame).
graspflow_msgs::header_t make_header(uint64_t seq, const std::string& sender, const Provenance& provenance = {});

/// A frame's provenance in and out of the header: bus/provenance.h.
using bus::arrived_with;

graspflow_msgs::corners2d_t to_message(const Corners2D& corners, const graspflow_msgs::header_t& header);
graspflow_msgs::corners3d_t to_message(const Corners3D& corners, const graspflow_msgs::header_t& header);
graspflow_msgs::grasp_plan_t to_message(const GraspCandidates& grasps, const graspflow_msgs::header_t& header);
graspflow_msgs::fabric_class_t to_message(const tactile::FabricClass& fabric, const graspflow_msgs::header_t& header);
graspflow_msgs::garment_landmarks_t to_message(const GarmentLandmarks& garment, const graspflow_msgs::header_t& header);
graspflow_msgs::rotated_boxes_t to_message(const RotatedBoxes& boxes, const graspflow_msgs::header_t& header);
/// encoding: bgr8 (raw rows), png or jpeg (quality 95).
graspflow_msgs::image_t to_message(const Image& image, const graspflow_msgs::header_t& header,
                                   const std::string& encoding);

Corners2D from_message(const graspflow_msgs::corners2d_t& m);
Corners3D from_message(const graspflow_msgs::corners3d_t& m);
GraspCandidates from_message(const graspflow_msgs::grasp_plan_t& m);
/// The image, or what is wrong with the message.
Result<Image> from_message(const graspflow_msgs::image_t& m);
/// A depth image's readings: CV_16U millimetres, 0 where the sensor gave none, from a mono16
/// message (raw rows of little-endian 16-bit millimetres, as ROS's 16UC1 and graspflow-world's
/// RGB-D camera send them), or what is wrong with the message.
Result<cv::Mat> millimetres_from_message(const graspflow_msgs::image_t& m);

graspflow_msgs::stereo_rig_t to_message(const StereoRig& rig, const graspflow_msgs::header_t& header);
graspflow_msgs::frame_info_t to_message(const FrameInfo& info, const graspflow_msgs::header_t& header);
/// mask_encoding: mono8 (raw rows) or png.
graspflow_msgs::foreground_t to_message(const Foreground& foreground, const graspflow_msgs::header_t& header,
                                        const std::string& mask_encoding);
graspflow_msgs::tick_t to_message(const debug::Tick& tick, const graspflow_msgs::header_t& header);
/// The payload, or what is wrong with the message.
debug::Tick from_message(const graspflow_msgs::tick_t& m);
Result<StereoRig> from_message(const graspflow_msgs::stereo_rig_t& m);
FrameInfo from_message(const graspflow_msgs::frame_info_t& m);
Result<Foreground> from_message(const graspflow_msgs::foreground_t& m);

/// A port type's LCM message, both ways: what publish.lcm sends, and what crosses between the
/// parts of a split graph (split/). One entry per port type that a message carries.
struct PortCodec {
  std::type_index type;
  std::string port_type;  ///< as `graspflow stages` names it
  std::string lcm_type;   ///< graspflow_msgs.X
  /// Appends the payload's message, encoded (its type's hash first), to `out`. `encoding`
  /// matters to images (bgr8, png, jpeg) and foregrounds (bgr8: the mask as raw rows, else
  /// PNG) only. An image's raw rows are copied once, into `out` (bus/wire.h).
  std::function<void(const Packet&, const graspflow_msgs::header_t&, const std::string& encoding,
                     std::vector<uint8_t>& out)>
      encode;
  /// The packet of frame `seq` from the `size` encoded bytes at `data`, one message that came
  /// inside a message checked as bus::decode_message checks (bus::decode_carried_message; an
  /// image is read in place, bus/wire.h), or why the bytes are not one; empty for a type that
  /// is only published (nothing in graspflow reads it back).
  std::function<Result<Packet>(const uint8_t* data, size_t size, uint64_t seq, Clock::time_point capture_time)>
      decode;
};
/// The codec of a payload type, or nullptr when no message carries it.
const PortCodec* find_port_codec(std::type_index type);
const std::vector<PortCodec>& port_codecs();

}  // namespace graspflow::vision
