// The longest every string and array field of graspflow's messages may be (docs/lcm.md,
// "Field limits"). bus::decode_message checks them on every message a process reads from the
// bus, after it decodes and before anyone uses it: a field over its limit is refused as
// `oversized`, naming the field, and counted like a malformed packet. A packet is bounded by
// its size anyway; these bounds keep what a handler copies, prints, stores or loops over to
// what a real sender makes, with room to spare.
//
// Every message type a process decodes needs its within_limits() here: decode_message does
// not compile for one without.
#pragma once

#include <cstddef>
#include <initializer_list>
#include <string>
#include <vector>

#include "engine/diagnostics.h"
#include "graspflow_msgs/arm_command_t.hpp"
#include "graspflow_msgs/arm_status_t.hpp"
#include "graspflow_msgs/corners2d_t.hpp"
#include "graspflow_msgs/corners3d_t.hpp"
#include "graspflow_msgs/fabric_class_t.hpp"
#include "graspflow_msgs/grasp_plan_t.hpp"
#include "graspflow_msgs/gripper_command_t.hpp"
#include "graspflow_msgs/gripper_status_t.hpp"
#include "graspflow_msgs/header_t.hpp"
#include "graspflow_msgs/heartbeat_t.hpp"
#include "graspflow_msgs/foreground_t.hpp"
#include "graspflow_msgs/frame_info_t.hpp"
#include "graspflow_msgs/image_t.hpp"
#include "graspflow_msgs/part_credit_t.hpp"
#include "graspflow_msgs/part_frame_t.hpp"
#include "graspflow_msgs/pipeline_stats_t.hpp"
#include "graspflow_msgs/procedure_state_t.hpp"
#include "graspflow_msgs/rejection_t.hpp"
#include "graspflow_msgs/stereo_rig_t.hpp"
#include "graspflow_msgs/tactile_t.hpp"
#include "graspflow_msgs/tick_t.hpp"
#include "graspflow_msgs/world_request_t.hpp"
#include "graspflow_msgs/world_status_t.hpp"
#include "graspflow_msgs/world_truth_t.hpp"

