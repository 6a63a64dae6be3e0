// The procedure's state as its LCM message (graspflow_msgs.procedure_state_t).
#pragma once

#include <cstdint>
#include <string>

#include "fold/procedure.h"
#include "graspflow_msgs/procedure_state_t.hpp"

namespace graspflow::fold {

/// The machine as it is now: its state, the last transition (if any) and the attempt.
graspflow_msgs::procedure_state_t to_message(const Procedure& p, int64_t trial, const graspflow_msgs::header_t& header);

}  // namespace graspflow::fold
