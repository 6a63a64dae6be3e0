// A tactile window as an LCM message (graspflow_msgs.tactile_t) and back: what the gripper
// driver's simulated fingertip sends, publish.lcm sends and capture.tactile reads.
#pragma once

#include "engine/diagnostics.h"
#include "graspflow_msgs/tactile_t.hpp"
#include "tactile/window.h"

namespace graspflow::tactile {

/// The window's counts, clamped to int16 (a BioTac's are 12-bit).
graspflow_msgs::tactile_t to_message(const TactileWindow& w, const graspflow_msgs::header_t& header,
                                     const std::string& sensor);
/// The window, or what is inconsistent in the message (counts that do not match rows, a rate
/// that is not positive).
Result<TactileWindow> from_message(const graspflow_msgs::tactile_t& m);

}  // namespace graspflow::tactile