namespace graspflow::bus {

/// The longest sender name taken ("graspflow/GRAPH/STAGE" is far shorter).
inline constexpr size_t kMaxSenderBytes = 128;
/// The most rows of a tactile window (a minute of a BioTac at 100 Hz).
inline constexpr size_t kMaxTactileRows = 6000;
/// The most stage calls a frame's provenance lists (a graph of 64 stages passed through four
/// processes).
inline constexpr size_t kMaxProvenanceStages = 256;
/// The most classes of a fabric classifier.
inline constexpr size_t kMaxFabricClasses = 256;
/// The most image bytes (a 4096 x 4096 BGR image is 48 MiB).
inline constexpr size_t kMaxImageBytes = 64u << 20;
/// The most boundary points of a foreground (every pixel of a 4096 x 4096 image's border and more).
inline constexpr size_t kMaxForegroundEdges = 1u << 20;
/// The most ports one part of a split graph sends another per frame.
inline constexpr size_t kMaxPartPorts = 64;
/// The longest name of a graph, a part or a port ("capture.left").
inline constexpr size_t kMaxNameBytes = 128;

namespace limits {

inline Status text(const std::string& s, size_t max, const char* field) {
  if (s.size() <= max) return Status::ok();
  return Status::refused("oversized", std::string(field) + ": " + std::to_string(s.size()) + " bytes, above " +
                                          std::to_string(max));
}

/// An array of `n` entries: for one read in place (bus/wire.h), whose entries are not in a vector.
inline Status count(size_t n, size_t max, const char* field) {
  if (n <= max) return Status::ok();
  return Status::refused("oversized",
                         std::string(field) + ": " + std::to_string(n) + " entries, above " + std::to_string(max));
}

template <class T>
Status items(const std::vector<T>& v, size_t max, const char* field) {
  return count(v.size(), max, field);
}

/// The first refusal, or ok.
inline Status first(std::initializer_list<Status> checks) {
  for (const Status& s : checks)
    if (!s.is_ok()) return s;
  return Status::ok();
}

/// Each entry of `v` within its own limits.
template <class T, class F>
Status each(const std::vector<T>& v, F&& check) {
  for (const T& item : v)
    if (Status s = check(item); !s.is_ok()) return s;
  return Status::ok();
}

}  // namespace limits

inline Status within_limits(const graspflow_msgs::header_t& m) {
  return limits::first(
      {limits::text(m.sender, kMaxSenderBytes, "header.sender"),
       limits::text(m.provenance.origin, kMaxSenderBytes, "header.provenance.origin"),
       limits::items(m.provenance.stages, kMaxProvenanceStages, "header.provenance.stages"),
       limits::each(m.provenance.stages, [](const graspflow_msgs::stage_time_t& t) {
         return limits::first({limits::text(t.process, kMaxSenderBytes, "header.provenance.stages[].process"),
                               limits::text(t.stage, kMaxSenderBytes, "header.provenance.stages[].stage")});
       })});
}

inline Status within_limits(const graspflow_msgs::arm_command_t& m) {
  return limits::first({within_limits(m.header), limits::text(m.action, 16, "action"), limits::text(m.phase, 32, "phase")});
}

inline Status within_limits(const graspflow_msgs::arm_status_t& m) {
  return limits::first(
      {within_limits(m.header), limits::text(m.state, 16, "state"), limits::text(m.last_phase, 64, "last_phase")});
}

inline Status within_limits(const graspflow_msgs::gripper_command_t& m) {
  return limits::first({within_limits(m.header), limits::text(m.action, 16, "action")});
}

inline Status within_limits(const graspflow_msgs::gripper_status_t& m) {
  return limits::first({within_limits(m.header), limits::text(m.state, 16, "state")});
}

inline Status within_limits(const graspflow_msgs::rejection_t& m) {
  return limits::first({within_limits(m.header), limits::text(m.driver, 64, "driver"),
                        limits::text(m.channel, 128, "channel"), limits::text(m.command_sender, 160, "command_sender"),
                        limits::text(m.reason, 32, "reason"), limits::text(m.detail, 512, "detail")});
}

inline Status within_limits(const graspflow_msgs::heartbeat_t& m) {
  return limits::first({within_limits(m.header), limits::text(m.state, 32, "state")});
}

inline Status within_limits(const graspflow_msgs::image_t& m) {
  return limits::first(
      {within_limits(m.header), limits::text(m.encoding, 16, "encoding"), limits::items(m.data, kMaxImageBytes, "data")});
}

inline Status within_limits(const graspflow_msgs::tactile_t& m) {
  return limits::first({within_limits(m.header), limits::text(m.sensor, 256, "sensor"),
                        limits::items(m.pdc, kMaxTactileRows, "pdc"), limits::items(m.tdc, kMaxTactileRows, "tdc"),
                        limits::items(m.tac, kMaxTactileRows, "tac"), limits::items(m.pac, kMaxTactileRows * 22, "pac"),
                        limits::items(m.electrodes, kMaxTactileRows * 19, "electrodes")});
}

inline Status within_limits(const graspflow_msgs::fabric_class_t& m) {
  return limits::first({within_limits(m.header), limits::text(m.sensor, 256, "sensor"), limits::text(m.why, 512, "why"),
                        limits::text(m.material, 64, "material"),
                        limits::items(m.class_names, kMaxFabricClasses, "class_names"),
                        limits::each(m.class_names, [](const std::string& n) { return limits::text(n, 64, "class_names[]"); })});
}

inline Status within_limits(const graspflow_msgs::procedure_state_t& m) {
  return limits::first({within_limits(m.header), limits::text(m.procedure, 64, "procedure"),
                        limits::text(m.state, 32, "state"), limits::text(m.previous_state, 32, "previous_state"),
                        limits::text(m.event, 32, "event"), limits::text(m.reason, 512, "reason")});
}

inline Status within_limits(const graspflow_msgs::corners2d_t& m) {
  return limits::first({within_limits(m.header), limits::items(m.corners, 256, "corners")});
}

inline Status within_limits(const graspflow_msgs::corners3d_t& m) {
  return limits::first({within_limits(m.header), limits::items(m.corners, 256, "corners"),
                        limits::each(m.corners, [](const graspflow_msgs::corner3d_t& c) {
                          return limits::text(c.rejected_because, 256, "corners[].rejected_because");
                        })});
}

inline Status within_limits(const graspflow_msgs::grasp_plan_t& m) {
  return limits::first({within_limits(m.header), limits::items(m.candidates, 1024, "candidates"),
                        limits::each(m.candidates, [](const graspflow_msgs::grasp_candidate_t& c) {
                          return limits::first({limits::text(c.arm, 16, "candidates[].arm"),
                                                limits::text(c.rejected_because, 256, "candidates[].rejected_because")});
                        })});
}

inline Status within_limits(const graspflow_msgs::pipeline_stats_t& m) {
  return limits::first(
      {within_limits(m.header), limits::text(m.graph, 128, "graph"), limits::text(m.mode, 16, "mode"),
       limits::items(m.stages, 1024, "stages"), limits::items(m.edges, 4096, "edges"),
       limits::each(m.stages,
                    [](const graspflow_msgs::stage_stats_t& s) {
                      return limits::first({limits::text(s.name, 128, "stages[].name"), limits::text(s.type, 64, "stages[].type")});
                    }),
       limits::each(m.edges, [](const graspflow_msgs::edge_stats_t& e) { return limits::text(e.name, 300, "edges[].name"); })});
}

inline Status within_limits(const graspflow_msgs::world_request_t& m) {
  return limits::first({within_limits(m.header), limits::text(m.camera, 32, "camera")});
}

inline Status within_limits(const graspflow_msgs::world_status_t& m) {
  return limits::first({within_limits(m.header), limits::text(m.state, 16, "state"), limits::text(m.scene, 16, "scene")});
}

inline Status within_limits(const graspflow_msgs::world_truth_t& m) {
  return limits::first(
      {within_limits(m.header), limits::text(m.scene, 16, "scene"), limits::items(m.towels, 16, "towels"),
       limits::items(m.grippers, 8, "grippers"),
       limits::each(m.towels, [](const graspflow_msgs::towel_truth_t& t) { return limits::items(t.nodes, 20000, "towels[].nodes"); }),
       limits::each(m.grippers, [](const graspflow_msgs::gripper_truth_t& g) {
         return limits::first({limits::text(g.name, 32, "grippers[].name"), limits::items(g.held_node, 20000, "grippers[].held_node"),
                               limits::items(g.held_towel, 20000, "grippers[].held_towel")});
       })});
}

inline Status within_limits(const graspflow_msgs::stereo_rig_t& m) { return within_limits(m.header); }

inline Status within_limits(const graspflow_msgs::tick_t& m) { return within_limits(m.header); }

inline Status within_limits(const graspflow_msgs::frame_info_t& m) {
  return limits::first({within_limits(m.header), limits::items(m.grips, 16, "grips")});
}

inline Status within_limits(const graspflow_msgs::foreground_t& m) {
  return limits::first({within_limits(m.header), limits::text(m.mask_encoding, 16, "mask_encoding"),
                        limits::items(m.mask, kMaxImageBytes, "mask"),
                        limits::items(m.edges, kMaxForegroundEdges, "edges")});
}

inline Status within_limits(const graspflow_msgs::part_frame_t& m) {
  return limits::first(
      {within_limits(m.header), limits::text(m.graph, kMaxNameBytes, "graph"),
       limits::text(m.from_part, kMaxNameBytes, "from_part"), limits::text(m.to_part, kMaxNameBytes, "to_part"),
       limits::items(m.ports, kMaxPartPorts, "ports"),
       limits::each(m.ports, [](const graspflow_msgs::port_packet_t& p) {
         return limits::first({limits::text(p.port, kMaxNameBytes, "ports[].port"),
                               limits::text(p.lcm_type, 64, "ports[].lcm_type"),
                               limits::items(p.data, kMaxImageBytes, "ports[].data")});
       })});
}

inline Status within_limits(const graspflow_msgs::part_credit_t& m) {
  return limits::first({within_limits(m.header), limits::text(m.graph, kMaxNameBytes, "graph"),
                        limits::text(m.from_part, kMaxNameBytes, "from_part"),
                        limits::text(m.to_part, kMaxNameBytes, "to_part")});
}

}  // namespace graspflow::bus
