// The LCM messages of the payloads that travel on ports (docs/lcm.md), both ways where a
// source reads them back: what publish.lcm sends and capture.lcm receives.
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
#include "graspflow_msgs/garment_landmarks_t.hpp"
#include "graspflow_msgs/rotated_boxes_t.hpp"
#include "graspflow_msgs/grasp_plan_t.hpp"
#include "graspflow_msgs/header_t.hpp"
#include "graspflow_msgs/image_t.hpp"
#include "stages/payload/corners.h"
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
/// The image, or what is wrong with the message.
Result<Image> from_message(const graspflow_msgs::image_t& m);

/// How publish.lcm turns a packet into an encoded message: one entry per publishable port type.
struct PortEncoder {
  std::string port_type;  ///< as `graspflow stages` names it
  std::string lcm_type;   ///< graspflow_msgs.X
  std::function<std::vector<uint8_t>(const Packet&, const graspflow_msgs::header_t&, const std::string& encoding)>
      encode;
};
/// The encoder for a payload type, or nullptr when no message carries it.
const PortEncoder* find_port_encoder(std::type_index type);
const std::vector<PortEncoder>& port_encoders();

}  // namespace graspflow::vision
