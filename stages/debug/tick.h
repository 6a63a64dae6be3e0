// Tick: the payload of the debug stages, a frame's counter value.
#pragma once

#include <cstdint>

#include "engine/packet.h"

namespace graspflow::debug {

struct Tick {
  uint64_t value = 0;
};

}  // namespace graspflow::debug

GRASPFLOW_PORT_TYPE(graspflow::debug::Tick, "tick")
