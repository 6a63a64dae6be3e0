// A frame's provenance (engine/provenance.h) in and out of header_t.provenance: one codec for
// every process that sends or reads it (graph stages, the world's pictures).
#pragma once

#include "engine/provenance.h"
#include "graspflow_msgs/header_t.hpp"
#include "graspflow_msgs/provenance_t.hpp"

namespace graspflow::bus {

/// The record as a message holds it: the newest kMaxProvenanceStages calls (bus/limits.h).
graspflow_msgs::provenance_t to_message(const Provenance& provenance);
/// The provenance of a frame that `header`'s message brought: its record so far and when the
/// message was sent; empty (the frame starts here) when the sender kept none.
Provenance arrived_with(const graspflow_msgs::header_t& header);

}  // namespace graspflow::bus
